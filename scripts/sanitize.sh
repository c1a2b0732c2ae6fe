#!/usr/bin/env bash
# The unit and regression tests under AddressSanitizer and UndefinedBehaviorSanitizer, in
# their own build directory (build-asan). Run by CI after scripts/test.sh; needs what
# scripts/setup.sh installs (run that, or scripts/test.sh, first).
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${VOIDWAVE_ASAN_DIR:-build-asan}"
if [ ! -f "$dir/CMakeCache.txt" ]; then
  # -O1 -g1 (line tables: file:line in every report): the build is CI's longest step, and
  # these compile 2.3-2.5x faster than -O2 -g (twofluid/src/column.cpp 36.8 -> 14.5 s,
  # tests/apps/accepted_scene_test.cpp 52.5 -> 22.6 s, measured on 2 cores).
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVOIDWAVE_WERROR=ON -DVOIDWAVE_BENCHMARKS=OFF \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
    -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined" >&2
fi
# voidwave itself: the unit-labelled cli_version test runs it; import_unit_tests: the LAMMPS
# dump reader on hand-written (and broken) dumps.
cmake --build "$dir" -j "$(nproc)" --target voidwave voidwave_unit_tests voidwave_statistics_tests voidwave_regression_tests \
  dem_unit_tests dem_scene_tests import_unit_tests >&2
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1
exec ctest --test-dir "$dir" --output-on-failure -j "$(nproc)" -L "unit|regression"
