#!/usr/bin/env python3
"""Plot the results of `vimu integrate`: the ground truth against each method's trajectory
(top view XY and 3D) and the position and attitude errors over time.

Usage: integration_plot.py FOLDER   (reads groundtruth.tum, METHOD.tum, errors.csv there;
writes trajectory_xy.png, trajectory_3d.png, errors.png)
Uses Debian's python3-matplotlib and python3-numpy."""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load_tum(path):
    data = np.loadtxt(path, comments="#", ndmin=2)
    if data.shape[0] == 0 or data.shape[1] < 8:
        sys.exit("integration_plot: no TUM poses in " + path)
    return data


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    folder = sys.argv[1]
    errors_path = os.path.join(folder, "errors.csv")
    if not os.path.exists(errors_path):
        sys.exit("integration_plot: " + errors_path + " is missing (run vimu integrate first)")
    with open(errors_path) as f:
        header = f.readline().strip().split(",")
    errors = np.loadtxt(errors_path, delimiter=",", skiprows=1, ndmin=2)
    methods = [name[: -len("_position_error_m")] for name in header if name.endswith("_position_error_m")]
    truth = load_tum(os.path.join(folder, "groundtruth.tum"))
    runs = {m: load_tum(os.path.join(folder, m + ".tum")) for m in methods}

    figure, axis = plt.subplots(figsize=(7, 6))
    axis.plot(truth[:, 1], truth[:, 2], "k--", linewidth=1.5, label="ground truth", zorder=10)
    for m, run in runs.items():
        axis.plot(run[:, 1], run[:, 2], label=m)
    axis.set_xlabel("x [m]")
    axis.set_ylabel("y [m]")
    axis.set_title("top view (no alignment)")
    axis.axis("equal")
    axis.legend()
    figure.tight_layout()
    figure.savefig(os.path.join(folder, "trajectory_xy.png"), dpi=110)

    figure = plt.figure(figsize=(8, 7))
    axis = figure.add_subplot(projection="3d")
    axis.plot(truth[:, 1], truth[:, 2], truth[:, 3], "k--", linewidth=1.5, label="ground truth", zorder=10)
    for m, run in runs.items():
        axis.plot(run[:, 1], run[:, 2], run[:, 3], label=m)
    axis.set_xlabel("x [m]")
    axis.set_ylabel("y [m]")
    axis.set_zlabel("z [m]")
    axis.legend()
    figure.tight_layout()
    figure.savefig(os.path.join(folder, "trajectory_3d.png"), dpi=110)

    figure, (position, attitude) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    for i, m in enumerate(methods):
        position.semilogy(errors[:, 0], np.maximum(errors[:, 1 + 2 * i], 1e-12), label=m)
        attitude.semilogy(errors[:, 0], np.maximum(errors[:, 2 + 2 * i], 1e-12), label=m)
    position.set_ylabel("position error [m]")
    attitude.set_ylabel("attitude error [deg]")
    attitude.set_xlabel("time [s]")
    position.set_title("error against the ground truth")
    position.legend()
    position.grid(True, which="both", alpha=0.3)
    attitude.grid(True, which="both", alpha=0.3)
    figure.tight_layout()
    figure.savefig(os.path.join(folder, "errors.png"), dpi=110)


if __name__ == "__main__":
    main()
