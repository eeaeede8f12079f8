#!/usr/bin/env bash
# Runs one fuzz target for the campaign docs/fuzzing.md describes: 10 million executions or
# 30 minutes, whichever comes first, from the committed seeds plus the growing corpus, with the
# target's dictionary, debug assertions on (integer overflow panics) and a 10 s limit per input
# (a hang is a bug).
#
#   fuzz/run.sh TARGET [MAX_SECONDS] [RUNS]
#
# TARGET: spec wpl plan srtm asc geotiff tin link watch terrain. Crashes land in fuzz/artifacts/TARGET/; copy
# each into tests/data/fuzz/TARGET/ (tests/regressions/main.rs replays them) once it is fixed.
# cargo-fuzz wants a nightly compiler; RUSTC_BOOTSTRAP=1 lets the stable one take its flags.
set -euo pipefail
cd "$(dirname "$0")/.."
target=${1:?usage: fuzz/run.sh TARGET [MAX_SECONDS] [RUNS]}
seconds=${2:-1800}
runs=${3:-10000000}
dict=()
[ -f "fuzz/dicts/$target.dict" ] && dict=("-dict=fuzz/dicts/$target.dict")
mkdir -p "fuzz/corpus/$target"
export RUSTC_BOOTSTRAP=1
exec nice -n 10 cargo fuzz run --debug-assertions "$target" \
  "fuzz/corpus/$target" "fuzz/seeds/$target" -- \
  "${dict[@]}" -runs="$runs" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -print_final_stats=1
