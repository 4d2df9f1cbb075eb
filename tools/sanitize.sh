#!/usr/bin/env bash
# The checking build: AddressSanitizer + UndefinedBehaviorSanitizer (any report fatal) in
# build-asan/ (RelWithDebInfo), then the whole test suite but the install check. Extra
# arguments go to ctest. Fails on a failed test or on any sanitizer report, even one in
# a child process whose exit code a test did not look at. The Python module is left out
# of this build: /usr/bin/python3 is not built with the sanitizers, so it cannot load an
# instrumented module without preloading their runtime, and then reports the
# interpreter's own allocations; the module's C++ is the library the other tests cover.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash tools/install-deps.sh
dir=build-asan
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBLOWOUT_SANITIZE=ON \
  -DBLOWOUT_BUILD_BENCHMARKS=OFF -DBLOWOUT_PYTHON=OFF >/dev/null
cmake --build "$dir" -j "$(nproc)"
reports="$PWD/$dir/sanitizer-reports"
rm -rf "$reports"
mkdir -p "$reports"
export ASAN_OPTIONS="log_path=$reports/asan:exitcode=99:detect_leaks=1:strict_string_checks=1"
export UBSAN_OPTIONS="log_path=$reports/ubsan:exitcode=99:print_stacktrace=1:halt_on_error=1"
status=0
ctest --test-dir "$dir" --output-on-failure -j "$(nproc)" -LE install "$@" || status=$?
if compgen -G "$reports/*" >/dev/null; then
  echo "sanitize: sanitizer reports in $reports:" >&2
  head -n 40 "$reports"/* >&2
  exit 1
fi
exit "$status"
