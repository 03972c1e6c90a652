#!/usr/bin/env python3
"""Parameter recovery of the extended noise fit over many seeds: `vimu calibrate
--profile-file PROFILE --duration SECONDS --seed k --json` for k = FIRST..FIRST+SEEDS-1, then per
parameter (channel, term, parameter) the share of runs whose 95 % interval covers the set
value, how often it was identified, and the RMS and mean of log(estimate / set) where it was.

Usage: profile_recovery.py VIMU PROFILE SEEDS SECONDS [--first K] [--jobs J]
Example (docs/allan.md): profile_recovery.py build/release/tools/vimu docs/course_gm.yaml 200 7200"""
import argparse
import concurrent.futures
import json
import math
import os
import subprocess
import sys
import tempfile


def run_seed(vimu, profile, seconds, seed, work):
    out = os.path.join(work, f"seed{seed}.json")
    result = subprocess.run([vimu, "calibrate", "--profile-file", profile, "--duration", str(seconds), "--seed", str(seed),
                             "--json", out], capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"seed {seed}: {result.stderr.strip()}")
    with open(out) as f:
        return json.load(f)["profile_check"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("vimu")
    parser.add_argument("profile")
    parser.add_argument("seeds", type=int)
    parser.add_argument("seconds", type=float)
    parser.add_argument("--first", type=int, default=1)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    stats = {}
    with tempfile.TemporaryDirectory() as work, concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        seeds = range(args.first, args.first + args.seeds)
        for check in pool.map(lambda s: run_seed(args.vimu, args.profile, args.seconds, s, work), seeds):
            for channel in check:
                for index, p in enumerate(channel["parameters"]):
                    key = (channel["channel"], index, p["term"], p["parameter"])
                    s = stats.setdefault(key, {"set": p["set"], "covered": 0, "identified": 0, "errors": [], "runs": 0})
                    s["runs"] += 1
                    s["covered"] += bool(p["covered"])
                    if p["identified"] and p["estimate"]:
                        s["identified"] += 1
                        s["errors"].append(math.log(p["estimate"] / p["set"]))
    print(f"{args.profile}: {args.seeds} seeds from {args.first}, {args.seconds:g} s each")
    print("| channel | parameter | set | coverage | identified | RMS log err | mean log err |")
    print("|---|---|---|---|---|---|---|")
    total = covered = 0
    for (channel, _, term, parameter), s in stats.items():
        e = s["errors"]
        rms = math.sqrt(sum(x * x for x in e) / len(e)) if e else float("nan")
        mean = sum(e) / len(e) if e else float("nan")
        print(f"| {channel} | {term}.{parameter} | {s['set']:.4g} | {100 * s['covered'] / s['runs']:.1f} % | "
              f"{100 * s['identified'] / s['runs']:.1f} % | {100 * rms:.1f} % | {100 * mean:+.1f} % |")
        total += s["runs"]
        covered += s["covered"]
    print(f"all parameters: {100 * covered / total:.1f} % of {total} covered")
    return 0


if __name__ == "__main__":
    sys.exit(main())
