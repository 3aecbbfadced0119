#!/usr/bin/env bash
# pgm-sample and pgm-learn end to end: samples from a network learn its tables back, the trace
# never falls, and bad input fails cleanly without touching an existing output.
# Usage: pgm_learn.sh BIN_DIR SOURCE_DIR
set -uo pipefail
sample="$1/pgm-sample" learn="$1/pgm-learn" src=$2
work=$(mktemp -d) && trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# The sprinkler network, each child listed last: 0 wet grass | 2 sprinkler, 3 rain; 1 cloudy.
cp "$src/data/demo/sprinkler.uai" "$work/net.uai"

"$sample" "$work/net.uai" -n 20000 --seed 5 --missing 0.2 -o "$work/data.csv" || fail "pgm-sample"
[ "$(head -1 "$work/data.csv")" = "0,1,2,3" ] || fail "header: $(head -1 "$work/data.csv")"
[ "$(wc -l < "$work/data.csv")" -eq 20001 ] || fail "not 20000 samples"
grep -q ',,' "$work/data.csv" || fail "no missing cells with --missing 0.2"
"$sample" "$work/net.uai" -n 50 --seed 5 | cmp -s - <("$sample" "$work/net.uai" -n 50 --seed 5) ||
  fail "pgm-sample is not deterministic for a seed"

# Learned from uniform tables: every entry within 0.03 of the network's (20,000 samples, a fifth
# of the cells missing: standard errors are below 0.01).
"$learn" "$work/net.uai" "$work/data.csv" --init uniform -o "$work/learned.uai" \
  --trace "$work/trace.csv" 2> "$work/learn.err" || fail "pgm-learn: $(cat "$work/learn.err")"
grep -q "converged" "$work/learn.err" || fail "no convergence: $(cat "$work/learn.err")"
[ "$(head -1 "$work/learned.uai")" = BAYES ] || fail "learned model is not BAYES"
sed -n 8p "$work/learned.uai" | grep -q '^3 2 3 0$' || fail "the child is not listed last"
# The 18 table entries: the last 8 non-blank lines are 4 (size, values) pairs.
values() { awk 'NF > 0' "$1" | tail -8 | awk 'NR % 2 == 0 { for (i = 1; i <= NF; i++) print $i }'; }
[ "$(values "$work/learned.uai" | wc -l)" -eq 18 ] || fail "learned model has not 18 entries"
paste <(values "$work/net.uai") <(values "$work/learned.uai") |
  awk '{ d = $1 - $2; if (d < 0) d = -d; if (d > 0.03) { print "entry " NR ": " $1 " vs " $2; bad = 1 } }
       END { exit bad }' || fail "learned tables far from the network's"
# The objective never falls (to rounding).
tail -n +2 "$work/trace.csv" | awk -F, 'NR > 1 && $3 < prev - 1e-9 * (prev < 0 ? -prev : prev) { exit 1 } { prev = $3 }' ||
  fail "the objective fell: $(cat "$work/trace.csv")"
"$learn" "$work/net.uai" "$work/data.csv" -o "$work/j.uai" --json 2>/dev/null | grep -q '"converged": true' ||
  fail "json"

# Bad input: exit 2, a message naming the file, the earlier output untouched.
cp "$work/learned.uai" "$work/keep.uai"
printf '0,1,2,3\n1,0,1,7\n' > "$work/bad.csv"
"$learn" "$work/net.uai" "$work/bad.csv" -o "$work/learned.uai" 2> "$work/err"
[ $? -eq 2 ] || fail "bad state: exit code"
grep -q "bad.csv:2: column 4 (variable 3) holds '7'" "$work/err" || fail "bad state message: $(cat "$work/err")"
printf 'MARKOV\n1\n2\n1\n1 0\n2 1 1\n' > "$work/markov.uai"
"$learn" "$work/markov.uai" "$work/data.csv" -o "$work/learned.uai" 2> "$work/err"
[ $? -eq 2 ] && grep -q "markov.uai: a Bayesian network needs a BAYES model" "$work/err" ||
  fail "MARKOV model: $(cat "$work/err")"
printf 'BAYES\n1\n2\n1\n1 0\n2 0.5 0.7\n' > "$work/unnormalised.uai"
"$sample" "$work/unnormalised.uai" -n 5 2> "$work/err" >/dev/null
[ $? -eq 2 ] && grep -q "sums to 1.2" "$work/err" || fail "unnormalised table: $(cat "$work/err")"
"$learn" "$work/unnormalised.uai" "$work/data.csv" -o "$work/learned.uai" 2> "$work/err"
[ $? -eq 2 ] && grep -q "init uniform" "$work/err" || fail "no hint at --init uniform: $(cat "$work/err")"
"$learn" "$work/net.uai" "$work/missing.csv" -o "$work/learned.uai" 2> "$work/err"
[ $? -eq 2 ] && grep -q "missing.csv: no such file" "$work/err" || fail "missing data file"
cmp -s "$work/learned.uai" "$work/keep.uai" || fail "a failed run changed the earlier output"

# A real network when the shared data is there: Asia (ChestClinic), 5,000 samples.
asia=$src/../shared/data/uai/merlin/ChestClinic.uai
if [ -f "$asia" ]; then
  "$sample" "$asia" -n 5000 --missing 0.3 -o "$work/asia.csv" || fail "sample asia"
  "$learn" "$asia" "$work/asia.csv" --init uniform -o "$work/asia.learned.uai" 2>/dev/null ||
    fail "learn asia"
else
  echo "shared data not found: $asia (skipping the Asia network)"
fi
echo "pgm_learn: all checks passed"
