#!/usr/bin/env bash
# The main job on the built-in seed scene (PHYSICS.md §1: the CFD-DEM seed bed, U = 0.030 m/s,
# vibrated at 2 Hz): `voidwave pipeline --size quick` (issue 8) - forced CFD-DEM runs, the
# fits of P_p and mu_p, twofluid and linear stability with them, the stability map, and
# pipeline-out/report.md with its figures; under 10 minutes on 2 cores. Installs and builds
# what is missing first. Extra arguments go to `voidwave pipeline` (e.g. --size full,
# --out DIR, --set key=value); run it again to continue a stopped pipeline.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
exec "${VOIDWAVE_BUILD_DIR:-build}/apps/voidwave" pipeline "$@"   # --size quick is the default
