#!/usr/bin/env bash
# Firmware speed: Google Benchmark times per 6-axis sample (every error term on, classic CAN
# framing and CRCs; frames only, as the boards, and the course once more with the truth pose),
# and callgrind's instruction count per sample of frames only (repeatable on any load).
# Usage: tools/bench-firmware.sh      (builds the release preset first)
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release >/dev/null
cmake --build --preset release --target bench_firmware count_firmware_steps >/dev/null
build/release/tests/bench/bench_firmware --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
steps=20000
for motion in static course; do
  log=$(mktemp)
  valgrind --tool=callgrind --callgrind-out-file=/dev/null build/release/tests/bench/count_firmware_steps 0 "$motion" 2>"$log" >/dev/null
  base=$(grep -E "refs:" "$log" | sed -E 's/.*refs: *([0-9,]+).*/\1/' | tr -d ,)
  valgrind --tool=callgrind --callgrind-out-file=/dev/null build/release/tests/bench/count_firmware_steps "$steps" "$motion" 2>"$log" >/dev/null
  total=$(grep -E "refs:" "$log" | sed -E 's/.*refs: *([0-9,]+).*/\1/' | tr -d ,)
  rm -f "$log"
  echo "callgrind, $motion motion, classic CAN: $(( (total - base) / steps )) instructions per sample (incl. the digest loop)"
done
