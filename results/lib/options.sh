# Sourced by the results/ run scripts that take [--smoke] [-P jobs], with the script's
# arguments: `. "$here/../lib/options.sh" "$@"` (the script sets `here`, its own folder, and
# `usage` before). Sets bin (the voidwave binary: VOIDWAVE_BIN or the build tree's), out
# ($here/out), smoke (1 with --smoke, else 0) and jobs (-P N: runs at a time, default 1);
# anything else is results_usage: prints "usage: SCRIPT $usage" and exits 2.
bin="${VOIDWAVE_BIN:-$here/../../build/apps/voidwave}"
out="$here/out"
results_usage() {
  echo "usage: $0 $usage" >&2
  exit 2
}
results_options() {
  smoke=0 jobs=1
  while [ $# -gt 0 ]; do
    case "$1" in
      --smoke) smoke=1; shift ;;
      -P) [ $# -ge 2 ] || results_usage; jobs="$2"; shift 2 ;;
      *) results_usage ;;
    esac
  done
}
results_options "$@"
