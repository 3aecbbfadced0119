#!/usr/bin/env bash
# mocapreg batch over a manifest: one result per trial, a failed row logged without stopping the
# others, a rerun that skips what is up to date and redoes what is missing, shards whose union is
# the one-shard run, and bad manifests refused with the file and line.
# Usage: mocapreg_batch.sh BIN_DIR SOURCE_DIR
set -uo pipefail
bin="$1/mocapreg"
work=$(mktemp -d) && trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$bin" demo --vertices 4000 --keep "$work/demo" -q > /dev/null 2>&1 || fail "demo"
mkdir -p "$work/m/trials"
cp "$work/demo/body_175/trial.c3d" "$work/m/trials/a.c3d"
cp "$work/demo/body_175/trial.c3d" "$work/m/trials/b.c3d"
cp "$work/demo/body_190/trial.c3d" "$work/m/trials/c.c3d"
cat > "$work/m/manifest.csv" <<CSV
trial,mesh,priors,frames
trials/a.c3d,../demo/body_175/body.obj,../demo/body_175/priors.json,0:1:1
trials/b.c3d,../demo/body_175/body.obj,,2:7:2
trials/c.c3d,../demo/body_190/body.obj,../demo/body_190/priors.json,0:1:1
trials/missing.c3d,../demo/body_175/body.obj,../demo/body_175/priors.json,
CSV

"$bin" batch "$work/m/manifest.csv" -o "$work/out" 2> "$work/log"
[ $? = 1 ] || { cat "$work/log"; fail "a failed row should make the exit code 1"; }
grep -q "3 done, 0 skipped (up to date), 1 failed" "$work/log" || { cat "$work/log"; fail "summary"; }
grep -q "manifest.csv:5: .*missing.c3d" "$work/log" || fail "the failed row's line and error are not logged"
for r in trials_a trials_b trials_c; do [ -s "$work/out/$r.json" ] || fail "no result $r.json"; done
ls "$work/out"/proposed_priors_*_body.json > /dev/null 2>&1 || fail "the proposed priors are not kept"
grep -q '"spread_mm"' "$work/out/trials_b.json" || fail "the fused row has no spread"
table="$work/out/batch_0_of_1.csv"
[ "$(grep -c ',done,' "$table")" = 3 ] && [ "$(grep -c ',failed,' "$table")" = 1 ] || { cat "$table"; fail "the figures table"; }

# A rerun skips what is up to date; a result removed (a killed run) is redone.
rm "$work/out/trials_c.json"
"$bin" batch "$work/m/manifest.csv" -o "$work/out" 2> "$work/log"
grep -q "1 done, 2 skipped (up to date), 1 failed" "$work/log" || { cat "$work/log"; fail "resume"; }

# Two shards give the one-shard run's answers, file for file.
"$bin" batch "$work/m/manifest.csv" -o "$work/sharded" --shard 0/2 -q 2> /dev/null
"$bin" batch "$work/m/manifest.csv" -o "$work/sharded" --shard 1/2 --jobs 2 -q 2> /dev/null
for r in trials_a trials_b trials_c; do
  cmp -s <(grep '"vertex"' "$work/out/$r.json") <(grep '"vertex"' "$work/sharded/$r.json") ||
    fail "$r.json differs between the sharded and the one-shard run"
done
[ -f "$work/sharded/batch_0_of_2.csv" ] && [ -f "$work/sharded/batch_1_of_2.csv" ] || fail "shard tables"

# Bad manifests and shards: exit 2, one line naming the file and line.
expect_error() {  # expect_error WHAT ARGS...
  local what=$1; shift
  "$bin" "$@" > /dev/null 2> "$work/err"; local rc=$?
  [ $rc = 2 ] || fail "exit $rc (expected 2) for: $*"
  grep -q -- "$what" "$work/err" || fail "message does not name '$what': $(cat "$work/err")"
}
printf 'trial,mesh\nx.c3d,y.obj\n' > "$work/m/noprior.csv"
expect_error 'noprior.csv:1: .*"priors" column' batch "$work/m/noprior.csv" -o "$work/x"
printf 'trial,mesh,priors\na.c3d,m.obj,p.json\na.c3d,m.obj,p.json\n' > "$work/m/twice.csv"
expect_error "twice.csv:3: trial a.c3d is already on line 2" batch "$work/m/twice.csv" -o "$work/x"
printf 'trial,mesh,priors\na.c3d,m.obj\n' > "$work/m/short.csv"
expect_error "short.csv:2: 2 fields" batch "$work/m/short.csv" -o "$work/x"
expect_error "shard must be" batch "$work/m/manifest.csv" -o "$work/x" --shard 2/2
echo "mocapreg batch: ok"
