#!/usr/bin/env bash
# Wrong samples accepted under frame corruption (measured, not asserted): for each encoding
# (classic, fd), each share of struck samples, each number of struck frames per sample (classic
# 1 or all 3: at rate 0.5 and 3 frames, half of all frames are corrupted; CAN FD has one) and each
# number of flipped bits per corrupted frame, `vimu emulate --fast --inject
# corrupt:rate=R,frames=F,bits=B` writes SAMPLES samples, `vimu
# decode` reads them back, and every accepted sample is compared with the clean run of the
# same seed (same sensor time, every column equal). Prints one line per run and the totals:
# corrupted frames, accepted samples, wrong samples accepted.
# Usage: tools/bench-corruption.sh [SAMPLES=1000000] [RATES="0.01 0.05 0.2 0.5"] [BITS="1 2 3 4 5 6 7 8"] [ENCODINGS="classic fd"] [FRAMES="1 3"]
set -euo pipefail
cd "$(dirname "$0")/.."
samples=${1:-1000000}
rates=${2:-0.01 0.05 0.2 0.5}
bits=${3:-1 2 3 4 5 6 7 8}
encodings=${4:-classic fd}
frames=${5:-1 3}
cmake --preset release >/dev/null
cmake --build --preset release --target vimu >/dev/null
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp build/release/tools/vimu "$work/vimu"  # a rebuild during the hour-long run must not swap it
/usr/bin/python3 - "$work/vimu" "$work" "$samples" "$rates" "$bits" "$encodings" "$frames" <<'PY'
import json, subprocess, sys
vimu, work, samples = sys.argv[1], sys.argv[2], int(sys.argv[3])
rates, bit_counts, encodings = sys.argv[4].split(), [int(b) for b in sys.argv[5].split()], sys.argv[6].split()
frame_counts = [int(f) for f in sys.argv[7].split()]


def emulate(path, link, seed, *extra):
    subprocess.run([vimu, "emulate", "--fast", "--count", str(samples), "--seed", str(seed), "--link", link + path,
                    "--report-json", path + ".json", *extra], check=True, capture_output=True)
    return json.load(open(path + ".json"))


def rows(path):
    out = subprocess.run([vimu, "decode", "--format", "csv", "--summary-json", path + ".summary", path],
                         check=True, capture_output=True, text=True).stdout.splitlines()[1:]
    return {line.split(",", 4)[3]: line for line in out}, out


print("encoding  struck  frames  bits  corrupted frames  accepted  wrong accepted", flush=True)
for encoding in encodings:
    link = "candump:" if encoding == "classic" else "candump-fd:"
    total_corrupt = total_wrong = 0
    for seed, rate in enumerate(rates, start=1):
        emulate(f"{work}/clean.log", link, seed)
        clean, _ = rows(f"{work}/clean.log")
        for frames in frame_counts if encoding == "classic" else [1]:
            for bits in bit_counts:
                report = emulate(f"{work}/bad.log", link, seed, "--inject", f"corrupt:rate={rate},frames={frames},bits={bits}")
                _, bad = rows(f"{work}/bad.log")
                wrong = sum(1 for line in bad if clean.get(line.split(",", 4)[3]) != line)
                corrupt = report["injected"]["corrupt"]["events"]
                total_corrupt += corrupt
                total_wrong += wrong
                print(f"{encoding:8}  {float(rate) * 100:4.0f} %  {frames:6}  {bits:4}  {corrupt:16}  {len(bad):8}  {wrong:14}",
                      flush=True)
    print(f"{encoding}: {total_wrong} wrong samples accepted of {total_corrupt} corrupted frames "
          f"({samples} samples per run)", flush=True)
PY
