# Sourced by the results/ run scripts that run one CFD-DEM case per line of a cases file
# (results/cfd-dem-sensitivity/run.sh, results/ensemble-throughput/dem-step/run.sh). Needs bin,
# scene, out and duration set (results/lib/options.sh sets bin and out). run_case NAME
# [KEY=VALUE ...]: `voidwave dem` of the scene at dem.duration = $duration on one thread, no
# snapshots or PNGs, with the given --set overrides, into $out/NAME (its JSON summary
# $out/NAME.json, stderr $out/NAME.log, wall time $out/NAME.wall), then `voidwave analyze
# --discard 1` into $out/NAME.analysis.json. A case already done at this duration is kept
# (delete out/NAME to rerun it). run_cases: every line of $out/cases.txt, $jobs at a time.
run_case() {
  name="$1"; shift
  if [ -f "$out/$name.analysis.json" ] && [ -f "$out/$name/summary.json" ] &&
     ! grep -q '"interrupted"' "$out/$name/summary.json" &&
     grep -q "^duration = $duration\b" "$out/$name/scene.toml" 2>/dev/null; then
    return 0
  fi
  sets=(--set dem.duration="$duration" --set dem.snapshot_interval=0 --set dem.png_interval=0 --set dem.threads=1)
  for kv in "$@"; do sets+=(--set "$kv"); done
  start=$(date +%s.%N)
  "$bin" dem "$scene" "${sets[@]}" --out "$out/$name" --json > "$out/$name.json" 2> "$out/$name.log"
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" -v n="$name" 'BEGIN { printf "%s %.3f\n", n, b - a }' > "$out/$name.wall"
  "$bin" analyze "$out/$name" --discard 1 --json > "$out/$name.analysis.json" 2>> "$out/$name.log" || true
}
run_cases() {
  export -f run_case
  export bin scene out duration
  xargs -P "$jobs" -L 1 bash -c 'run_case "$@"' _ < "$out/cases.txt"
}
