#!/usr/bin/env bash
# The main job on an embedded default, no root or vcan needed: builds vimu, runs the
# emulated IMU (course profile and trajectory, 10 s at 200 Hz, as fast as possible) into a
# candump -L log with its noise-free truth, and decodes the log back into SI samples.
# (Becomes the emulator -> host daemon demo when the daemon lands.)
# Usage: tools/demo.sh
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target vimu >/dev/null
vimu=build/release/tools/vimu
out=${VIMU_DEMO_DIR:-build/demo}
mkdir -p "$out"
"$vimu" emulate --profile course --motion course --duration 10 --fast --link "candump:$out/imu.log" --truth "$out/truth.csv"
echo "First frames of $out/imu.log (candump -L format; replay with canplayer):"
head -n 6 "$out/imu.log"
echo
echo "Decoded (vimu decode $out/imu.log), first samples:"
"$vimu" decode --format text "$out/imu.log" 2>"$out/summary.txt" >"$out/decoded.txt"
head -n 5 "$out/decoded.txt"
echo "..."
cat "$out/summary.txt"
"$vimu" decode --format csv "$out/imu.log" >"$out/decoded.csv" 2>/dev/null
"$vimu" dbc --profile course -o "$out/vimu.dbc"
echo
echo "Wrote $out/imu.log, $out/truth.csv (noise-free truth, EuRoC state CSV), $out/decoded.csv (SI units)"
echo "and $out/vimu.dbc (for CAN tools). Live: build/release/tools/vimu emulate --link pty (or can:vcan0)."
