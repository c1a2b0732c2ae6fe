#!/usr/bin/env bash
# The main job on the built-in seed scene (PHYSICS.md §1, U = 0.030 m/s, vibrated):
# today the local linear stability analysis. Installs and builds what is missing first.
# Extra arguments go to `voidwave stability` (e.g. --json, --set key=value).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
exec "${VOIDWAVE_BUILD_DIR:-build}/apps/voidwave" stability "$@"
