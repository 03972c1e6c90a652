#!/usr/bin/env bash
# The bit-exactness guard for work on the firmware's speed: builds tests/bench/output_digest
# against an earlier revision's firmware (in a temporary worktree) and against this checkout's,
# both native and on the portable 128-bit arithmetic with the MCU's build options, and requires
# every configuration's digest (frames, serial bytes, truth, biases) to be equal.
# Usage: tools/compare-firmware-output.sh [REVISION (default HEAD)] [STEPS (default 20000)]
set -euo pipefail
cd "$(dirname "$0")/.."
revision=${1:-HEAD}
steps=${2:-20000}
here=$(pwd)
work=$(mktemp -d)
trap 'git worktree remove --force "$work/tree" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT

targets=(--target firmware_output_digest firmware_output_digest_portable)

git worktree add --detach "$work/tree" "$revision" >/dev/null 2>&1 ||
  { echo "compare-firmware-output: no revision '$revision'" >&2; exit 2; }
# The revision may predate the digest: add this checkout's (it skips itself where it exists).
echo "add_subdirectory(\"$here/tests/bench/output_digest\" output_digest_probe)" >>"$work/tree/CMakeLists.txt"
cmake -S "$work/tree" -B "$work/before" -G Ninja -DCMAKE_BUILD_TYPE=Release -DVIMU_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$work/before" -j2 "${targets[@]}" >/dev/null
cmake --preset release >/dev/null
cmake --build --preset release "${targets[@]}" >/dev/null

status=0
for variant in firmware_output_digest firmware_output_digest_portable; do
  before=$(find "$work/before" -name "$variant" -type f | head -1)
  after=$(find "$here/build/release" -name "$variant" -type f | head -1)
  "$before" "$steps" >"$work/$variant.before"
  "$after" "$steps" >"$work/$variant.after"
  configurations=$(grep -vc refused "$work/$variant.after" || true)
  if diff "$work/$variant.before" "$work/$variant.after" >"$work/$variant.diff"; then
    echo "$variant: $configurations configurations x $steps samples, every digest equal to $revision's"
  else
    echo "$variant: DIFFERENT from $revision:" && cat "$work/$variant.diff"
    status=1
  fi
done
exit $status
