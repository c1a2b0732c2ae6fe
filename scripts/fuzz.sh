#!/usr/bin/env bash
# Fuzzes the scene reader (Scene::from_string with --set overrides; tests/fuzz/) with
# libFuzzer for a bounded time on one core, from a seed corpus of scenes/*.toml and the bad
# inputs of tests/apps/bad_input_test.cpp (tests/fuzz/seeds/), and prints executions and coverage.
# Installs clang and libFuzzer (Debian: clang, libclang-rt-14-dev) when missing, as root or
# with sudo; builds in its own directory (build-fuzz, clang, ASan + UBSan).
#   usage: scripts/fuzz.sh [SECONDS]       (default 60)
# A crash leaves crash-* in build-fuzz/artifacts/: copy it to tests/fuzz/regressions/ (the
# unit test SceneFuzzReplay replays it with g++), fix the bug, and note it in tests/fuzz/README.md.
# To refresh the committed corpus after a run:
#   rm tests/fuzz/corpus/*; build-fuzz/tests/fuzz/scene_fuzzer -merge=1 tests/fuzz/corpus build-fuzz/corpus
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
dir="${VOIDWAVE_FUZZ_DIR:-build-fuzz}"

packages=(clang libclang-rt-14-dev)
. scripts/lib/packages.sh
install_missing fuzz "${packages[@]}"

if [ ! -f "$dir/CMakeCache.txt" ]; then
  CXX=clang++ cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVOIDWAVE_FUZZ=ON -DVOIDWAVE_TESTS=OFF \
    -DVOIDWAVE_BENCHMARKS=OFF \
    -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer" >&2
fi
cmake --build "$dir" -j1 --target scene_fuzzer >&2

corpus="$dir/corpus"
mkdir -p "$corpus" "$dir/artifacts"
cp scenes/*.toml tests/fuzz/seeds/* tests/fuzz/corpus/* "$corpus"/
find tests/fuzz/regressions -type f ! -name README.md -exec cp {} "$corpus"/ \;
# TOML words, section and key names: libFuzzer splices them into inputs.
dict="$dir/scene.dict"  # read as scene.dict from $dir below
{
  for w in '[' ']' '=' '"' '.' ',' '#' 'true' 'false' 'inf' 'nan' '-inf' '1e308' '\n' '[[' ']]' '{' '}' "'''" '"""'; do
    printf '"%s"\n' "$(printf '%s' "$w" | sed 's/\\/\\\\/g; s/"/\\"/g')"
  done
  sed -n 's/^path = "\([a-z_.]*\)"$/\1/p' common/schema/scene.toml common/schema/dem.toml |
    sort -u | while read -r k; do printf '"%s"\n' "$k"; printf '"%s"\n' "${k##*.}"; done
} > "$dict"

echo "fuzz: $seconds s on one core, corpus $(ls "$corpus" | wc -l) files" >&2
# -jobs=1: one fuzzing process (one core) whose log is fuzz-0.log in the working directory.
set +e
(cd "$dir" && ./tests/fuzz/scene_fuzzer -max_total_time="$seconds" -jobs=1 -workers=1 -print_final_stats=1 \
  -dict=scene.dict -max_len=4096 -timeout=10 -artifact_prefix=artifacts/ corpus > fuzz.log 2>&1)
status=$?
set -e
log="$dir/fuzz-0.log"
[ -f "$log" ] || log="$dir/fuzz.log"
grep -E "ERROR|SUMMARY|crash-|deadly signal" "$log" | head -n 20 || true
edges=$(sed -n 's/.*Loaded 1 modules *(\([0-9]*\) inline 8-bit counters).*/\1/p' "$log" | head -n 1)
last=$(grep -E "^#[0-9]+" "$log" | tail -n 1)
echo "fuzz: instrumented edges: ${edges:-?}"
echo "fuzz: last status: $last"
grep -E "stat::number_of_executed_units|stat::average_exec_per_sec|stat::new_units_added|stat::peak_rss_mb" "$log" || true
ls "$dir/artifacts" | sed 's/^/fuzz: artifact /'
exit "$status"
