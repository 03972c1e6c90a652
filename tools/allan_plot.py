#!/usr/bin/env python3
"""Plot vimu allan results: per-axis Allan deviation with 95 % interval bars, the fitted
model and each identified term's line, parameters in the legend.

Usage: allan_plot.py RESULTS.json OUT.png   (RESULTS.json from `vimu allan --json`)
Uses Debian's python3-matplotlib and python3-numpy."""
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

FLICKER = 2 * math.log(2) / math.pi
TERMS = {
    "quantization": ("Q", lambda v, t: 3 * v * v / t ** 2),
    "white_noise": ("N", lambda v, t: v * v / t),
    "bias_instability": ("B", lambda v, t: FLICKER * v * v * np.ones_like(t)),
    "random_walk": ("K", lambda v, t: v * v * t / 3),
    "rate_ramp": ("R", lambda v, t: v * v * t ** 2 / 2),
}


def main():
    results = json.load(open(sys.argv[1]))
    channels = results["channels"]
    columns = 3 if len(channels) >= 3 else len(channels)
    rows = math.ceil(len(channels) / columns)
    fig, axes = plt.subplots(rows, columns, figsize=(5 * columns, 4 * rows), squeeze=False)
    for index, channel in enumerate(channels):
        ax = axes[index // columns][index % columns]
        tau = np.array(channel["tau_s"])
        adev = np.array(channel["adev"])
        low = np.array(channel["adev_low"])
        high = np.array(channel["adev_high"])
        ax.errorbar(tau, adev, yerr=[adev - low, high - adev], fmt=".", ms=3, lw=0.6, color="black", label="ADEV, 95 % CI")
        model = np.zeros_like(tau)
        for key, (letter, avar) in TERMS.items():
            p = channel["parameters"][key]
            if p["estimate"] <= 0:
                continue
            part = avar(p["estimate"], tau)
            model += part
            if p["identified"]:
                ax.loglog(tau, np.sqrt(part), "--", lw=0.8,
                          label=f"{letter} = {p['estimate']:.3g} [{p['low']:.3g}, {p['high']:.3g}]")
        ax.loglog(tau, np.sqrt(model), "-", color="tab:red", lw=1.2, label="fit")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(f"{channel['name']} ({channel['unit']})")
        ax.set_xlabel("tau [s]")
        ax.set_ylabel(f"Allan deviation [{channel['unit']}]")
        ax.grid(True, which="both", lw=0.3)
        ax.legend(fontsize=7)
    for index in range(len(channels), rows * columns):
        axes[index // columns][index % columns].axis("off")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
