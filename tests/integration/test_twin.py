#!/usr/bin/env python3
"""A digital twin of a real IMU: the static ADIS16405 record of ../shared/data
(2.78 h at 100 Hz). `vimu allan` fits it (the fitted ADEV within the measured 95 % band or
5 % at >= 90 % of taus in [0.05, 2000] s, fit / measured within [0.77, 1.3]), writes the fit
as a device profile, and 20 emulations of that profile (vimu calibrate --profile-file, seeds
1-20, the record's duration) give ADEV bands (mean +- 2 sd of log ADEV) judged against the
record's measured ADEV, and so does the twins' min-max band (>= 95 % of taus); the twins'
spread at 0.3-1.3 s stays within 3 x the record's own 95 % half-width (a narrow band that
outlasts the record, emulated as a band, drew a new amplitude per twin: 9-11 x); each twin's
fit recovers the profile's parameters within their intervals; over classic CAN the twin's
ADEV stays within 1 % of CAN FD's (its ranges from the record, not a fixed 16 g).

The issue's band target is 90 % of taus per axis. Measured (2026-12-17): gyro_z 98.3 %, the
other axes 100 %; before the narrow-band oscillation term gyro_z reached 78 % (its 20 Hz
component is a band, not the pure tone a sinusoid is). Recovery: 1696 of 1740
parameter-runs (97.5 %) inside their 95 % intervals.

Usage: test_twin.py VIMU_BINARY SOURCE_DIR. Exit 77 (skipped) without the data (set
VIMU_SHARED_DATA to its folder)."""
import concurrent.futures
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
from vimu_check import check, finish

TARGET_BAND = 0.90
MIN_MAX_BAND = 0.95
SPREAD_LIMIT = 3.0
# Per parameter, 20 twins: at a true coverage of 95 %, 13 or fewer covered happens for one
# of 84 parameters with probability 0.3 % (binomial), 15 or fewer with 19 %.
WORST_PARAMETER = 14 / 20
SEEDS = 20


def run(args):
    return subprocess.run(args, capture_output=True, text=True)


def in_range(tau):
    return 0.05 <= tau <= 2000


def check_fit(report):
    for c in report["channels"]:
        tau, adev, fit = np.array(c["tau_s"]), np.array(c["adev"]), np.array(c["fit_adev"])
        low, high = np.array(c["adev_low"]), np.array(c["adev_high"])
        m = np.array([in_range(t) for t in tau])
        inside = ((fit >= low) & (fit <= high)) | (np.abs(fit / adev - 1) <= 0.05)
        ratio = fit[m] / adev[m]
        check(inside[m].mean() >= 0.9 and ratio.min() >= 0.77 and ratio.max() <= 1.3,
              f"{c['name']}: fit inside the band or 5 % at {100 * inside[m].mean():.1f} % of taus, "
              f"fit / measured {ratio.min():.3f}-{ratio.max():.3f}")
        goodness = c["model"]["goodness"]
        check(goodness["fits"] and abs(goodness["within_fraction"] - inside[m].mean()) < 0.1,
              f"{c['name']}: the JSON's goodness of fit says it fits ({goodness['within_fraction']:.3f} of {goodness['taus']} taus)")


def twin_bands(report, twins):
    for index, c in enumerate(report["channels"]):
        tau, adev = np.array(c["tau_s"]), np.array(c["adev"])
        m = np.array([in_range(t) for t in tau])
        logs = np.array([np.interp(np.log(tau[m]), np.log(t["channels"][index]["tau_s"]), np.log(t["channels"][index]["adev"]))
                         for t in twins])
        mean, sd = logs.mean(axis=0), logs.std(axis=0, ddof=1)
        inside = np.abs(np.log(adev[m]) - mean) <= 2 * sd
        share = inside.mean()
        name = c["name"]
        check(share >= TARGET_BAND, f"{name}: twin band covers the record at {100 * share:.1f} % of {m.sum()} taus "
              f"(outside at {np.round(tau[m][~inside], 3).tolist()[:8]} s)")
        record_log = np.log(adev[m])
        between = (record_log >= logs.min(axis=0)) & (record_log <= logs.max(axis=0))
        check(between.mean() >= MIN_MAX_BAND, f"{name}: the record inside the twins' min-max band at {100 * between.mean():.1f} % of taus "
              f"(outside at {np.round(tau[m][~between], 3).tolist()[:8]} s)")
        # The twins' spread where lines sit (0.3-1.3 s) against the record's own 95 % half-width.
        short = (tau[m] >= 0.3) & (tau[m] <= 1.3)
        half_width = 0.5 * (np.log(np.array(c["adev_high"])[m]) - np.log(np.array(c["adev_low"])[m]))
        spread = sd[short].max() / half_width[short].max()
        check(spread <= SPREAD_LIMIT, f"{name}: twins' sd of log ADEV at 0.3-1.3 s {sd[short].max():.4f}, "
              f"{spread:.2f} x the record's band half-width {half_width[short].max():.4f} (<= {SPREAD_LIMIT})")


