#!/usr/bin/env python3
"""Noise while moving, over seeds: a EuRoC trajectory with 600 s still periods (still, forward,
still, backward, twice: 2400 s still of 2734 s), course profile (set 1: N 0.015 / 0.019, K 5e-5
/ 5e-4), `vimu synth` with the error model on, `vimu allan` with its defaults. Per seed and
axis: N / truth, whether K's interval covers the truth (an unidentified K counts with [0, its
bound]), the detected still time against the known one, and the samples of the trajectory
that were called still.

Usage: still_periods_monte_carlo.py VIMU SEEDS [GROUND_TRUTH [ALLAN_ARGS...]]   (needs ../shared/data)
VIMU_FIRST_SEED=S runs seeds S to S + SEEDS - 1 (default 1), so that runs side by side add up.
Prints one line per seed and a summary; exits 1 if a goal is missed (N within 2 % on every
seed and axis, K coverage 90-98 % per sensor, still time within 5 %, moving called still < 1 %)."""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "integration"))
import motion_records  # noqa: E402

TRUTH_N = [0.015] * 3 + [0.019] * 3
TRUTH_K = [5e-5] * 3 + [5e-4] * 3


def overlap_s(runs_ns, intervals_s):
    total = 0.0
    for first, last in runs_ns:
        a, b = first * 1e-9, last * 1e-9
        for s, e in intervals_s:
            total += max(0.0, min(b, e) - max(a, s))
    return total


def main():
    vimu, seeds = sys.argv[1], int(sys.argv[2])
    gt = sys.argv[3] if len(sys.argv) > 3 else "../shared/data/euroc_V1_02_medium/groundtruth_200Hz.csv"
    if not os.path.exists(gt):
        print(f"skipped: {gt} is absent")
        return 77
    work = tempfile.mkdtemp(prefix="vimu-still-mc-")
    tum = os.path.join(work, "still_periods.tum")
    still = motion_records.still_periods_trajectory(gt, tum)
    end = 0.0
    with open(tum) as f:
        for line in f:
            if not line.startswith("#"):
                end = float(line.split()[0])
    moving_intervals = [(still[i][1], still[i + 1][0]) for i in range(len(still) - 1)] + [(still[-1][1], end)]
    known_still = sum(e - s for s, e in still)
    known_moving = sum(e - s for s, e in moving_intervals)
    n_ratios, covered, identified = [], [0] * 6, [0] * 6
    still_errors, moving_still = [], []
    first_seed = int(os.environ.get("VIMU_FIRST_SEED", "1"))
    for seed in range(first_seed, first_seed + seeds):
        out = os.path.join(work, "run")
        subprocess.run([vimu, "synth", tum, "--seed", str(seed), "--output", out, "--camera-rate", "0"], check=True,
                       capture_output=True)
        report = os.path.join(work, "allan.json")
        subprocess.run([vimu, "allan", os.path.join(out, "mav0/imu0/data.csv"), "--json", report, *sys.argv[4:]],
                       check=True, capture_output=True)
        r = json.load(open(report))
        line = []
        for c, channel in enumerate(r["channels"]):
            n = channel["white_noise_reported"]
            n_ratios.append(n["estimate"] / TRUTH_N[c])
            k = channel["parameters"]["random_walk"]
            low = k["low"] if k["identified"] else 0.0
            high = k["high"] if k["high"] is not None else float("inf")  # null: no bound at all
            covered[c] += 1 if low <= TRUTH_K[c] <= high else 0
            identified[c] += 1 if k["identified"] else 0
            line.append(f"{channel['name']} N/truth {n['estimate'] / TRUTH_N[c]:.4f}")
            if not low <= TRUTH_K[c] <= high:  # which intervals miss, and how
                line.append(f"{channel['name']} K {'identified' if k['identified'] else 'bound'} [{low:.3g}, {high:.3g}] "
                            f"misses {TRUTH_K[c]:.3g}")
        still_s = r["channels"][0]["motion"]["still_s"]
        still_errors.append(still_s / known_still - 1)
        moving_still.append(overlap_s(r["still_runs"]["listed"], moving_intervals) / known_moving)
        print(f"seed {seed}: still {still_s:.1f} s (known {known_still:.1f}), moving called still "
              f"{100 * moving_still[-1]:.2f} %; " + ", ".join(line) +
              f"; K covered so far gyro {sum(covered[:3])} / {3 * (seed - first_seed + 1)}, accel {sum(covered[3:])} / {3 * (seed - first_seed + 1)}", flush=True)
    worst_n = max(abs(x - 1) for x in n_ratios)
    gyro_cov = sum(covered[:3]) / (3 * seeds)
    accel_cov = sum(covered[3:]) / (3 * seeds)
    print(f"summary over {seeds} seeds: N worst |ratio - 1| {100 * worst_n:.2f} %; K coverage gyro "
          f"{100 * gyro_cov:.1f} % (identified {sum(identified[:3])} of {3 * seeds}), accel {100 * accel_cov:.1f} % "
          f"(identified {sum(identified[3:])} of {3 * seeds}); still time error worst {100 * max(map(abs, still_errors)):.2f} %; "
          f"moving called still worst {100 * max(moving_still):.2f} %")
    ok = worst_n < 0.02 and 0.90 <= gyro_cov <= 0.98 and 0.90 <= accel_cov <= 0.98 and \
        max(map(abs, still_errors)) < 0.05 and max(moving_still) < 0.01
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
