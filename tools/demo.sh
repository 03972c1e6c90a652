#!/usr/bin/env bash
# The main job on an embedded default, no root or vcan needed: builds vimu, writes a test
# pattern as classic CAN frames (a candump -L log), and decodes it back into SI samples.
# (Becomes the emulator -> host demo when those land.)
# Usage: tools/demo.sh
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target vimu >/dev/null
vimu=build/release/tools/vimu
out=${VIMU_DEMO_DIR:-build/demo}
mkdir -p "$out"
"$vimu" pattern --profile course --count 2000 -o "$out/pattern.log"
echo "First frames of $out/pattern.log (candump -L format; replay with canplayer):"
head -n 6 "$out/pattern.log"
echo
echo "Decoded (vimu decode $out/pattern.log), first samples:"
"$vimu" decode --format text "$out/pattern.log" 2>"$out/summary.txt" >"$out/decoded.txt"
head -n 5 "$out/decoded.txt"
echo "..."
cat "$out/summary.txt"
"$vimu" decode --format csv "$out/pattern.log" >"$out/decoded.csv" 2>/dev/null
"$vimu" dbc --profile course -o "$out/vimu.dbc"
echo
echo "Wrote $out/pattern.log, $out/decoded.csv (SI units) and $out/vimu.dbc (for CAN tools)."
