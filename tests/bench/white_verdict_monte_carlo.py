#!/usr/bin/env python3
"""How often `vimu allan` calls pure white noise "fits": RECORDS records of 6 channels of
Gaussian white noise (numpy, 100 Hz, SAMPLES each), through `vimu allan --json`. Per channel
it counts the program's verdict, and recomputes from the JSON arrays (scipy) the verdict of
the fit curve and of the true curve (1 / sqrt(rate tau)) under the rule in use
(>= 80 % of taus inside, fit / measured within [0.77, 1.3] or the 99.9 % chi-squared interval
where edf >= 10) and under the former one (>= 90 %, [0.77, 1.3]).

Usage: white_verdict_monte_carlo.py VIMU RECORDS [SAMPLES]   (defaults: 200000 samples)"""
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy.stats import chi2

RATE_HZ = 100.0


def verdict(channel, curve, coverage, widen):
    taus = within = 0
    for tau, adev, low, high, fit, edf in zip(channel["tau_s"], channel["adev"], channel["adev_low"], channel["adev_high"],
                                              curve, channel["edf"]):
        if edf < 2 or not adev > 0:
            continue
        taus += 1
        ratio = fit / adev
        if edf >= 10:
            band = [0.77, 1.3]
            if widen:
                band = [min(band[0], math.sqrt(edf / chi2.ppf(0.9995, edf))), max(band[1], math.sqrt(edf / chi2.ppf(0.0005, edf)))]
            if not band[0] <= ratio <= band[1]:
                return False
        if low <= fit <= high or abs(ratio - 1) <= 0.05:
            within += 1
    return taus > 0 and within >= coverage * taus


def main():
    vimu, records = sys.argv[1], int(sys.argv[2])
    samples = int(sys.argv[3]) if len(sys.argv) > 3 else 200_000
    counts = {"program": 0, "fit, rule in use": 0, "truth, rule in use": 0, "fit, former rule": 0, "truth, former rule": 0}
    total = 0
    with tempfile.TemporaryDirectory() as tmp:
        path, out = os.path.join(tmp, "white.txt"), os.path.join(tmp, "white.json")
        for seed in range(records):
            np.savetxt(path, np.random.default_rng(1000 + seed).normal(0, 1, (samples, 6)), fmt="%.7g")
            subprocess.run([vimu, "allan", path, "--format", "columns", "--rate", str(RATE_HZ), "--columns", "0,1,2,3,4,5",
                            "--unit", "rad/s", "--json", out], check=True, capture_output=True)
            for channel in json.load(open(out))["channels"]:
                total += 1
                truth = [1 / math.sqrt(RATE_HZ * t) for t in channel["tau_s"]]
                counts["program"] += channel["model"]["goodness"]["fits"]
                counts["fit, rule in use"] += verdict(channel, channel["fit_adev"], 0.8, True)
                counts["truth, rule in use"] += verdict(channel, truth, 0.8, True)
                counts["fit, former rule"] += verdict(channel, channel["fit_adev"], 0.9, False)
                counts["truth, former rule"] += verdict(channel, truth, 0.9, False)
    for name, count in counts.items():
        print("%-20s %4d of %d fit (%.1f %%)" % (name, count, total, 100.0 * count / total))


if __name__ == "__main__":
    main()
