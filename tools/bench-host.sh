#!/usr/bin/env bash
# vimu host figures (measured, not asserted): sustained ingest from a --fast emulator over a
# pty, and in a 60 s real-time run the receive latency above the minimum (p50 / p99) and the
# clock-drift estimate of a sensor clock set 100 ppm fast.
# Usage: tools/bench-host.sh [SAMPLES=1000000] [SECONDS=60]
set -euo pipefail
cd "$(dirname "$0")/.."
samples=${1:-1000000}
seconds=${2:-60}
cmake --preset release >/dev/null
cmake --build --preset release --target vimu >/dev/null
vimu=build/release/tools/vimu
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

exec 3< <("$vimu" emulate --link pty --fast --count "$samples" 2>"$work/emulate.err")
read -r _ pty <&3
start=$(date +%s.%N)
"$vimu" host --link "serial:$pty" --exit-on-hangup --log-dir "$work/fast" --refit 3600 -q 2>"$work/host.err"
end=$(date +%s.%N)
got=$(grep -c -v '^#' "$work/fast/imu0.csv")
echo "ingest over a pty: $got of $samples samples in $(echo "$end - $start" | bc) s ($(echo "$got / ($end - $start)" | bc) samples/s), $(grep -o '[0-9]* lost' "$work/host.err" | head -n1)"

exec 4< <("$vimu" emulate --link pty --duration "$seconds" --clock-drift-ppm 100 --report-json "$work/emulate-rt.json" 2>"$work/emulate-rt.err")
read -r _ pty <&4
"$vimu" host --link "serial:$pty" --exit-on-hangup --log-dir "$work/rt" --status "$work/rt/status.jsonl" -q 2>"$work/host-rt.err"
sleep 0.5
/usr/bin/python3 - "$work/rt/status.jsonl" "$work/rt/frames.log" "$work/emulate-rt.json" <<'PY'
import json, sys
last = json.loads(open(sys.argv[1]).read().splitlines()[-1])
# Send-to-decode latency: the host's receive time of sample k's frame minus its due time on
# the emulator (start + k / rate; the emulator's own tick lateness is included).
emulator = json.load(open(sys.argv[3]))
start, period = emulator["start_realtime_ns"], 1e9 / emulator["rate_hz"]
received = []
for line in open(sys.argv[2]):
    if "104##" in line:  # node 0's FD sample frames
        seconds, micros = line[1:line.index(")")].split(".")
        received.append(int(seconds) * 10**9 + int(micros) * 1000)
latency = sorted((t - (start + k * period)) / 1e3 for k, t in enumerate(received))
if latency:
    print(f"send-to-decode latency over {len(latency)} samples: p50 {latency[len(latency) // 2]:.0f} us, "
          f"p99 {latency[int(0.99 * len(latency))]:.0f} us, max {latency[-1]:.0f} us")
print(f"real time {last['samples']} samples: receive latency above the minimum p50 {last['latency_above_minimum_p50_us']} us, p99 {last['latency_above_minimum_p99_us']} us, "
      f"clock drift estimate {last['drift_ppm']:.2f} ppm (set: +100), lost {last['lost']}")
PY
grep "tick lateness" "$work/emulate-rt.err" || true
