#!/usr/bin/env bash
# Builds everything and runs the whole test suite (GoogleTest and the install check,
# through ctest). Extra arguments go to ctest (e.g. -LE install: all but the install check).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash tools/build.sh
ctest --test-dir build --output-on-failure -j "$(nproc)" "$@"
