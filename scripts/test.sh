#!/usr/bin/env bash
# The test suite: installs and builds what is missing, then runs every ctest test
# (labels: unit, verification, regression). Extra arguments go to ctest (e.g. -L unit).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
exec ctest --test-dir "${VOIDWAVE_BUILD_DIR:-build}" --output-on-failure -j "$(nproc)" "$@"
