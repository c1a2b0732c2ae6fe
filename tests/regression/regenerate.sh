#!/usr/bin/env bash
# Regenerates the committed regression references from the current build. Run it only
# when a change of results is intended and understood; commit the new files with a note
# of why they changed.  usage: tests/regression/regenerate.sh [BUILD_DIR]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${1:-$here/../../build}/apps/voidwave"
"$bin" stability --frequencies 1,2,3 --json 2>/dev/null > "$here/seed_stability.json"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$bin" twofluid --set twofluid.boundary=periodic --set twofluid.cells=64 --set twofluid.initial_amplitude=0.02 \
  --set twofluid.end_time=3 --set twofluid.output_interval=0.5 --set "twofluid.probe_heights=[0.01, 0.03]" \
  --out "$tmp" > /dev/null 2>&1
cp "$tmp/probes.csv" "$here/periodic_probes.csv"
