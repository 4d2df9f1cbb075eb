#!/usr/bin/env bash
# Fuzzing (docs/fuzzing.md): builds the libFuzzer targets with clang-14 in build-fuzz/
# (with AddressSanitizer and UndefinedBehaviorSanitizer) and runs each for
# BLOWOUT_FUZZ_SECONDS seconds (default 60) from the seed corpus fuzz/corpus/TARGET and
# the saved crashers fuzz/crashers/TARGET. New inputs go to build-fuzz/corpus/TARGET; a
# finding stops the script and is saved as build-fuzz/findings/TARGET-crash-... : fix it,
# then copy the file into fuzz/crashers/TARGET/ (the test suite replays that folder).
#   tools/fuzz.sh [TARGET...]     targets: scenario sweep set tir (default: all)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash tools/install-deps.sh
seconds="${BLOWOUT_FUZZ_SECONDS:-60}"
targets=("$@")
if ((${#targets[@]} == 0)); then targets=(scenario sweep set tir); fi
dir=build-fuzz
CC=clang-14 CXX=clang++-14 cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DBLOWOUT_FUZZ=ON -DBLOWOUT_BUILD_TESTS=OFF -DBLOWOUT_BUILD_BENCHMARKS=OFF \
  -DBLOWOUT_INSTALL=OFF >/dev/null
cmake --build "$dir" -j "$(nproc)" --target "${targets[@]/#/blowout_fuzz_}"
mkdir -p "$dir/findings"
export ASAN_OPTIONS="detect_leaks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
for t in "${targets[@]}"; do
  mkdir -p "$dir/corpus/$t"
  echo "fuzz: $t for $seconds s"
  "$dir/fuzz/blowout_fuzz_$t" -max_total_time="$seconds" -max_len=4096 -timeout=30 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$dir/findings/$t-" \
    "$dir/corpus/$t" "fuzz/corpus/$t" "fuzz/crashers/$t" 2>"$dir/fuzz-$t.log" || {
    tail -n 60 "$dir/fuzz-$t.log" >&2
    echo "fuzz: $t: a finding, saved in $dir/findings/ (see docs/fuzzing.md)" >&2
    exit 1
  }
  grep -E "^stat::number_of_executed_units|^stat::new_units_added" "$dir/fuzz-$t.log" |
    sed "s/^/fuzz: $t: /"
done
