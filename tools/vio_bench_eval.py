#!/usr/bin/env python3
"""One VIO run on a vimu dataset, scored: the estimated trajectory (TUM: t[s] tx ty tz qx qy qz qw)
against the dataset's ground truth (mav0/state_groundtruth_estimate0/data.csv) at the same
stamps, after the SE(3) alignment that fits them best (Umeyama without scale: a VIO's frame
is fixed only up to a rigid motion); the ATE RMSE, and as % of the path length over the
estimate's span. With the VIO's per-frame feature counts (features.csv: t_ns, flow_cam0, ...).
Prints one JSON object.
Usage: vio_bench_eval.py DATASET TRAJECTORY.txt FEATURES.csv
"""
import json
import os
import sys

import numpy as np


def read_estimate(path):
    stamps, positions = [], []
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        f = line.split()
        stamps.append(round(float(f[0]) * 1e9))  # (Basalt writes seconds as %.18e: ~0.1 us at 1.4e9 s)
        positions.append([float(x) for x in f[1:4]])
    return np.array(stamps, dtype=np.int64), np.array(positions).reshape(-1, 3)


def align(estimate, truth):
    """R, t minimising |R estimate + t - truth| (Umeyama 1991, no scale)."""
    mu_e, mu_t = estimate.mean(0), truth.mean(0)
    u, _, vt = np.linalg.svd((truth - mu_t).T @ (estimate - mu_e))
    d = np.diag([1, 1, np.sign(np.linalg.det(u @ vt))])
    r = u @ d @ vt
    return r, mu_t - r @ mu_e


def main():
    dataset, trajectory, features = sys.argv[1:4]
    truth = np.loadtxt(os.path.join(dataset, "mav0/state_groundtruth_estimate0/data.csv"), delimiter=",", comments="#", ndmin=2)
    truth_ns = np.loadtxt(os.path.join(dataset, "mav0/state_groundtruth_estimate0/data.csv"), delimiter=",", comments="#",
                          dtype=np.int64, usecols=0)
    frames = [int(line.split(",")[0]) for line in open(os.path.join(dataset, "mav0/cam0/data.csv")) if not line.startswith("#")]
    out = {"dataset": os.path.basename(os.path.normpath(dataset)), "frames": len(frames)}
    stamps, positions = read_estimate(trajectory) if os.path.isfile(trajectory) else (np.zeros(0, np.int64), np.zeros((0, 3)))
    # Each estimate with the ground-truth row at its stamp (nearest, within 1 ms).
    nearest = np.clip(np.searchsorted(truth_ns, stamps), 1, len(truth_ns) - 1)
    nearest = np.where(np.abs(truth_ns[nearest - 1] - stamps) < np.abs(truth_ns[nearest] - stamps), nearest - 1, nearest)
    matched = [(k, int(i)) for k, i in enumerate(nearest) if abs(int(truth_ns[i]) - int(stamps[k])) < 1_000_000]
    out["poses"], out["matched"] = len(stamps), len(matched)
    flow = [int(line.split(",")[1]) for line in open(features) if not line.startswith("#")] if os.path.isfile(features) else []
    out["features_per_frame"] = {"mean": float(np.mean(flow)) if flow else 0.0, "min": int(min(flow)) if flow else 0}
    if len(matched) < 10:
        out.update(initialised=False, tracked_to_end=False, ate_rmse_m=None, path_m=None, ate_percent=None)
        print(json.dumps(out))
        return 0
    e = positions[[k for k, _ in matched]]
    g = truth[[i for _, i in matched], 1:4]
    r, t = align(e, g)
    errors = np.linalg.norm(e @ r.T + t - g, axis=1)
    span = (truth_ns >= stamps[matched[0][0]]) & (truth_ns <= stamps[matched[-1][0]])
    path = float(np.linalg.norm(np.diff(truth[span, 1:4], axis=0), axis=1).sum())
    frame_ns = (frames[-1] - frames[0]) / max(len(frames) - 1, 1)
    out["initialised"] = len(matched) >= 0.9 * len(frames)
    out["tracked_to_end"] = bool(stamps[matched[-1][0]] >= frames[-1] - 1.5 * frame_ns and np.isfinite(e).all())
    out["ate_rmse_m"] = float(np.sqrt(np.mean(errors ** 2)))
    out["ate_max_m"] = float(errors.max())
    out["path_m"] = path
    out["ate_percent"] = 100 * out["ate_rmse_m"] / path if path > 0 else None
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
