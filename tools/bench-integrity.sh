#!/usr/bin/env bash
# How many chance-CRC corruptions get past the checks (measured, not asserted): per
# seed, 200,000 classic samples with 5 % of the frames corrupted by 8 random bit flips
# (`vimu emulate --inject corrupt:rate=0.05,bits=8`), decoded and compared sample by sample
# with the clean run of the same seed; prints what was rejected by reason and every accepted
# sample that differs, with its distance from the truth in units of the per-sample noise.
# Usage: tools/bench-integrity.sh [FIRST_SEED=1] [SEEDS=20] [ENCODING=classic|fd]
set -euo pipefail
cd "$(dirname "$0")/.."
first=${1:-1}
seeds=${2:-20}
encoding=${3:-classic}
cmake --preset release >/dev/null
cmake --build --preset release --target vimu >/dev/null
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
/usr/bin/python3 - build/release/tools/vimu "$work" "$first" "$seeds" "$encoding" <<'PY'
import json, math, subprocess, sys
vimu, work, first, seeds, encoding = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
link = "candump:" if encoding == "classic" else "candump-fd:"
# Per-sample noise of the default (course) profile at 200 Hz: N sqrt(rate).
sigma = [0.015 * math.sqrt(200)] * 3 + [0.019 * math.sqrt(200)] * 3
total_differ = total_passes = total_corrupt = 0
for seed in range(first, first + seeds):
    def emulate(path, *extra):
        r = subprocess.run([vimu, "emulate", "--fast", "--count", "200000", "--seed", str(seed), "--link", link + path,
                            "--report-json", path + ".json"] + list(extra), capture_output=True, text=True)
        return json.load(open(path + ".json"))
    emulate(f"{work}/clean.log")
    report = emulate(f"{work}/bad.log", "--inject", "corrupt:rate=0.05,bits=8")
    def rows(path):
        out = subprocess.run([vimu, "decode", "--format", "csv", "--summary-json", path + ".summary", path],
                             capture_output=True, text=True).stdout.splitlines()[1:]
        return [line.split(",") for line in out]
    clean = {r[3]: r for r in rows(f"{work}/clean.log")}
    bad = rows(f"{work}/bad.log")
    counts = json.load(open(f"{work}/bad.log.summary"))["nodes"]["0"][encoding]
    differ = [r for r in bad if clean.get(r[3]) != r]
    corrupt = report["injected"]["corrupt"]["events"]
    total_differ += len(differ)
    total_corrupt += corrupt
    implausible = sum(counts["implausible"].values())
    print(f"seed {seed}: {corrupt} frames corrupted; rejected corrupted {counts['frames']['corrupted']}, misrouted "
          f"{counts['frames']['misrouted']}, stale {counts['frames']['stale']}, implausible {implausible} {counts['implausible']}; "
          f"{len(differ)} accepted samples differ", flush=True)
    for r in differ:
        c = clean.get(r[3])
        worst = max(abs(float(r[4 + a]) - float(c[4 + a])) / sigma[a] for a in range(6)) if c else float("nan")
        print(f"    counter {r[2]} t={r[3]} s: largest difference {worst:.2f} sigma of the per-sample noise")
print(f"total: {total_differ} differing samples in {seeds} runs ({total_corrupt} corrupted frames): "
      f"{total_differ / seeds:.2f} per run of 200,000 samples")
PY
