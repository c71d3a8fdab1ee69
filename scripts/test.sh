#!/usr/bin/env bash
# test.sh: install what is missing, build, run the whole test suite with ctest
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/deps.sh
./scripts/build.sh
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure -j "$(nproc)"
