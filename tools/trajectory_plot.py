#!/usr/bin/env python3
"""Plot an integrated trajectory (TUM: time x y z qx qy qz qw) against an optional ground
truth (EuRoC state CSV: time_ns, p xyz, q wxyz, ...), top view and height over time.

Usage: trajectory_plot.py TRAJECTORY.tum OUT.png [TRUTH.csv]
Uses Debian's python3-matplotlib and python3-numpy."""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    rows = [line.split() for line in open(sys.argv[1]) if line.strip() and not line.startswith("#")]
    if not rows:
        sys.exit("trajectory_plot: no poses in " + sys.argv[1])
    est = np.array([[float(v) for v in r[:4]] for r in rows])
    figure, (top, height) = plt.subplots(1, 2, figsize=(12, 5))
    top.plot(est[:, 1], est[:, 2], label="integrated (vimu host)")
    height.plot(est[:, 0] - est[0, 0], est[:, 3], label="integrated")
    if len(sys.argv) > 3:
        truth = np.loadtxt(sys.argv[3], delimiter=",", comments="#", usecols=(0, 1, 2, 3))
        top.plot(truth[:, 1], truth[:, 2], "--", label="ground truth")
        height.plot((truth[:, 0] - truth[0, 0]) * 1e-9, truth[:, 3], "--", label="ground truth")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.set_title("top view")
    top.axis("equal")
    top.legend()
    height.set_xlabel("time [s]")
    height.set_ylabel("z [m]")
    height.set_title("height")
    height.legend()
    figure.tight_layout()
    try:  # PNG whatever the name: matplotlib would otherwise append ".png" to a name without one
        figure.savefig(sys.argv[2], dpi=110, format="png")
    except OSError as error:
        sys.exit(f"trajectory_plot.py: cannot write {sys.argv[2]}: {error.strerror or error}")


if __name__ == "__main__":
    main()
