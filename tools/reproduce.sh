#!/usr/bin/env bash
# The main job: installs the Debian packages blowout needs, builds the `blowout` command
# only (not the tests, the benchmarks or the Python module: tools/test.sh builds those)
# and reproduces the paper's study into results/paper (or the directory given).
# Measured on the 2-core development machine: the first build takes 80 CPU-seconds
# (3.5 min of wall time while other builds shared the cores), the study with its
# figures 26 s.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out=${1:-results/paper}
bash tools/install-deps.sh
start=$SECONDS
if [[ ! -x build/blowout ]]; then
  echo "reproduce: building the blowout command into build/ (the first time: 1-4 minutes on 2 cores)"
fi
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --target blowout -j "$(nproc)"
echo "reproduce: built build/blowout in $((SECONDS - start)) s; running the study (about 30 s on 2 cores)"
./build/blowout reproduce --out "$out"
echo "reproduce: done in $((SECONDS - start)) s; the command is build/blowout (README: Quick start)"
