#!/usr/bin/env python3
"""`vimu allan` on records of unusual shape, each against an independent reference (numpy):
a clock record (unit 1) analysed whole and equal to a direct overlapping ADEV; a 1e3-sigma
spike found, listed at its time and kept out of the white noise; a change of sample rate
refused with its line and both rates (also with --gaps split, in a few lines of stderr),
while a true gap still splits; records too short for a fit refused with the minimum; and a
Monte Carlo of pure white-noise records whose verdict is "fits" on >= 95 % of channels.

Usage: test_allan_shapes.py VIMU_BINARY"""
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

from vimu_check import check, finish

HEADER = ("#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
          "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n")
T0_NS = 1_400_000_000_000_000_000


def run(args):
    return subprocess.run(args, capture_output=True, text=True)


def write_euroc(path, stamps_ns, values):
    with open(path, "w") as f:
        f.write(HEADER)
        for t, row in zip(stamps_ns, values):
            f.write("%d,%s\n" % (t, ",".join("%.7f" % v for v in row)))


def white_imu(rng, samples, sigma=0.01):
    values = rng.normal(0, sigma, (samples, 6))
    values[:, 5] += 9.81
    return values


def numpy_oadev(y, m):
    theta = np.concatenate([[0.0], np.cumsum(y)])
    d = theta[2 * m:] - 2 * theta[m:-m] + theta[:-2 * m]
    return math.sqrt(np.mean(d * d) / (2 * m * m))


def check_clock(vimu, tmp):
    """A clock's fractional frequency (white + random-walk FM and an 84 s excursion that the
    still detector would call motion): unit 1 is analysed whole."""
    rng = np.random.default_rng(3)
    n = 19982
    y = rng.normal(0, 1e-11, n) + np.cumsum(rng.normal(0, 2e-13, n))
    y[5000:5084] += np.linspace(0, 5e-11, 84)
    path = os.path.join(tmp, "clock.txt")
    np.savetxt(path, np.column_stack([np.arange(n), y]), fmt="%d %.6e")
    out = os.path.join(tmp, "clock.json")
    result = run([vimu, "allan", path, "--format", "columns", "--rate", "1", "--columns", "1", "--unit", "1",
                  "--overlap", "0", "--json", out])
    check(result.returncode == 0, "clock record: exit 0 (%s)" % result.stderr.strip()[:200])
    if result.returncode != 0:
        return
    channel = json.load(open(out))["channels"][0]
    check(channel["motion"]["mode"] == "whole" and channel["motion"]["moving_s"] == 0 and channel["motion"]["still_s"] == n,
          "clock record: analysed whole (mode %s, %.0f s of %d kept)" % (channel["motion"]["mode"], channel["motion"]["still_s"], n))
    check("not a rate or a force" in result.stdout, "clock record: the table says why it is analysed whole")
    worst = max(abs(a / numpy_oadev(y, int(round(t))) - 1) for t, a in zip(channel["tau_s"], channel["adev"]) if 2 * round(t) < n)
    check(worst < 1e-4, "clock record: ADEV equals a direct overlapping ADEV (worst rel. diff %.1e)" % worst)


def check_spike(vimu, tmp):
    rng = np.random.default_rng(7)
    n, sigma, rate = 200_000, 0.01, 200
    stamps = T0_NS + np.arange(n, dtype=np.int64) * 5_000_000
    values = white_imu(rng, n, sigma)
    values[123456, 3] += 1e3 * sigma
    path, out = os.path.join(tmp, "spike.csv"), os.path.join(tmp, "spike.json")
    write_euroc(path, stamps, values)
    result = run([vimu, "allan", path, "--json", out])
    check(result.returncode == 0, "spike: exit 0 (%s)" % result.stderr.strip()[:200])
    if result.returncode != 0:
        return
    report = json.load(open(out))
    outliers = report["outliers"]
    listed = outliers["listed"][0] if outliers["listed"] else {}
    check(outliers["count"] == 1 and listed.get("time_ns") == int(stamps[123456]) and listed.get("channel") == "accel_x",
          "spike: one outlier, listed at its timestamp on accel_x (%s)" % outliers)
    check("outliers: 1 samples" in result.stdout and "617.280 s (accel_x" in result.stdout, "spike: the table names it and its time")
    truth = sigma / math.sqrt(rate)
    accel_x = report["channels"][3]
    moving = accel_x["motion"]["differences"]["white_noise"]["estimate"]
    reported = accel_x["white_noise_reported"]["estimate"]
    check(abs(moving / truth - 1) < 0.03 and abs(reported / truth - 1) < 0.03,
          "spike: white noise from the differences %.4g and reported %.4g within 3 %% of %.4g" % (moving, reported, truth))
    check(accel_x["motion"]["still_runs"] == 1 and accel_x["motion"]["moving_s"] == 0, "spike: the series stays whole and still")


