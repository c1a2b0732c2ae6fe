#!/usr/bin/env bash
# `voidwave --version` (issue 21): "voidwave VERSION (git REVISION)" with the project version;
# built from this git tree the revision is `git describe --always --dirty` of it, and
# cmake/git_revision.cmake outside any git tree gives "unknown".
# usage: version_test.sh VOIDWAVE_BIN VERSION SOURCE_DIR
set -euo pipefail
bin="$1" version="$2" source="$3"
line="$("$bin" --version)"
[[ "$line" =~ ^voidwave\ ${version//./\\.}\ \(git\ ([^\)]+)\)$ ]] || { echo "FAIL: voidwave --version printed '$line'" >&2; exit 1; }
revision="${BASH_REMATCH[1]}"
if git -C "$source" rev-parse --git-dir > /dev/null 2>&1; then
  commit="$(git -C "$source" rev-parse --short HEAD)"
  # The binary is from the last build: its revision names a commit (HEAD unless a commit
  # came after that build) with "-dirty" when the tree had changes then.
  [[ "$revision" =~ ^[0-9a-f]{7,}(-dirty)?$ || "$revision" == *-g* ]] \
    || { echo "FAIL: revision '$revision' is not a git describe of $source (HEAD $commit)" >&2; exit 1; }
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
printf '@VOIDWAVE_VERSION@ @VOIDWAVE_GIT_REVISION@\n' > "$tmp/in"
GIT_CEILING_DIRECTORIES="$tmp" cmake -DSOURCE_DIR="$tmp" -DVOIDWAVE_VERSION="$version" -DTEMPLATE="$tmp/in" \
  -DOUTPUT="$tmp/out" -P "$source/cmake/git_revision.cmake"
[ "$(cat "$tmp/out")" = "$version unknown" ] || { echo "FAIL: outside git: '$(cat "$tmp/out")', expected '$version unknown'" >&2; exit 1; }
echo "version test: passed ($line)"
