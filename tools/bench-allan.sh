#!/usr/bin/env bash
# Allan speed: estimator throughput (Google Benchmark, 8.64 M values = 2 h x 200 Hz x 6
# axes), `vimu allan` end to end on a generated 2 h, 200 Hz EuRoC CSV (best and median of
# --runs, peak memory), and, when python3-numpy is there, a fully overlapping ADEV in numpy
# (the textbook estimator allantools' oadev computes; allantools is no Debian package) on the
# same values and cluster sizes, timed in memory in the same run, with the ratio; the model
# search alone (Google Benchmark, one real-sensor-like channel); and `vimu allan` end to end on
# the real static ADIS16405 record (1e6 x 6, gzip) of ../shared/data when it is there
# (VIMU_SHARED_DATA to point elsewhere), best and median of --runs.
# Usage: tools/bench-allan.sh [--runs N]
set -euo pipefail
cd "$(dirname "$0")/.."
runs=5
if [ "${1:-}" = "--runs" ]; then runs=$2; fi
cmake --preset release >/dev/null
cmake --build --preset release --target bench_allan vimu >/dev/null
build/release/tests/bench/bench_allan --benchmark_filter='SixAxesTwoHours/64|ModelSearch' --benchmark_repetitions=3 \
  --benchmark_report_aggregates_only=true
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
# `vimu allan` on $1, --runs times: sets best, median and peak_kb.
time_allan() {
  local times=() out sorted
  for _ in $(seq "$runs"); do
    out=$( { /usr/bin/time -f "%e %M" build/release/tools/vimu allan "$1" --json "$2" >/dev/null; } 2>&1 | tail -1)
    times+=("${out% *}")
    peak_kb=${out#* }
  done
  sorted=$(printf '%s\n' "${times[@]}" | sort -n)
  best=$(echo "$sorted" | head -1)
  median=$(echo "$sorted" | sed -n "$(( (runs + 1) / 2 ))p")
  echo "  best ${best} s, median ${median} s wall (runs: ${times[*]}), ${peak_kb} KB peak memory (last run)"
}
record="${VIMU_SHARED_DATA:-../shared/data}/adis16405_static_unit2/imu0.csv.gz"
if [ -f "$record" ]; then
  echo "vimu allan on the real record $record, $runs runs:"
  time_allan "$record" build/bench-allan-unit2.json
else
  echo "(no $record: the real-record timing skipped)"
fi
echo "vimu allan on $csv ($(wc -l <"$csv") lines), $runs runs:"
json=build/bench-allan.json
time_allan "$csv" "$json"

if /usr/bin/python3 -c "import numpy" 2>/dev/null; then
  /usr/bin/python3 - "$csv" "$json" "$best" <<'PY'
import json, sys, time
import numpy as np
csv, report, best = sys.argv[1], sys.argv[2], float(sys.argv[3])
data = np.loadtxt(csv, delimiter=",", comments="#", usecols=range(1, 7))
n = data.shape[0]
# The cluster sizes vimu reported (8 per octave), every one of them fully overlapping.
with open(report) as f:
    r = json.load(f)
ms = sorted({round(t * 200) for ch in r["channels"] for t in ch["tau_s"]})
start = time.perf_counter()
adev = np.empty((len(ms), 6))
for axis in range(6):
    theta = np.concatenate(([0.0], np.cumsum(data[:, axis] - data[:, axis].mean())))
    for i, m in enumerate(ms):
        d = theta[2 * m:] - 2 * theta[m:-m] + theta[:-2 * m]
        adev[i, axis] = np.sqrt(np.dot(d, d) / (2.0 * m * m * d.size))
seconds = time.perf_counter() - start
# The stride-1 levels (m < 128) are the same estimator: the two must agree closely.
ours = {round(t * 200): a for t, a in zip(r["channels"][0]["tau_s"], r["channels"][0]["adev"])}
worst = max(abs(ours[m] / adev[i, 0] - 1) for i, m in enumerate(ms) if m < 128 and m in ours)
print(f"numpy fully overlapping ADEV, same {n} x 6 values, {len(ms)} cluster sizes, in memory (no parsing): "
      f"{seconds:.2f} s; vimu allan end to end (parse, estimate, fit): {best:.2f} s = {seconds / best:.1f} times faster; "
      f"m < 128 agree to {worst:.1e} (relative)")
PY
fi
