#!/usr/bin/env bash
# Checks the installed package: installs the build into a temporary prefix, builds and
# runs tests/consumer (find_package(blowout), blowout::model only) against it and against
# the build tree, and checks that the installed `blowout reproduce` finds its plotting
# script without the source tree. Usage: tools/check-install.sh [BUILD_DIR] (default build).
set -euo pipefail
src="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$(cd "${1:-$src/build}" && pwd)"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/blowout-check-install.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
prefix="$tmp/prefix"

step() { echo "check-install: $*"; }
fail() {
  echo "check-install: FAILED: $*" >&2
  exit 1
}

step "installing $build into $prefix"
cmake --install "$build" --prefix "$prefix" >"$tmp/install.log" || {
  cat "$tmp/install.log" >&2
  fail "cmake --install"
}
for f in bin/blowout include/blowout/simulator.hpp include/blowout/version.hpp \
  share/blowout/tools/plot_run.py share/blowout/tools/plot_style.py \
  share/blowout/tools/plot_reproduction.py share/blowout/scenarios/example.toml \
  lib/cmake/blowout/blowoutConfig.cmake lib/cmake/blowout/blowoutConfigVersion.cmake; do
  [[ -e "$prefix/$f" ]] || fail "$f was not installed"
done
# The physics layer's exported interface names no file-format library.
if grep -Eiq 'toml|nlohmann' "$prefix"/lib/cmake/blowout/blowout-model-targets*.cmake; then
  fail "blowout::model's exported interface mentions TOML or JSON"
fi

consumer() {  # NAME CMAKE-ARGS...: configures, builds and runs tests/consumer
  local name="$1"
  shift
  cmake -S "$src/tests/consumer" -B "$tmp/$name" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" \
    >"$tmp/$name.log" 2>&1 && cmake --build "$tmp/$name" >>"$tmp/$name.log" 2>&1 || {
    cat "$tmp/$name.log" >&2
    fail "building the consumer ($name)"
  }
  local out
  out="$("$tmp/$name/consumer")" || fail "the consumer ($name) exited with $?"
  [[ "$out" == *"max_lateral_deviation_m"* ]] || fail "unexpected consumer output: $out"
  step "consumer ($name): $out"
}
consumer installed -DCMAKE_PREFIX_PATH="$prefix"
consumer build-tree -Dblowout_DIR="$build"

# The Python module, when the build has it: installed into the prefix's site-packages and
# importable from there (outside the source and build trees).
if grep -q '^BLOWOUT_PYTHON:BOOL=ON' "$build/CMakeCache.txt"; then
  pydir="$(sed -n 's/^BLOWOUT_PYTHON_INSTALL_DIR:[A-Z]*=//p' "$build/CMakeCache.txt")"
  pyexe="$(sed -n 's/^Python3_EXECUTABLE:[A-Z]*=//p' "$build/CMakeCache.txt")"
  [[ -f "$prefix/$pydir/blowout/__init__.py" ]] || fail "$pydir/blowout/__init__.py was not installed"
  ls "$prefix/$pydir/blowout/"_core*.so >/dev/null 2>&1 || fail "$pydir/blowout/_core*.so was not installed"
  out="$(cd "$tmp" && PYTHONPATH="$prefix/$pydir" "${pyexe:-/usr/bin/python3}" -c '
import blowout
r = blowout.run(None, {"controller.type": "smc"}, timeseries=False)
print(blowout.__file__, r.metrics["max_lateral_deviation_m"])' 2>&1)" || fail "the installed module does not import or run: $out"
  [[ "$out" == "$prefix/$pydir/blowout/__init__.py "* ]] || fail "imported another blowout module: $out"
  step "python module ($pydir): $out"
fi

step "installed blowout reproduce --only fl-brake-smc"
(cd "$tmp" && "$prefix/bin/blowout" reproduce --out "$tmp/r" --only fl-brake-smc \
  --python /usr/bin/python3 >"$tmp/reproduce.log" 2>&1) || {
  cat "$tmp/reproduce.log" >&2
  fail "blowout reproduce"
}
grep -q "$prefix/share/blowout/tools/plot_reproduction.py" "$tmp/reproduce.log" ||
  fail "reproduce did not use the installed plotting script: $(cat "$tmp/reproduce.log")"
# (reproduce fails when the script does; one case alone makes no comparison figure)
for f in summary.md index.md cases/fl-brake-smc/summary.json; do
  [[ -s "$tmp/r/$f" ]] || fail "reproduce wrote no $f"
done
step "installed blowout plot"
(cd "$tmp" && "$prefix/bin/blowout" plot "$tmp/r/cases/fl-brake-smc" --out "$tmp/run.png" \
  >"$tmp/plot.log" 2>&1) || fail "blowout plot: $(cat "$tmp/plot.log")"
[[ -s "$tmp/run.png" ]] || fail "blowout plot wrote no figure"
step "OK"
