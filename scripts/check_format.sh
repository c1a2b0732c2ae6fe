#!/usr/bin/env bash
# The tree is clang-format clean (issue 20): every tracked C++ source as .clang-format
# formats it. Fix with: git ls-files '*.cpp' '*.hpp' '*.h' | xargs clang-format -i
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format > /dev/null ||
  { echo "check_format: clang-format is not installed (scripts/setup.sh installs it)" >&2; exit 1; }
if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h')
else
  mapfile -t files < <(find . -path ./build -prune -o \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' \) -print)
fi
clang-format --style=file --dry-run --Werror "${files[@]}"
echo "check_format: ${#files[@]} files clang-format clean"
