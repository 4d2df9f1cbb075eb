#!/usr/bin/env bash
# The main job: installs the Debian packages blowout needs, builds the `blowout` command
# only (not the tests, the benchmarks or the Python module: tools/test.sh builds those)
# and reproduces the paper's study into results/paper (or the directory given).
# Measured on 2 cores: about 2 minutes for the first build, then 20 s for the study.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out=${1:-results/paper}
bash tools/install-deps.sh
start=$SECONDS
if [[ ! -x build/blowout ]]; then
  echo "reproduce: building the blowout command into build/ (the first time: about 2 minutes on 2 cores)"
fi
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --target blowout -j "$(nproc)"
echo "reproduce: built build/blowout in $((SECONDS - start)) s; running the study (about 20 s on 2 cores)"
./build/blowout reproduce --out "$out"
echo "reproduce: done in $((SECONDS - start)) s; the command is build/blowout (README: Quick start)"
