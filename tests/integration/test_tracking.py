#!/usr/bin/env python3
"""Images a visual front end can track, from any rig on any trajectory: `vimu synth --images`
with the EuRoC stereo rig and the course's camera on the course and on both real trajectories
of ../shared/data (skipped, said, where absent). On every frame of every camera, by OpenCV as
an independent front end:
  - goodFeaturesToTrack (quality 0.01, 10 px apart) finds >= 150 corners, spread over >= 10 of
    the 16 cells of a 4 x 4 grid (a cell counts with 3 corners or more);
  - pyramidal KLT (21 x 21 window, 5 levels) keeps >= 80 % of them to the next frame, a corner
    kept when KLT tracks it to within 1 px of where it truly goes: its ray cast into the room
    (patches.csv) from the written camera pose, moved to the next pose and projected by OpenCV.
    KLT starts, as a VIO front end runs it, from the rotation since the last frame (what the
    gyro gives): the EuRoC flight turns at up to 2.4 rad/s, so between its 20 Hz frames the
    course camera (looking down) sees the floor move by 70-105 px and 12 % of it leave the view;
    KLT from zero flow keeps 60 % there (printed beside, not asserted), from the rotation 84 %;
  - synth reports no nearly blank image, and the run's report says so per camera.
Corners are tracked in a fixed subsample (every 3rd) to bound the time; the fraction is the same.
(The 5 levels: at 1/16 scale a 21 px window reaches the ~100 px moves of the fastest frames.)
Usage: test_tracking.py VIMU PROJECT_DIR
"""
import json
import multiprocessing
import os
import subprocess
import sys
import tempfile

import cv2
import numpy as np
import yaml

from test_camera import read_poses  # TUM camera poses, stamps parsed exactly
from vimu_check import check, finish


def camera_matrices(camera):
    fx, fy, cx, cy = camera["intrinsics"]
    k = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1]], dtype=float)
    d = np.array(camera["distortion_coeffs"], dtype=float) if camera["distortion_model"] == "radtan" else np.zeros(4)
    return k, d


def cast(patches, t_wc, k, d, pixels):
    """The world points the pixels see: each ray to the nearest patch it hits inside."""
    n = cv2.undistortPointsIter(pixels.reshape(-1, 1, 2).astype(np.float64), k, d, None, None,
                                (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 40, 1e-12)).reshape(-1, 2)
    rays = np.hstack([n, np.ones((len(n), 1))]) @ t_wc[:3, :3].T
    origin, best = t_wc[:3, 3], np.full(len(n), np.inf)
    for q in patches:
        o, a, b = q[0:3], q[3:6], q[6:9]
        normal = np.cross(a, b)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = ((o - origin) @ normal) / (rays @ normal)
        p = origin + s[:, None] * rays - o
        u, v = p @ a / (a @ a), p @ b / (b @ b)
        hit = (s > 0) & (u >= 0) & (u <= 1) & (v >= 0) & (v <= 1) & (s < best)
        best[hit] = s[hit]
    return origin + best[:, None] * rays


def rotated(kk, d, pixels, r_next_from_this):
    """Where pixels go under a pure rotation of the camera (infinitely far points)."""
    n = cv2.undistortPointsIter(pixels.reshape(-1, 1, 2).astype(np.float64), kk, d, None, None,
                                (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 40, 1e-12)).reshape(-1, 2)
    rays = np.hstack([n, np.ones((len(n), 1))]) @ r_next_from_this.T
    rays[rays[:, 2] < 1e-3, 2] = 1e-3  # (behind the next view: lost anyway)
    projected, _ = cv2.projectPoints(rays.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), kk, d)
    return projected.astype(np.float32)


def klt_kept(image, following, sample, truth, start=None):
    """The share KLT tracks to within 1 px of the truth, from zero flow or from `start`."""
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 30, 0.01)
    if start is None:
        tracked, status, _ = cv2.calcOpticalFlowPyrLK(image, following, sample, None, winSize=(21, 21), maxLevel=4, criteria=criteria)
    else:
        tracked, status, _ = cv2.calcOpticalFlowPyrLK(image, following, sample, start.copy(), winSize=(21, 21), maxLevel=4,
                                                      criteria=criteria, flags=cv2.OPTFLOW_USE_INITIAL_FLOW)
    error = np.linalg.norm(tracked.reshape(-1, 2) - truth.reshape(-1, 2), axis=1)
    return float(((status.ravel() == 1) & (error < 1.0)).mean())


