#!/usr/bin/env bash
# A cold release build of one target (default: the vimu program) in a new folder, without
# ccache: the wall time, the CPU time, and the translation units that cost the most (from
# ninja's log). Usage: tools/bench-build.sh [TARGET] [JOBS] [FLAGS]
#   JOBS default: the core count; FLAGS replaces the release flags (-O3 -DNDEBUG), e.g. "-O0
#   -DNDEBUG" for the floor that parsing and the least code generation set. A unity build as
#   the release preset's (the libraries in batches of 8 files, the program in the groups of
#   tools/CMakeLists.txt); VIMU_UNITY=OFF builds every file on its own.
set -euo pipefail
cd "$(dirname "$0")/.."
target=${1:-vimu}
jobs=${2:-$(nproc)}
flags=${3:--O3 -DNDEBUG}
work=$(mktemp -d /tmp/vimu-bench-build.XXXXXX)
trap '[ -n "${VIMU_KEEP_BUILD:-}" ] && echo "kept $work" || rm -rf "$work"' EXIT
command -v ninja >/dev/null || { echo "bench-build: needs ninja (tools/install-deps.sh)"; exit 1; }
env -u CMAKE_CXX_COMPILER_LAUNCHER cmake -S . -B "$work" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=g++ \
  -DCMAKE_CXX_COMPILER_LAUNCHER= "-DCMAKE_CXX_FLAGS_RELEASE=$flags" "-DCMAKE_UNITY_BUILD=${VIMU_UNITY:-ON}" >/dev/null
start=$(date +%s.%N)
TIMEFORMAT='%U %S'  # bash's own time: the CPU of the build and every compiler it ran
{ time cmake --build "$work" -j "$jobs" --target "$target" >"$work/build.log" 2>&1 ||
    { tail -n 30 "$work/build.log"; exit 1; }; } 2>"$work/time.txt"
end=$(date +%s.%N)
read -r user sys <"$work/time.txt"
echo "cold release build ($flags, unity ${VIMU_UNITY:-ON}) of $target with -j $jobs: $(awk -v a="$start" -v b="$end" 'BEGIN {printf "%.1f", b - a}') s wall," \
  "$(awk -v u="$user" -v s="$sys" 'BEGIN {printf "%.1f", u + s}') s CPU ($(nproc) cores, g++ $(g++ -dumpversion))"
echo "costliest translation units (s):"
awk 'NR > 1 && $4 ~ /\.o$/ {printf "%7.1f %s\n", ($2 - $1) / 1000, $4}' "$work/.ninja_log" | sort -rn | head -n 10
