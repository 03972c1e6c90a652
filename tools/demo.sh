#!/usr/bin/env bash
# The main job on an embedded default, no root or vcan needed: builds vimu and runs
# `vimu demo`: the emulated IMU (course profile and trajectory, 200 Hz) streams over a pty in
# real time for 30 s to `vimu host`, which verifies every frame, logs durably, integrates and
# shows its noise estimate live; at the end it lists the logs, the Kalibr yaml and the plots.
# Usage: tools/demo.sh [--duration S]   (output in build/demo; VIMU_DEMO_DIR changes it)
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target vimu >/dev/null
exec build/release/tools/vimu demo --out "${VIMU_DEMO_DIR:-build/demo}" "$@"
