#!/usr/bin/env bash
# One short libFuzzer run for ctest: smoke.sh TARGET SCRATCH_DIR SEED_DIR SECONDS. New inputs go
# to SCRATCH_DIR/corpus (the seeds are only read); a finding is written to SCRATCH_DIR/ and makes
# the target exit non-zero, which fails the test.
set -euo pipefail
target=$1 dir=$2 seeds=$3 seconds=$4
rm -rf "$dir"
mkdir -p "$dir/corpus"
exec "$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix="$dir/" "$dir/corpus" "$seeds"
