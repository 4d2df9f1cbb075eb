#!/usr/bin/env bash
# Builds everything and runs the whole test suite (GoogleTest through ctest).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash tools/build.sh
ctest --test-dir build --output-on-failure -j "$(nproc)"
