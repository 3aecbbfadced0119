#!/usr/bin/env bash
# pgm-infer end to end: answers, algorithm choice, JSON, and clean failures on bad input.
# Usage: pgm_infer.sh BIN_DIR SOURCE_DIR
set -uo pipefail
bin="$1/pgm-infer" src=$2
work=$(mktemp -d) && trap 'rm -rf "$work"' EXIT
model=$src/data/demo/student.uai
fail() { echo "FAIL: $*"; exit 1; }

# Every algorithm that applies gives the same log10 Z as brute force (to 1e-9).
ref=$("$bin" "$model" --evid "$model.evid" --task PR --algo brute | sed -n 2p)
for algo in auto tree jtree; do
  got=$("$bin" "$model" --evid "$model.evid" --task PR --algo "$algo" 2>/dev/null | sed -n 2p)
  awk -v a="$ref" -v b="$got" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d < 1e-9) }' ||
    fail "$algo PR $got differs from brute force $ref"
done
# Auto says what it picked and that it is exact.
"$bin" "$model" --task MAR 2>&1 >/dev/null | grep -q "tree_bp (exact)" || fail "auto does not report its choice"
# MAR lists all five variables, the evidence ones as 0/1; MAP includes the evidence.
mar=$("$bin" "$model" --evid "$model.evid" --task MAR 2>/dev/null)
[ "$(echo "$mar" | head -1)" = MAR ] || fail "MAR header"
echo "$mar" | sed -n 2p | awk '{ exit !($1 == 5 && $(NF-2) == 2 && $(NF-1) == 0 && $NF == 1) }' ||
  fail "MAR line: $(echo "$mar" | sed -n 2p)"
map=$("$bin" "$model" --evid "$model.evid" --task MAP 2>/dev/null | sed -n 2p)
echo "$map" | awk '{ exit !($1 == 5 && $5 == 1 && $6 == 1) }' || fail "MAP line: $map"
# JSON output carries the algorithm and timing.
"$bin" "$model" --task PR --json 2>/dev/null | grep -q '"algorithm": "tree_bp"' || fail "json"
"$bin" "$model" --task PR --json 2>/dev/null | grep -q '"time_s"' || fail "json time"
# TRW-S on a pairwise model: the MAP answer with its bound, the gap closed on a chain.
printf 'MARKOV\n3\n2 3 2\n2\n2 0 1\n2 1 2\n6\n1 4 2 1 3 2\n6\n2 1 1 5 3 2\n' > "$work/chain.uai"
[ "$("$bin" "$work/chain.uai" --task MAP --algo trws 2>/dev/null)" = \
  "$("$bin" "$work/chain.uai" --task MAP --algo brute 2>/dev/null)" ] || fail "trws MAP differs from brute force"
"$bin" "$work/chain.uai" --task MAP --algo trws --json 2>/dev/null | grep -q '"log10_gap"' || fail "trws json gap"
# Gibbs: marginals near the exact ones (0.02), the same for a seed, R-hat in the JSON.
g1=$("$bin" "$model" --evid "$model.evid" --task MAR --algo gibbs --samples 20000 2>/dev/null | sed -n 2p)
g2=$("$bin" "$model" --evid "$model.evid" --task MAR --algo gibbs --samples 20000 2>/dev/null | sed -n 2p)
[ "$g1" = "$g2" ] || fail "gibbs is not deterministic for a seed"
echo "$mar" | sed -n 2p | awk -v g="$g1" '{ n = split(g, b, " "); for (i = 1; i <= NF; i++) {
  d = $i - b[i]; if (d < 0) d = -d; if (d > 0.02) exit 1 } }' || fail "gibbs MAR $g1 far from $mar"
"$bin" "$model" --task MAR --algo gibbs --samples 1000 --json 2>/dev/null | grep -q '"r_hat"' ||
  fail "gibbs json r_hat"
# Block updates: the same marginals within 0.02.
gb=$("$bin" "$model" --evid "$model.evid" --task MAR --algo gibbs --samples 20000 --block-states 16 2>/dev/null | sed -n 2p)
echo "$mar" | sed -n 2p | awk -v g="$gb" '{ n = split(g, b, " "); for (i = 1; i <= NF; i++) {
  d = $i - b[i]; if (d < 0) d = -d; if (d > 0.02) exit 1 } }' || fail "gibbs --block-states MAR $gb far from $mar"
# Output goes to a file only when complete.
"$bin" "$model" --task MAR -o "$work/out.MAR" 2>/dev/null || fail "writing -o"
head -1 "$work/out.MAR" | grep -q MAR || fail "-o content"

# Bad input: exit code 2, a one-line error naming the file, and no output file left behind.
expect_error() {  # expect_error NAME PATTERN ARGS...
  local name=$1 pattern=$2; shift 2
  rm -f "$work/bad.out"
  err=$("$bin" "$@" -o "$work/bad.out" 2>&1 >/dev/null); code=$?
  [ $code -eq 2 ] || fail "$name: exit code $code, expected 2 ($err)"
  echo "$err" | grep -q "$pattern" || fail "$name: message '$err' lacks '$pattern'"
  [ "$(echo "$err" | grep -c .)" -eq 1 ] || fail "$name: error is not one line: $err"
  [ ! -e "$work/bad.out" ] || fail "$name: left an output file"
  ls "$work" | grep -q "tmp" && fail "$name: left a temporary file"
  return 0
}
expect_error missing "nosuch.uai" "$work/nosuch.uai" --task PR
printf 'MARKOV\n2\n2 2\n1\n2 0 1\n3\n1 2 3\n' > "$work/short.uai"
expect_error table-length "short.uai" "$work/short.uai" --task PR
printf 'MARKOV\n2\n2 2\n1\n2 0 1\n4\n1 2 3\n' > "$work/truncated.uai"
expect_error truncated "truncated.uai" "$work/truncated.uai" --task MAR
echo "1 0 5" > "$work/range.evid"
expect_error evidence-range "range.evid" "$model" --evid "$work/range.evid" --task MAR
printf 'MARKOV\n2\n2 2\n1\n2 0 1\n4\n1 0 0 1\n' > "$work/equal.uai"
echo "2 0 0 1 1" > "$work/zero.evid"
expect_error zero-probability "probability zero" "$work/equal.uai" --evid "$work/zero.evid" --task PR
expect_error bad-task "task" "$model" --task XYZ
expect_error trws-mar "MAP only" "$model" --task MAR --algo trws
expect_error gibbs-pr "does not estimate Z" "$model" --task PR --algo gibbs
expect_error gibbs-map "MAR only" "$model" --task MAP --algo gibbs
expect_error trws-higher-order "pairwise model" "$model" --task MAP --algo trws
# A model whose tables together exceed --max-clique-mib is refused while it is read, before its
# tables are allocated: this 30-byte .fg declares 1.9 GB (issue 14), over the default 1024 MiB.
printf '\n1\n4 22\n1\n2\n0 2\n2\n777\n77748\n0\n' > "$work/huge.fg"
expect_error model-budget "huge.fg:.*budget" "$work/huge.fg" --task PR
printf 'MARKOV\n1\n200000\n1\n1 0\n' > "$work/big.uai"
expect_error model-budget-option "big.uai:5:.*budget of 1048576 bytes" "$work/big.uai" --task PR \
  --max-clique-mib 1
# A failed run keeps the previous output intact.
echo keep > "$work/keep.out"
"$bin" "$work/short.uai" --task PR -o "$work/keep.out" 2>/dev/null
[ "$(cat "$work/keep.out")" = keep ] || fail "a failed run overwrote the previous output"
echo "pgm-infer CLI: all checks passed"