def check_rates(vimu, tmp):
    rng = np.random.default_rng(4)
    first = T0_NS + np.arange(40_000, dtype=np.int64) * 5_000_000  # 200 s at 200 Hz
    cases = {"200 Hz to 100 Hz": first[-1] + np.arange(1, 10_001, dtype=np.int64) * 10_000_000,
             "200 Hz to 400 Hz": first[-1] + np.arange(1, 40_001, dtype=np.int64) * 2_500_000,
             "200 Hz to 150 Hz": first[-1] + np.round(np.arange(1, 20_001) * 1e9 / 150).astype(np.int64)}
    for name, second in cases.items():
        stamps = np.concatenate([first, second])
        path = os.path.join(tmp, "rate.csv")
        write_euroc(path, stamps, white_imu(rng, len(stamps)))
        for extra in ([], ["--gaps", "split"]):
            result = run([vimu, "allan", path] + extra)
            lines = result.stderr.strip().splitlines()
            rates = name.replace(" Hz", "").split(" to ")
            said = "rate changes" in result.stderr and all(r + " Hz" in result.stderr for r in rates[:1]) and "rate.csv:4000" in result.stderr
            if name != "200 Hz to 150 Hz":
                said = said and "rate.csv:40002" in result.stderr and rates[1] + " Hz" in result.stderr
            check(result.returncode == 1 and said and len(lines) <= 3,
                  "%s%s: refused with the line and the rates in %d stderr line(s): %s" % (
                      name, " (--gaps split)" if extra else "", len(lines), (lines or [""])[0][:160]))
    stamps = np.concatenate([first, first[-1] + 60_000_000 + np.arange(20_000, dtype=np.int64) * 5_000_000])
    path, out = os.path.join(tmp, "gap.csv"), os.path.join(tmp, "gap.json")
    write_euroc(path, stamps, white_imu(rng, len(stamps)))
    result = run([vimu, "allan", path, "--gaps", "split", "--json", out])
    segments = json.load(open(out))["segments"] if result.returncode == 0 else 0
    check(result.returncode == 0 and segments == 2 and "gap of 0.060000 s" in result.stderr,
          "one gap of 60 ms at 200 Hz, --gaps split: two segments (%s)" % result.stderr.strip()[:120])
    result = run([vimu, "allan", path])
    check(result.returncode == 1 and "gap of 0.060000 s" in result.stderr and "--gaps split" in result.stderr,
          "the same gap without --gaps split: refused")


def check_too_short(vimu, tmp):
    rng = np.random.default_rng(1)
    for samples, refused in ((3, True), (10, True), (99, True), (100, False)):
        path = os.path.join(tmp, "short.txt")
        np.savetxt(path, rng.normal(0, 1, (samples, 6)), fmt="%.6g")
        result = run([vimu, "allan", path, "--format", "columns", "--rate", "100", "--columns", "0,1,2,3,4,5", "--unit", "rad/s"])
        if refused:
            check(result.returncode == 1 and "too few for a noise fit: at least 100" in result.stderr and "inf" not in result.stdout,
                  "%d samples: refused with the minimum (%s)" % (samples, result.stderr.strip()[:120]))
        else:
            check(result.returncode == 0 and " 0 taus" not in result.stdout, "%d samples: analysed" % samples)


def check_white_monte_carlo(vimu, tmp):
    fits = total = 0
    for seed in range(20):
        path, out = os.path.join(tmp, "white.txt"), os.path.join(tmp, "white.json")
        np.savetxt(path, np.random.default_rng(500 + seed).normal(0, 1, (100_000, 6)), fmt="%.7g")
        result = run([vimu, "allan", path, "--format", "columns", "--rate", "100", "--columns", "0,1,2,3,4,5",
                      "--unit", "rad/s", "--json", out])
        if result.returncode != 0:
            check(False, "white noise seed %d: exit %d" % (seed, result.returncode))
            continue
        for channel in json.load(open(out))["channels"]:
            total += 1
            fits += channel["model"]["goodness"]["fits"]
    check(total == 120 and fits >= 0.95 * total, "pure white noise, 20 records x 6 channels: %d of %d fit (>= 95 %%)" % (fits, total))


def main():
    vimu = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        check_clock(vimu, tmp)
        check_spike(vimu, tmp)
        check_rates(vimu, tmp)
        check_too_short(vimu, tmp)
        check_white_monte_carlo(vimu, tmp)
    sys.exit(finish())


if __name__ == "__main__":
    main()