def frame_pair(job):
    """Corners of frame k and how many KLT keeps to frame k + 1, seeded by the rotation and
    from zero flow (None for the last frame)."""
    folder, names, k, camera, poses, patches = job
    image = cv2.imread(os.path.join(folder, "data", names[k]), cv2.IMREAD_UNCHANGED)
    h, w = image.shape
    corners = cv2.goodFeaturesToTrack(image, 0, 0.01, 10)
    corners = np.zeros((0, 1, 2), np.float32) if corners is None else corners
    column = np.clip((corners[:, 0, 0] * 4 // w).astype(int), 0, 3)
    row = np.clip((corners[:, 0, 1] * 4 // h).astype(int), 0, 3)
    cells = int((np.bincount(row * 4 + column, minlength=16) >= 3).sum())
    if k + 1 == len(names) or len(corners) == 0:
        return len(corners), cells, None, None
    following = cv2.imread(os.path.join(folder, "data", names[k + 1]), cv2.IMREAD_UNCHANGED)
    sample = np.ascontiguousarray(corners[::3])
    kk, d = camera_matrices(camera)
    t0, t1 = int(names[k][:-4]), int(names[k + 1][:-4])
    world = cast(patches, poses[t0], kk, d, sample.reshape(-1, 2))
    t_cw = np.linalg.inv(poses[t1])
    truth, _ = cv2.projectPoints((world @ t_cw[:3, :3].T + t_cw[:3, 3]).reshape(-1, 1, 3), np.zeros(3), np.zeros(3), kk, d)
    start = rotated(kk, d, sample, poses[t1][:3, :3].T @ poses[t0][:3, :3])
    return len(corners), cells, klt_kept(image, following, sample, truth, start), klt_kept(image, following, sample, truth)


def check_dataset(root, label, pool):
    chain = yaml.safe_load(open(os.path.join(root, "camchain.yaml")))
    patches = np.loadtxt(os.path.join(root, "patches.csv"), delimiter=",", comments="#", ndmin=2)[:, 1:]
    report = json.load(open(os.path.join(root, "report.json")))
    for name, camera in chain.items():
        folder = os.path.join(root, "mav0", name)
        names = [line.strip().split(",")[1] for line in open(os.path.join(folder, "data.csv")) if not line.startswith("#")]
        poses = read_poses(os.path.join(folder, "data_tum.txt"))
        results = pool.map(frame_pair, [(folder, names, k, camera, poses, patches) for k in range(len(names))], chunksize=16)
        corners = np.array([r[0] for r in results])
        cells = np.array([r[1] for r in results])
        kept = np.array([r[2] for r in results if r[2] is not None])
        unaided = np.array([r[3] for r in results if r[3] is not None])
        worst = int(np.argmin(kept)) if len(kept) else -1
        check(len(names) > 100 and corners.min() >= 150 and cells.min() >= 10,
              f"{label} {name}: every one of {len(names)} frames has >= 150 corners in >= 10 of 16 cells "
              f"(fewest {corners.min()} corners, {cells.min()} cells; median {int(np.median(corners))})")
        check(len(kept) == len(names) - 1 and kept.min() >= 0.8,
              f"{label} {name}: KLT keeps >= 80 % to the next frame, within 1 px of the truth, on every pair "
              f"(worst {kept.min():.3f} at pair {worst}, median {np.median(kept):.3f}; from zero flow worst {unaided.min():.3f}, "
              f"median {np.median(unaided):.3f})")
        check(report.get("blank_images", {}).get(name) == 0, f"{label} {name}: no nearly blank image reported ({report.get('blank_images')})")


def main():
    vimu, project = sys.argv[1], sys.argv[2]
    data = os.path.join(project, "..", "shared", "data")
    trajectories = [("course", ["--course"]),
                    ("EuRoC V1_02", [os.path.join(data, "euroc_V1_02_medium", "groundtruth_200Hz.csv")]),
                    ("TUM fr1/xyz", [os.path.join(data, "tum_rgbd_fr1_xyz", "groundtruth.txt")])]
    with tempfile.TemporaryDirectory() as work, multiprocessing.Pool(2) as pool:
        for label, motion in trajectories:
            if motion[0] != "--course" and not os.path.isfile(motion[0]):
                print(f"skip {label}: {motion[0]} is absent (the shared real datasets are not on this machine)")
                continue
            for rig in ("euroc", "course"):
                root = os.path.join(work, f"{label.split()[0]}-{rig}")
                r = subprocess.run([vimu, "synth", *motion, "--camera", rig, "--images", "--output", root, "--report-json",
                                    os.path.join(root, "report.json")], capture_output=True, text=True)
                check(r.returncode == 0, f"synth {label} --camera {rig} --images: {r.stderr.strip()[-200:]}")
                if r.returncode != 0:
                    continue
                check_dataset(root, f"{label}, {rig} rig", pool)
    return finish()


if __name__ == "__main__":
    sys.exit(main())
