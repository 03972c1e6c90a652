#!/usr/bin/env bash
# Camera figures (measured, not asserted): rendering speed on one core (bench_camera, 752 x 480)
# and the time to write a 60 s stereo dataset on the course: IMU 200 Hz, ground truth, 20 Hz
# 752 x 480 radial-tangential images, PNGs, and with --mcap also the ROS 2 bag (zstd) -- for the
# EuRoC rig itself (--camera euroc: it looks up, at the room's ceiling) and for an EuRoC-like
# pair looking sideways across the room (its far side 40-60 m off: texels under a pixel, the
# renderer's slowest case).
# Usage: tools/bench-camera.sh [SECONDS=60]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
cmake --preset release >/dev/null
cmake --build --preset release --target vimu bench_camera >/dev/null
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
build/release/tests/bench/bench_camera --benchmark_min_time=2
cat > "$work/camchain.yaml" <<'YAML'
cam0:
  camera_model: pinhole
  intrinsics: [458.654, 457.296, 367.215, 248.375]
  distortion_model: radtan
  distortion_coeffs: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
  resolution: [752, 480]
  T_cam_imu: [[0, -1, 0, 0.04], [0, 0, 1, -0.03], [-1, 0, 0, 0.05], [0, 0, 0, 1]]
cam1:
  camera_model: pinhole
  intrinsics: [457.587, 456.134, 379.999, 255.238]
  distortion_model: radtan
  distortion_coeffs: [-0.28368365, 0.07451284, -0.00010473, -3.555907e-05]
  resolution: [752, 480]
  T_cam_imu: [[0, -1, 0, -0.07], [0, 0, 1, -0.03], [-1, 0, 0, 0.05], [0, 0, 0, 1]]
YAML
for rig in euroc "$work/camchain.yaml"; do
  for mcap in "" "--mcap $work/ds.mcap"; do
    rm -rf "$work/ds" "$work/ds.mcap"
    start=$(date +%s.%N)
    # shellcheck disable=SC2086
    build/release/tools/vimu synth --course --duration "$seconds" --camera "$rig" --images --output "$work/ds" $mcap >/dev/null
    end=$(date +%s.%N)
    pngs=$(du -sh "$work/ds/mav0/cam0/data" "$work/ds/mav0/cam1/data" -c | tail -n1 | cut -f1)
    bag=""
    [ -n "$mcap" ] && bag=", bag $(du -sh "$work/ds.mcap" | cut -f1)"
    echo "$( [ "$rig" = euroc ] && echo "EuRoC rig" || echo "sideways pair"): a ${seconds} s stereo dataset${mcap:+ and its MCAP bag}:" \
         "$(echo "$end - $start" | bc) s ($(find "$work/ds" -name '*.png' | wc -l) PNGs, $pngs$bag)"
  done
done
