#!/usr/bin/env bash
# Run one libFuzzer target for a number of cases: run_fuzz.sh EXE SEED_CORPUS WORKDIR RUNS.
# New inputs go to WORKDIR/corpus, a crashing input to WORKDIR/ (the test then fails); the seed
# is fixed, so a run repeats exactly.
set -euo pipefail
exe=$1 seeds=$2 work=$3 runs=$4
mkdir -p "$work/corpus"
exec "$exe" -runs="$runs" -seed=1 -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=20 \
  -print_final_stats=1 -artifact_prefix="$work/" "$work/corpus" "$seeds"
