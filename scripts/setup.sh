#!/usr/bin/env bash
# Set-up for a fresh Debian 12 machine: installs the packages voidwave needs (only the
# missing ones; needs root or sudo), then configures and builds into build/.
# Used by scripts/main.sh and scripts/test.sh; safe to run again (does nothing new).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  g++ cmake make pkg-config
  libeigen3-dev libsundials-dev libfftw3-dev libceres-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  gnuplot-nox
  libopenmpi-dev openmpi-bin python3
  lammps
  clang-format
)
# Open MPI: `mpirun -np N voidwave pipeline` (issue 8; the build works without it).
# python3: the results/ scripts and the pipeline test's checks.
# lammps: `lmp` for the external example of `voidwave import lammps` (tests/import/, issue 21).
# clang-format: the tree's formatting check (scripts/check_format.sh, ctest clang_format).
. scripts/lib/packages.sh
install_missing setup "${packages[@]}"

build_dir="${VOIDWAVE_BUILD_DIR:-build}"
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DVOIDWAVE_WERROR=ON >&2
fi
cmake --build "$build_dir" -j "$(nproc)" >&2
