#!/usr/bin/env bash
# `cmake --install` and find_package(voidwave) (issue 21): installs BUILD_DIR into a fresh
# prefix, checks the installed command (--version) and scenes, then configures, builds and
# runs a project outside the tree (consumer/) against the installed package; its local
# stability of the installed seed scene must equal the installed `voidwave stability --json`
# to the last digit (the same library code on the same input).
# usage: install_test.sh BUILD_DIR WORK_DIR
set -euo pipefail
build="$1" work="$2"
here="$(cd "$(dirname "$0")" && pwd)"
rm -rf "$work" && mkdir -p "$work"
prefix="$work/prefix"

cmake --install "$build" --prefix "$prefix" > "$work/install.log"
for f in bin/voidwave share/voidwave/scenes/seed.toml include/voidwave/stability/local.hpp \
         include/voidwave/common/scene.hpp lib/cmake/voidwave/voidwaveConfig.cmake \
         lib/cmake/voidwave/voidwaveConfigVersion.cmake lib/cmake/voidwave/voidwaveTargets.cmake; do
  [ -e "$prefix/$f" ] || { echo "FAIL: $f not installed under $prefix" >&2; exit 1; }
done
"$prefix/bin/voidwave" --version | grep -Eq '^voidwave [0-9]+\.[0-9]+\.[0-9]+ \(git [^)]+\)$' \
  || { echo "FAIL: installed voidwave --version: $("$prefix/bin/voidwave" --version)" >&2; exit 1; }

cmake -S "$here/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
  > "$work/consumer-configure.log" || { cat "$work/consumer-configure.log" >&2; exit 1; }
cmake --build "$work/consumer" > "$work/consumer-build.log" 2>&1 || { cat "$work/consumer-build.log" >&2; exit 1; }
result="$("$work/consumer/consumer")" || { echo "FAIL: the consumer failed" >&2; exit 1; }
read -r rate class <<< "$result"
expected=$("$prefix/bin/voidwave" stability "$prefix/share/voidwave/scenes/seed.toml" --json 2> /dev/null |
  python3 -c 'import json, sys; j = json.load(sys.stdin); print(repr(j["max_temporal_growth_rate"]), j["classification"])')
python3 - "$rate" "$class" $expected <<'PY'
import sys
rate, cls, want_rate, want_cls = float(sys.argv[1]), sys.argv[2], float(sys.argv[3]), sys.argv[4]
if rate != want_rate or cls != want_cls:
    sys.exit(f"FAIL: consumer {rate!r} {cls} != voidwave stability {want_rate!r} {want_cls}")
print(f"consumer: max temporal growth {rate!r} 1/s, {cls}: equals the installed voidwave stability")
PY
echo "install test: passed"
