#!/usr/bin/env bash
# A real visual-inertial odometry on vimu's datasets (measured, not asserted): Basalt's
# basalt_vio (TUM's open-source VIO, ROS-free, built from its own sources outside this
# repository: docs/camera.md#a-real-vio-on-vimus-data) reads each EuRoC folder `vimu synth`
# writes with the calibration vimu wrote beside it (basalt_calibration.json) and Basalt's own
# EuRoC configuration. Per dataset: initialised or not, tracked to the end or not, tracked
# features per frame, the ATE RMSE after SE(3) alignment and as % of the path length
# (tools/vio_bench_eval.py).
# Datasets: the course with the EuRoC stereo rig and with the course's mono camera (course and
# euroc-adis16448 profiles), both trajectories of ../shared/data with the EuRoC rig, and the
# course and EuRoC flight with a digital twin of a real ADIS16405 (vimu allan --profile-out of
# ../shared/data/adis16405_static_unit2); a trajectory or record that is absent is skipped, said.
# Basalt reads two cameras: for a mono rig, cam1 is cam0 (a link in a view of the dataset) and
# Basalt's calibration names only cam0, so only cam0 is tracked.
# Usage: tools/vio-bench.sh BASALT_BUILD_DIR [WORK_DIR]   (BASALT_BUILD_DIR holds basalt_vio;
#        its source tree's data/euroc_config.json is BASALT_BUILD_DIR/../data/)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
basalt_build=$(cd "${1:?usage: tools/vio-bench.sh BASALT_BUILD_DIR [WORK_DIR]}" && pwd)
vio="$basalt_build/basalt_vio"
config="$basalt_build/../data/euroc_config.json"
[ -x "$vio" ] || { echo "vio-bench: no basalt_vio in $basalt_build" >&2; exit 1; }
[ -f "$config" ] || { echo "vio-bench: no Basalt EuRoC config at $config" >&2; exit 1; }
work=${2:-$(mktemp -d)}
mkdir -p "$work"
cmake --preset release >/dev/null
cmake --build --preset release --target vimu >/dev/null
vimu="$root/build/release/tools/vimu"
data="$root/../shared/data"
euroc="$data/euroc_V1_02_medium/groundtruth_200Hz.csv"
tum="$data/tum_rgbd_fr1_xyz/groundtruth.txt"
record="$data/adis16405_static_unit2/imu0.csv.gz"
python=/usr/bin/python3
[ -x "$python" ] || python=python3

if [ -f "$record" ] && [ ! -f "$work/twin.yaml" ]; then
  "$vimu" allan "$record" --profile-out "$work/twin.yaml" >/dev/null
fi

# name | synth's motion and camera | profile option
datasets=(
  "course-euroc-rig-course|--course --duration 30 --camera euroc|--profile course"
  "course-euroc-rig-euroc|--course --duration 30 --camera euroc|--profile euroc-adis16448"
  "course-mono-course|--course --duration 30 --camera course|--profile course"
  "course-mono-euroc|--course --duration 30 --camera course|--profile euroc-adis16448"
  "v1_02-euroc-rig-euroc|$euroc --camera euroc|--profile euroc-adis16448"
  "fr1_xyz-euroc-rig-euroc|$tum --camera euroc|--profile euroc-adis16448"
  "course-euroc-rig-twin|--course --duration 30 --camera euroc|--profile-file $work/twin.yaml"
  "v1_02-euroc-rig-twin|$euroc --camera euroc|--profile-file $work/twin.yaml"
)

printf '%-26s %-5s %-4s %9s %9s %9s %8s %7s\n' dataset init end features min_feat "ATE [m]" "path [m]" "ATE %"
for entry in "${datasets[@]}"; do
  IFS='|' read -r name motion profile <<<"$entry"
  set -- $motion
  if [ "$1" != "--course" ] && [ ! -f "$1" ]; then echo "$name: skipped ($1 is absent)"; continue; fi
  case "$profile" in *twin.yaml) [ -f "$work/twin.yaml" ] || { echo "$name: skipped ($record is absent)"; continue; } ;; esac
  dataset="$work/$name"
  if [ ! -d "$dataset/mav0" ]; then
    # shellcheck disable=SC2086
    "$vimu" synth $motion $profile --images --output "$dataset" >"$work/$name.synth.log" 2>&1
  fi
  view="$work/$name.view"  # what basalt_vio reads: the dataset, with cam1 -> cam0 for a mono rig
  rm -rf "$view" && mkdir -p "$view/mav0"
  for folder in "$dataset"/mav0/*; do ln -s "$folder" "$view/mav0/"; done
  [ -d "$dataset/mav0/cam1" ] || ln -s "$dataset/mav0/cam0" "$view/mav0/cam1"
  run="$work/$name.basalt"
  rm -rf "$run" && mkdir -p "$run"
  (cd "$run" && "$vio" --dataset-path "$view" --dataset-type euroc --cam-calib "$dataset/basalt_calibration.json" \
      --config-path "$config" --show-gui 0 --result-path result.json --save-trajectory tum --num-threads 2 >basalt.log 2>&1) || true
  "$python" tools/vio_bench_eval.py "$dataset" "$run/trajectory.txt" "$run/features.csv" >"$run/score.json"
  "$python" - "$run/score.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
f = lambda v, p: "-" if v is None else f"{v:.{p}f}"
print(f"{s['dataset']:<26} {'yes' if s['initialised'] else 'NO':<5} {'yes' if s['tracked_to_end'] else 'NO':<4} "
      f"{s['features_per_frame']['mean']:9.1f} {s['features_per_frame']['min']:9d} {f(s['ate_rmse_m'], 4):>9} "
      f"{f(s['path_m'], 1):>8} {f(s['ate_percent'], 3):>7}")
PY
done
echo "vio-bench: datasets, Basalt's logs and scores in $work"
