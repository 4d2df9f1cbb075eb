#!/usr/bin/env bash
# The main job: builds blowout (installing the Debian packages it needs) and reproduces
# the paper's study into results/paper (or the directory given).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out=${1:-results/paper}
bash tools/build.sh
./build/blowout reproduce --out "$out"