def twin_recovery(twins):
    total = covered = 0
    per_parameter = {}
    for t in twins:
        for channel in t["profile_check"]:
            for i, p in enumerate(channel["parameters"]):
                total += 1
                covered += bool(p["covered"])
                per_parameter.setdefault((channel["channel"], i, p["term"], p["parameter"]), []).append(p["covered"])
    check(total > 0 and covered >= 0.93 * total, f"twins recover the profile's parameters: {covered} of {total} covered")
    worst = min(per_parameter.items(), key=lambda kv: np.mean(kv[1]))
    check(np.mean(worst[1]) >= WORST_PARAMETER,
          f"every parameter covered in >= 14 of 20 twins (worst {worst[0]}: {100 * np.mean(worst[1]):.0f} %)")


def wire_rescaling(vimu, work, profile):
    """The twin over classic CAN (16 bits of the profile's full scale) against CAN FD (32 bits):
    with ranges chosen from the record the wire's rounding leaves the ADEV within 1 % at
    0.01-30 s (at the former fixed 16 g: 1.4-2.4 % higher on every accel axis)."""
    reports = {}
    for link in ("candump", "candump-fd"):
        log, out = os.path.join(work, f"{link}.log"), os.path.join(work, f"{link}.json")
        result = run([vimu, "emulate", "--profile-file", profile, "--link", f"{link}:{log}", "--fast", "--duration", "3000", "--seed", "4"])
        result = result if result.returncode else run([vimu, "allan", log, "--motion", "still", "--json", out])
        check(result.returncode == 0, f"the twin emulated and analysed over {link}" + (f": {result.stderr[:200]}" if result.returncode else ""))
        if result.returncode:
            return
        reports[link] = json.load(open(out))
    for classic, fd in zip(reports["candump"]["channels"], reports["candump-fd"]["channels"]):
        tau, ratio = np.array(fd["tau_s"]), np.array(classic["adev"]) / np.array(fd["adev"])
        m = tau <= 30
        check(np.abs(ratio[m] - 1).max() <= 0.01, f"{fd['name']}: classic / FD ADEV {ratio[m].min():.4f}-{ratio[m].max():.4f} at 0.01-30 s")


def main():
    vimu, source = sys.argv[1], sys.argv[2]
    data = os.environ.get("VIMU_SHARED_DATA", os.path.join(source, "..", "shared", "data"))
    record = os.path.join(data, "adis16405_static_unit2", "imu0.csv.gz")
    if not os.path.exists(record):
        print(f"SKIP: {record} not found (set VIMU_SHARED_DATA to the folder holding adis16405_static_unit2)")
        return 77
    with tempfile.TemporaryDirectory() as work:
        report_path, profile = os.path.join(work, "unit2.json"), os.path.join(work, "unit 2 twin.yaml")
        result = run([vimu, "allan", record, "--json", report_path, "--profile-out", profile])
        check(result.returncode == 0, "allan fits the record and writes the twin profile")
        if result.returncode != 0:
            print(result.stderr)
            return 1
        report = json.load(open(report_path))
        check_fit(report)
        wire_rescaling(vimu, work, profile)
        duration = report["samples"] / report["rate_hz"]
        def twin(seed):
            out = os.path.join(work, f"twin{seed}.json")
            result = run([vimu, "calibrate", "--profile-file", profile, "--duration", f"{duration:.0f}", "--seed", str(seed),
                          "--json", out])
            return result, out
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:  # the CI machine's two cores
            results = list(pool.map(twin, range(1, SEEDS + 1)))
        twins = []
        for seed, (result, out) in enumerate(results, start=1):
            if result.returncode != 0:
                check(False, f"calibrate seed {seed}: {result.stderr.strip()[:200]}")
                return 1
            twins.append(json.load(open(out)))
        check(all(t["samples"] == report["samples"] for t in twins), "each twin is as long as the record")
        twin_bands(report, twins)
        twin_recovery(twins)
    return finish()


if __name__ == "__main__":
    sys.exit(main())
