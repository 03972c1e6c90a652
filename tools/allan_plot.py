#!/usr/bin/env python3
"""Plot vimu allan results: per axis the Allan deviation with 95 % interval bars, the fitted
model and each of its terms, and below it the residual (fit / measured with the measured
interval as a band), so that a model that does not fit is seen to.

Usage: allan_plot.py RESULTS.json OUT.png   (RESULTS.json from `vimu allan --json`)
Uses Debian's python3-matplotlib and python3-numpy."""
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def draw(ax, residual_ax, channel):
    tau = np.array(channel["tau_s"])
    adev = np.array(channel["adev"])
    low = np.array(channel["adev_low"])
    high = np.array(channel["adev_high"])
    model = channel["model"]
    fit = np.array(model["fit_adev"])
    ax.errorbar(tau, adev, yerr=[adev - low, high - adev], fmt=".", ms=3, lw=0.6, color="black", label="ADEV, 95 % CI")
    for name, part in model["contributions"].items():
        ax.loglog(tau, np.array(part), "--", lw=0.7, label=name)
    goodness = model["goodness"]
    verdict = "fits" if goodness["fits"] else "DOES NOT FIT"
    ax.loglog(tau, fit, "-", color="tab:red", lw=1.3,
              label=f"{model['kind']} model: {verdict} ({100 * goodness['within_fraction']:.0f} % of taus)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(adev.min() / 30, high.max() * 3)
    ax.set_title(f"{channel['name']} ({channel['unit']})\n{model['structure']}", fontsize=7)
    ax.set_ylabel(f"Allan deviation [{channel['unit']}]")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=6)
    residual_ax.fill_between(tau, low / adev, high / adev, color="0.85", label="measured 95 % interval")
    residual_ax.semilogx(tau, fit / adev, "-", color="tab:red", lw=1.0, label="fit / measured")
    residual_ax.axhline(1, color="black", lw=0.5)
    residual_ax.set_ylim(0.5, 1.5)
    residual_ax.set_xlabel("tau [s]")
    residual_ax.grid(True, which="both", lw=0.3)
    residual_ax.legend(fontsize=6)


def main():
    try:
        with open(sys.argv[1]) as f:
            results = json.load(f)
        results["channels"]
    except (OSError, ValueError, KeyError, TypeError) as error:
        sys.exit(f"allan_plot.py: {sys.argv[1]} is not the JSON of vimu allan --json ({error})")
    # A channel of a moving record without still data has no Allan deviation (motion is not noise).
    channels = [c for c in results["channels"] if c.get("analysed", True) and "tau_s" in c]
    if not channels:
        sys.exit("allan_plot.py: no channel has an Allan deviation (the record has no still data: "
                 "vimu allan --reference gives the residual's, --motion still takes the record as static)")
    columns = 3 if len(channels) >= 3 else max(len(channels), 1)
    rows = math.ceil(len(channels) / columns)
    fig, axes = plt.subplots(2 * rows, columns, figsize=(5 * columns, 5.5 * rows), squeeze=False,
                             gridspec_kw={"height_ratios": [3, 1] * rows})
    for index, channel in enumerate(channels):
        row, column = 2 * (index // columns), index % columns
        draw(axes[row][column], axes[row + 1][column], channel)
    for index in range(len(channels), rows * columns):
        row, column = 2 * (index // columns), index % columns
        axes[row][column].axis("off")
        axes[row + 1][column].axis("off")
    fig.tight_layout()
    try:  # PNG whatever the name: matplotlib would otherwise append ".png" to a name without one
        fig.savefig(sys.argv[2], dpi=110, format="png")
    except OSError as error:
        sys.exit(f"allan_plot.py: cannot write {sys.argv[2]}: {error.strerror or error}")


if __name__ == "__main__":
    main()
