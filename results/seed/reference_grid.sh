#!/usr/bin/env bash
# The seed paper's figures and claims on the reference grid (issue 16: the seed grid, 10 mm
# cells; README "The seed's claims on the reference grid"), from the seed-grid ensembles of
# ensemble.sh instead of the single fine-grid runs of run.sh:
#   reference-grid/claims-table.{md,csv}  every number behind the claims, members' mean +-
#                                         s/sqrt(n) (claims.py)
#   reference-grid/regimes.png            the 2 Hz harmonic versus height of the four cases,
#                                         ensemble mean +- member scatter
#   reference-grid/fig45-probe.png        phase-locked phi and v at 5 cm and their spectra,
#                                         every member
#   reference-grid/dispersion.png         every member's mean-square displacement
#   reference-grid/fig2-snapshots.png     four snapshots 0.05 s apart, U = 0.030 vibrated, and
#   reference-grid/fig3-velocity.png      the velocity window at 5 cm, frames 0.2 s apart:
#   reference-grid/spacetime.png          pictures of one member (member 1, rerun with
#                                         snapshots every 0.05 s: dem.snapshot_interval only
#                                         adds output, the bed's trajectory is the same)
# usage: results/seed/reference_grid.sh [seed|fine]   (needs OUT/GRID/<case>/m* from
#        `results/seed/ensemble.sh --grids GRID`, OUT default results/seed/out/ensemble;
#        the member rerun takes ~5 min on one core and is kept). GRID seed (the default, the
#        reference grid) writes reference-grid/, fine writes fine-grid/: the same figures
#        from the fine-grid ensembles.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${VOIDWAVE_BIN:-$here/../../build/apps/voidwave}"
grid="${1:-seed}"
case "$grid" in
  seed) dest="$here/reference-grid" ;;
  fine) dest="$here/fine-grid" ;;
  *) echo "usage: $0 [seed|fine]" >&2; exit 2 ;;
esac
ens="${OUT:-$here/out/ensemble}/$grid"
work="$here/out/$(basename "$dest")"
mkdir -p "$dest" "$work"
for c in u030-vibrated u030-still u018-vibrated u018-still; do
  [ -f "$ens/$c/ensemble/ensemble_summary.json" ] ||
    { echo "reference_grid: $ens/$c has no analysed ensemble: run results/seed/ensemble.sh --grids $grid first" >&2; exit 2; }
done
python3 "$here/claims.py" "$ens" "$dest/claims-table"
# Member 1 of the vibrated U = 0.030 case again, with snapshots every 0.05 s (Fig. 2's).
pic="$work/u030-vibrated-m1-snapshots"
if [ ! -f "$pic/summary.json" ] || grep -q '"interrupted"' "$pic/summary.json"; then
  "$bin" dem "$ens/u030-vibrated/m1/scene.toml" --set dem.snapshot_interval=0.05 --set dem.png_interval=0 \
    --set dem.threads=1 --out "$pic" --json > "$work/u030-vibrated-m1-snapshots.json" 2> "$work/u030-vibrated-m1-snapshots.log"
fi
# The rerun must be the member's trajectory: the same probe record, byte for byte.
cmp -s <(grep -v '^#' "$pic/probes.csv") <(grep -v '^#' "$ens/u030-vibrated/m1/probes.csv") ||
  { echo "reference_grid: the rerun of member 1 differs from the member (probes.csv)" >&2; exit 3; }
"$bin" analyze "$pic" --discard 1 --frames 5:0.05:4 > /dev/null
mkdir -p "$work/fig2" && cp "$pic/analysis/"frame_*.csv "$work/fig2/"
"$bin" analyze "$pic" --discard 1 --frames 5:0.2:4 > /dev/null
mkdir -p "$work/fig3" && cp "$pic/analysis/"frame_*.csv "$work/fig3/"
if ! command -v gnuplot > /dev/null; then
  echo "warning: gnuplot not found: tables in $dest, no PNG drawn" >&2
  exit 0
fi
n_vib=$(find "$ens/u030-vibrated" -maxdepth 1 -type d -name 'm[0-9]*' | wc -l)
gnuplot -e "dir='$work/fig2'; outfile='$dest/fig2-snapshots.png'" "$here/fig2.gp"
gnuplot -e "dir='$work/fig3'; outfile='$dest/fig3-velocity.png'; zc=0.05" "$here/fig3.gp"
gnuplot -e "file='$pic/analysis/spacetime.csv'; outfile='$dest/spacetime.png'" "$here/spacetime.gp"
gnuplot -e "dir='$ens/u030-vibrated'; n=$n_vib; tag='0.050'; grid='$grid'; outfile='$dest/fig45-probe.png'" "$here/fig45-members.gp"
gnuplot -e "dir='$ens'; grid='$grid'; outfile='$dest/regimes.png'" "$here/regimes-ensemble.gp"
gnuplot -e "dir='$ens/u030-vibrated'; n=$n_vib; grid='$grid'; outfile='$dest/dispersion.png'" "$here/dispersion-members.gp"
echo "reference_grid ($grid grid): figures and claims-table in $dest"
