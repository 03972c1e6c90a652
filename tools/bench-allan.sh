#!/usr/bin/env bash
# Allan speed: estimator throughput (Google Benchmark, 8.64 M values = 2 h x 200 Hz x 6
# axes) and `vimu allan` end to end on a generated 2 h, 200 Hz EuRoC CSV.
# Usage: tools/bench-allan.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release >/dev/null
cmake --build --preset release --target bench_allan vimu >/dev/null
build/release/tests/bench/bench_allan --benchmark_filter='SixAxesTwoHours/64'
csv=build/bench-euroc-2h.csv
if [ ! -f "$csv" ]; then
  /usr/bin/python3 - "$csv" <<'PY'
import sys
import numpy as np
rng = np.random.default_rng(1)
n = 2 * 3600 * 200
t = 1_400_000_000_000_000_000 + np.arange(n, dtype=np.int64) * 5_000_000
gyro = rng.normal(0, 0.2121, (n, 3))
accel = rng.normal(0, 0.2687, (n, 3)) + np.array([0, 0, 9.81])
with open(sys.argv[1], "w") as f:
    f.write("#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n")
    for start in range(0, n, 100000):
        block = np.column_stack([t[start:start + 100000].astype(np.float64), gyro[start:start + 100000], accel[start:start + 100000]])
        np.savetxt(f, block, fmt=["%d"] + ["%.9f"] * 6, delimiter=",")
PY
fi
echo "vimu allan on $csv ($(wc -l <"$csv") lines):"
/usr/bin/time -f "  %e s wall, %M KB peak memory" build/release/tools/vimu allan "$csv" --json /dev/null >/dev/null
