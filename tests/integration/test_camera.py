#!/usr/bin/env python3
"""The camera side of `vimu synth` against independent references:
  - observations: every landmark projected with the written camera pose and the intrinsics by
    OpenCV (cv2.projectPoints for radial-tangential, cv2.fisheye.projectPoints for
    equidistant, plain numpy for the course pinhole) reproduces the written pixels to 1e-9 px;
  - the visible sets equal a brute-force numpy implementation of the rules: in front, in the
    image (pixel centres 0..w-1, 0..h-1), facing the camera and not behind a patch;
  - the course house: the course simulator's points (house.txt's distinct segment ends, then
    each + (0.5, 0.5, -0.5)), its keyframe layout (x y z 1 x_n y_n), its lines file;
  - camera poses T_WC equal the ground truth's T_WB times T_BC; sensor.yaml has EuRoC's keys;
  - rendered images: an independent front end (OpenCV corners, KLT, essential matrix) recovers
    each consecutive pair's relative rotation; OpenCV's cornerSubPix finds each landmark's
    cell corner at its projection; data.csv lists PNGs that exist, named by ns stamps;
    image noise and motion blur as asked;
  - bad camchain files are refused with the key named.
Usage: test_camera.py VIMU
"""
import os
import subprocess
import sys
import tempfile

import warnings

import cv2
import numpy as np
import yaml
from vimu_check import check, finish


def quat_to_matrix(x, y, z, w):
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def read_poses(path):
    """TUM lines -> {stamp_ns: 4x4 T_WC}, stamps parsed exactly from the text."""
    poses = {}
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        f = line.split()
        sign = -1 if f[0].startswith("-") else 1
        seconds, fraction = f[0].lstrip("-").split(".")
        stamp = sign * (int(seconds) * 1_000_000_000 + int(fraction.ljust(9, "0")))
        t = np.eye(4)
        t[:3, :3] = quat_to_matrix(*map(float, f[4:8]))
        t[:3, 3] = list(map(float, f[1:4]))
        poses[stamp] = t
    return poses


def read_observations(path):
    frames = {}
    for line in open(path):
        if line.startswith("#"):
            continue
        t, lid, u, v = line.strip().split(",")
        frames.setdefault(int(t), {})[int(lid)] = (float(u), float(v))
    return frames


def read_landmarks(root):
    rows = np.loadtxt(os.path.join(root, "landmarks.csv"), delimiter=",", comments="#", ndmin=2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the house has no patches: an empty table
        patches = np.loadtxt(os.path.join(root, "patches.csv"), delimiter=",", comments="#", ndmin=2)
    return rows[:, 0].astype(int), rows[:, 1:4], rows[:, 4].astype(int), patches.reshape(-1, 10)[:, 1:]


def project(camera, points_c):
    """Pixels of camera-frame points by OpenCV (or numpy for no distortion)."""
    k = np.array([[camera["intrinsics"][0], 0, camera["intrinsics"][2]], [0, camera["intrinsics"][1], camera["intrinsics"][3]], [0, 0, 1]], dtype=float)
    model = camera["distortion_model"]
    d = np.array(camera["distortion_coeffs"], dtype=float)
    if model == "none":
        uv = points_c[:, :2] / points_c[:, 2:3]
        return uv * [k[0, 0], k[1, 1]] + [k[0, 2], k[1, 2]]
    if model == "radtan":
        pixels, _ = cv2.projectPoints(points_c.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), k, d)
    else:
        pixels, _ = cv2.fisheye.projectPoints(points_c.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), k, d)
    return pixels.reshape(-1, 2)


def ray_hits_patch(origin, direction, patch):
    o, a, b = patch[0:3], patch[3:6], patch[6:9]
    n = np.cross(a, b)
    along = n @ direction
    if abs(along) < 1e-15:
        return -1
    s = n @ (o - origin) / along
    if s <= 0:
        return -1
    q = origin + s * direction - o
    ka, kb = q @ a / (a @ a), q @ b / (b @ b)
    return s if 0 <= ka <= 1 and 0 <= kb <= 1 else -1


def visible(camera, t_wc, positions, patch_of, patches):
    """The rules, brute force: in front (depth 0.1..100 m), in the image, facing, unoccluded."""
    t_cw = np.linalg.inv(t_wc)
    pc = positions @ t_cw[:3, :3].T + t_cw[:3, 3]
    centre = t_wc[:3, 3]
    w, h = camera["resolution"]
    seen = {}
    front = np.where((pc[:, 2] >= 0.1) & (pc[:, 2] <= 100))[0]
    if len(front) == 0:
        return seen
    uv = project(camera, pc[front])
    for i, (u, v) in zip(front, uv):
        if not (0 <= u <= w - 1 and 0 <= v <= h - 1):
            continue
        p = positions[i]
        if patch_of[i] >= 0:
            q = patches[patch_of[i]]
            if np.cross(q[3:6], q[6:9]) @ (centre - p) <= 0:
                continue
        hidden = any(0 < s < 1 - 1e-9 and s > 1e-9 for s in
                     (ray_hits_patch(centre, p - centre, q) for j, q in enumerate(patches) if j != patch_of[i]))
        if not hidden:
            seen[i] = (u, v)
    return seen


def compare_run(root, label, max_frames=None):
    chain = yaml.safe_load(open(os.path.join(root, "camchain.yaml")))
    ids, positions, patch_of, patches = read_landmarks(root)
    check(list(ids) == list(range(len(ids))), f"{label}: landmark ids are 0..{len(ids) - 1}")
    for name, camera in chain.items():
        poses = read_poses(os.path.join(root, "mav0", name, "data_tum.txt"))
        observed = read_observations(os.path.join(root, "mav0", name, "observations.csv"))
        worst, set_mismatch, total, frames = 0.0, 0, 0, 0
        for stamp, t_wc in sorted(poses.items())[:max_frames]:
            expected = visible(camera, t_wc, positions, patch_of, patches)
            got = observed.get(stamp, {})
            if set(expected) != set(got):
                set_mismatch += 1
                if set_mismatch <= 3:
                    print(f"  {name} {stamp}: only ours {sorted(set(got) - set(expected))[:8]}, only reference {sorted(set(expected) - set(got))[:8]}")
            for lid in set(expected) & set(got):
                worst = max(worst, abs(expected[lid][0] - got[lid][0]), abs(expected[lid][1] - got[lid][1]))
            total += len(got)
            frames += 1
        check(set_mismatch == 0, f"{label} {name}: visible sets equal the brute-force rules on all {frames} frames ({total} observations)")
        check(total > 10 * frames, f"{label} {name}: {total / max(frames, 1):.1f} landmarks per frame on average")
        check(worst < 1e-9, f"{label} {name}: pixels equal the reference projection (worst {worst:.2g} px)")


def check_pose_chain(root, label):
    chain = yaml.safe_load(open(os.path.join(root, "camchain.yaml")))
    truth = np.loadtxt(os.path.join(root, "mav0", "state_groundtruth_estimate0", "data.csv"), delimiter=",", comments="#", ndmin=2)
    by_stamp = {int(r[0]): r for r in truth}
    for name, camera in chain.items():
        t_bc = np.linalg.inv(np.array(camera["T_cam_imu"]))
        shift_ns = round(camera["timeshift_cam_imu"] * 1e9)  # Kalibr: t_imu = t_cam + timeshift
        sensor = yaml.safe_load(open(os.path.join(root, "mav0", name, "sensor.yaml")))
        keys = {"sensor_type", "comment", "T_BS", "rate_hz", "resolution", "camera_model", "intrinsics", "distortion_model",
                "distortion_coefficients"}
        check(keys <= set(sensor) and sensor["sensor_type"] == "camera" and sensor["T_BS"]["rows"] == 4,
              f"{label} {name}: sensor.yaml has EuRoC's keys")
        check(np.allclose(np.array(sensor["T_BS"]["data"]).reshape(4, 4), t_bc, atol=1e-12),
              f"{label} {name}: sensor.yaml's T_BS is camchain's T_cam_imu inverted")
        worst, compared = 0.0, 0
        for stamp, t_wc in read_poses(os.path.join(root, "mav0", name, "data_tum.txt")).items():
            if stamp + shift_ns not in by_stamp:  # a 30 Hz frame between two 200 Hz ground-truth rows
                continue
            compared += 1
            r = by_stamp[stamp + shift_ns]
            t_wb = np.eye(4)
            t_wb[:3, :3] = quat_to_matrix(r[5], r[6], r[7], r[4])
            t_wb[:3, 3] = r[1:4]
            worst = max(worst, np.abs(t_wb @ t_bc - t_wc).max())
        check(compared > 50 and worst < 1e-6,
              f"{label} {name}: {compared} camera poses at ground-truth stamps are T_WB T_BC (worst {worst:.2g})")


def check_house(root):
    segments = [(0, 0, 0, 0, 0, 6.5), (10, 0, 0, 10, 0, 6.5), (10, 10, 0, 10, 10, 6.5), (0, 10, 0, 0, 10, 6.5),
                (0, 0, 0, 10, 0, 0), (10, 0, 0, 10, 10, 0), (10, 10, 0, 0, 10, 0), (0, 10, 0, 0, 0, 0),
                (0, 0, 6.5, 0, 5, 10), (0, 5, 10, 0, 10, 6.5), (10, 0, 6.5, 10, 5, 10), (10, 5, 10, 10, 10, 6.5),
                (0, 5, 10, 10, 5, 10), (0, 0, 6.5, 10, 0, 6.5), (0, 10, 6.5, 10, 10, 6.5), (0, 6, 0, 0, 8, 0),
                (0, 8, 0, 0, 8, 5), (0, 8, 5, 0, 6, 5), (0, 6, 5, 0, 6, 0), (0, 2, 2.5, 0, 4, 2.5),
                (0, 4, 2.5, 0, 4, 5), (0, 4, 5, 0, 2, 5), (0, 2, 5, 0, 2, 2.5)]
    points = []
    for s in segments:
        for p in (s[:3], s[3:]):
            if p not in points:
                points.append(p)
    points = np.array(points + [tuple(np.add(p, (0.5, 0.5, -0.5))) for p in points])
    written = np.loadtxt(os.path.join(root, "all_points.txt"))
    check(written.shape == (len(points), 4) and np.array_equal(written[:, :3], points),
          f"house: all_points.txt holds the course simulator's {len(points)} points in its order")
    poses = sorted(read_poses(os.path.join(root, "mav0", "cam0", "data_tum.txt")).items())
    worst, mismatch = 0.0, 0
    for k, (_, t_wc) in enumerate(poses):
        t_cw = np.linalg.inv(t_wc)
        pc = points @ t_cw[:3, :3].T + t_cw[:3, 3]
        n = pc[:, :2] / pc[:, 2:3]
        u, v = n[:, 0] * 460 + 255, n[:, 1] * 460 + 255
        rule = (pc[:, 2] > 0) & (u >= 0) & (u <= 639) & (v >= 0) & (v <= 639)  # in front, in the 640 x 640 image
        frame = np.loadtxt(os.path.join(root, "keyframe", f"all_points_{k}.txt"), ndmin=2).reshape(-1, 6)
        expected = points[rule]
        if frame.shape[0] != len(expected) or not np.array_equal(frame[:, :3], expected):
            mismatch += 1
            continue
        worst = max(worst, np.abs(frame[:, 4:6] - n[rule]).max() if len(expected) else 0)
        lines = np.loadtxt(os.path.join(root, "keyframe", f"all_lines_{k}.txt"), ndmin=2).reshape(-1, 4)
        index = {tuple(p): i for i, p in enumerate(points)}
        expected_lines = [np.concatenate([n[index[s[:3]]], n[index[s[3:]]]]) for s in segments
                          if pc[index[s[:3]], 2] > 0 and pc[index[s[3:]], 2] > 0]
        if len(lines) != len(expected_lines) or (len(lines) and np.abs(lines - np.array(expected_lines)).max() > 1e-12):
            mismatch += 1
    check(mismatch == 0, f"house: keyframe points and lines of all {len(poses)} frames follow the course simulator's rules")
    check(worst < 1e-12, f"house: normalized coordinates equal x/z, y/z (worst {worst:.2g})")


def camera_matrix(camera):
    fx, fy, cx, cy = camera["intrinsics"]
    return np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1]], dtype=float)


def normalized_points(camera, pixels):
    k, d = camera_matrix(camera), np.array(camera["distortion_coeffs"], dtype=float)
    pts = pixels.reshape(-1, 1, 2).astype(np.float64)
    if camera["distortion_model"] == "equidistant":
        return cv2.fisheye.undistortPoints(pts, k, d).reshape(-1, 2)
    if camera["distortion_model"] == "radtan":
        return cv2.undistortPointsIter(pts, k, d, None, None,
                                       (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 50, 1e-12)).reshape(-1, 2)
    return cv2.undistortPoints(pts, k, None).reshape(-1, 2)


def rotation_angle_deg(r):
    return np.degrees(np.arccos(np.clip((np.trace(r) - 1) / 2, -1, 1)))


def check_images(root, name, camera, label):
    """An independent front end (OpenCV: corners, KLT, essential matrix) on the rendered images."""
    folder = os.path.join(root, "mav0", name)
    listed = [line.strip().split(",") for line in open(os.path.join(folder, "data.csv")) if not line.startswith("#")]
    poses = read_poses(os.path.join(folder, "data_tum.txt"))
    stamps = [int(t) for t, _ in listed]
    check(stamps == sorted(poses) and all(f == f"{t}.png" and os.path.isfile(os.path.join(folder, "data", f)) for t, f in listed),
          f"{label} {name}: data.csv lists {len(listed)} PNGs named by their ns stamps, one per camera pose, all present")
    images = [cv2.imread(os.path.join(folder, "data", f), cv2.IMREAD_UNCHANGED) for _, f in listed]
    w, h = camera["resolution"]
    check(all(i is not None and i.dtype == np.uint8 and i.shape == (h, w) for i in images), f"{label} {name}: 8-bit grey {w} x {h}")
    errors = []
    for k in range(len(images) - 1):
        first, second = images[k], images[k + 1]
        corners = cv2.goodFeaturesToTrack(first, 500, 0.01, 7)
        if corners is None or len(corners) < 20:
            errors.append(180.0)
            continue
        tracked, status, _ = cv2.calcOpticalFlowPyrLK(first, second, corners, None, winSize=(21, 21), maxLevel=3)
        good = status.ravel() == 1
        n1 = normalized_points(camera, corners[good])
        n2 = normalized_points(camera, tracked[good])
        e, mask = cv2.findEssentialMat(n1, n2, np.eye(3), method=cv2.RANSAC, prob=0.999, threshold=0.5 / camera["intrinsics"][0])
        if e is None or e.shape != (3, 3):
            errors.append(180.0)
            continue
        _, r, _, _ = cv2.recoverPose(e, n1, n2, np.eye(3), mask=mask)
        t1, t2 = poses[stamps[k]], poses[stamps[k + 1]]
        r_true = t2[:3, :3].T @ t1[:3, :3]  # maps camera-1 coordinates to camera-2 (recoverPose's R)
        errors.append(rotation_angle_deg(r.T @ r_true))
    e = np.array(errors)
    print(f"  {label} {name}: relative rotation error over {len(e)} pairs: median {np.median(e):.3f} deg, "
          f"p90 {np.percentile(e, 90):.3f}, max {e.max():.3f}")
    check(len(e) > 10 and np.median(e) < 0.5, f"{label} {name}: OpenCV recovers the relative rotation, median {np.median(e):.3f} deg (< 0.5)")
    return images, stamps


def check_corners(root, name, camera, images, stamps, label):
    """A landmark is a cell corner: OpenCV's cornerSubPix finds it at its projection."""
    with open(os.path.join(root, "patches.csv")) as f:
        cell_m = float(f.readline().split()[1])
    observed = read_observations(os.path.join(root, "mav0", name, "observations.csv"))
    ids, positions, patch_of, patches = read_landmarks(root)
    poses = read_poses(os.path.join(root, "mav0", name, "data_tum.txt"))
    w, h = camera["resolution"]
    distances = []
    for image, stamp in list(zip(images, stamps))[::5]:
        t_cw = np.linalg.inv(poses[stamp])
        for lid, (u, v) in observed.get(stamp, {}).items():
            # The four neighbouring cell corners: the search window must stay inside the 4 cells.
            q = patches[patch_of[lid]]
            steps = [sign * cell_m * e / np.linalg.norm(e) for e in (q[3:6], q[6:9]) for sign in (-1, 1)]
            around = np.array([positions[lid] + s for s in steps]) @ t_cw[:3, :3].T + t_cw[:3, 3]
            if (around[:, 2] <= 0.1).any():
                continue
            pixels = project(camera, around)  # -a, +a, -b, +b
            e1, e2 = (pixels[1] - pixels[0]) / 2, (pixels[3] - pixels[2]) / 2
            cross = abs(e1[0] * e2[1] - e1[1] * e2[0])
            narrowest = cross / max(np.hypot(*e1), np.hypot(*e2))  # the cell's least width
            sine = cross / (np.hypot(*e1) * np.hypot(*e2))  # of the angle the cell edges meet at
            if narrowest < 14 or sine < 0.5 or not (12 <= u <= w - 13 and 12 <= v <= h - 13):
                continue  # cells under 14 px across, edges meeting under 30 deg (ill-posed), or the border
            guess = np.array([[[round(u) + 0.4, round(v) - 0.4]]], dtype=np.float32)
            refined = cv2.cornerSubPix(image, guess, (4, 4), (-1, -1),
                                       (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 50, 1e-4))
            distances.append(np.hypot(refined[0, 0, 0] - u, refined[0, 0, 1] - v))
    d = np.array(distances)
    print(f"  {label} {name}: {len(d)} landmark corners: distance to the projection median {np.median(d):.3f} px, "
          f"p95 {np.percentile(d, 95):.3f}, max {d.max():.3f}")
    check(len(d) > 100 and np.percentile(d, 99) < 0.5,
          f"{label} {name}: rendered corners lie within 0.5 px of their landmarks' projections (p99 {np.percentile(d, 99):.3f} px)")


def run(args):
    return subprocess.run(args, capture_output=True, text=True)


def main():
    vimu = sys.argv[1]
    with tempfile.TemporaryDirectory() as work:
        def path(name):
            return os.path.join(work, name)

        # The course with its own camera and house, 30 Hz like the course simulator.
        r = run([vimu, "synth", "--course", "--duration", "20", "--still-start", "0", "--noise-off", "--camera", "course", "--features",
                 "--camera-rate", "30", "--output", path("house")])
        check(r.returncode == 0, f"synth --camera course --features: {r.stderr.strip()[-200:]}")
        if r.returncode == 0:
            check_house(path("house"))
            compare_run(path("house"), "course house")
            check_pose_chain(path("house"), "course house")

        # Distorted cameras on walls around the course: radtan and equidistant (Kalibr camchain),
        # a stereo pair with a time offset, occlusion by the walls.
        course_cam_imu = [[0, -1, 0, 0.04], [0, 0, 1, -0.03], [-1, 0, 0, 0.05], [0, 0, 0, 1]]
        second = [[0, -1, 0, -0.06], [0, 0, 1, -0.03], [-1, 0, 0, 0.05], [0, 0, 0, 1]]
        chain = {"cam0": {"camera_model": "pinhole", "intrinsics": [458.654, 457.296, 367.215, 248.375],
                          "distortion_model": "radtan", "distortion_coeffs": [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05],
                          "resolution": [752, 480], "T_cam_imu": course_cam_imu, "timeshift_cam_imu": 0.0},
                 "cam1": {"camera_model": "pinhole", "intrinsics": [380.0, 381.0, 376.0, 240.0],
                          "distortion_model": "equidistant", "distortion_coeffs": [0.01, -0.02, 0.003, -0.001],
                          "resolution": [752, 480], "T_cam_imu": second, "timeshift_cam_imu": 0.005}}
        with open(path("camchain.yaml"), "w") as f:
            yaml.safe_dump(chain, f)
        r = run([vimu, "synth", "--course", "--duration", "10", "--still-start", "0", "--noise-off", "--camera", path("camchain.yaml"), "--features",
                 "--scene", "room", "--output", path("walls")])
        check(r.returncode == 0, f"synth --camera camchain.yaml --scene room: {r.stderr.strip()[-200:]}")
        if r.returncode == 0:
            compare_run(path("walls"), "walls", max_frames=60)
            check_pose_chain(path("walls"), "walls")
            stamps0 = sorted(read_poses(path("walls/mav0/cam0/data_tum.txt")))
            stamps1 = sorted(read_poses(path("walls/mav0/cam1/data_tum.txt")))
            check(len(stamps0) == len(stamps1) and all(b == a - 5_000_000 for a, b in zip(stamps0, stamps1)),
                  "cam1 (timeshift_cam_imu 5 ms) stamps every trigger 5 ms before cam0")
            check(min(stamps1) >= 0, f"no camera stamps a frame before the data begins (first {min(stamps1)} ns)")
            # 200 Hz IMU, 20 Hz camera: trigger k is IMU sample 10 k (vimu emulate --camera-trigger LINE:10).
            imu_ns = set(np.loadtxt(path("walls/mav0/state_groundtruth_estimate0/data.csv"), delimiter=",", comments="#",
                                    dtype=np.int64, usecols=0).tolist())
            check(all(t in imu_ns and t % 50_000_000 == 0 for t in stamps0),
                  f"every trigger is an IMU sample, every 10th ({len(stamps0)} frames): the emulator's camera-trigger pulses")
            written = yaml.safe_load(open(path("walls/camchain.yaml")))
            check(written["cam1"]["distortion_model"] == "equidistant" and
                  np.allclose(written["cam1"]["T_cam_imu"], second, atol=1e-15) and written["cam1"]["timeshift_cam_imu"] == 0.005,
                  "the camchain written beside the dataset reads back as given")

        # Rendered images: the course camera, and the EuRoC-like stereo pair with its distortion.
        # (Without the start at rest, on by default with a camera: these check the geometry of a
        # moving camera, frame to frame.)
        r = run([vimu, "synth", "--course", "--duration", "10", "--still-start", "0", "--noise-off", "--camera", "course", "--images", "--features",
                 "--output", path("images")])
        check(r.returncode == 0, f"synth --camera course --images: {r.stderr.strip()[-200:]}")
        if r.returncode == 0:
            camera = yaml.safe_load(open(path("images/camchain.yaml")))["cam0"]
            images, stamps = check_images(path("images"), "cam0", camera, "course images")
            check_corners(path("images"), "cam0", camera, images, stamps, "course images")
        r = run([vimu, "synth", "--course", "--duration", "5", "--still-start", "0", "--noise-off", "--camera", path("camchain.yaml"), "--images",
                 "--features", "--output", path("distorted")])
        check(r.returncode == 0, f"synth --camera camchain.yaml --images: {r.stderr.strip()[-200:]}")
        if r.returncode == 0:
            for name, camera in yaml.safe_load(open(path("distorted/camchain.yaml"))).items():
                images, stamps = check_images(path("distorted"), name, camera, "distorted images")
                check_corners(path("distorted"), name, camera, images, stamps, "distorted images")

        # Image noise and motion blur against the clean images of the same frames.
        # (the same 1 s course: the walls are sized from the trajectory, so a longer run has other walls)
        r0 = run([vimu, "synth", "--course", "--duration", "1", "--still-start", "0", "--noise-off", "--camera", "course", "--images",
                  "--output", path("sharp")])
        r1 = run([vimu, "synth", "--course", "--duration", "1", "--still-start", "0", "--noise-off", "--camera", "course", "--images",
                  "--image-noise", "4", "--output", path("grain")])
        r2 = run([vimu, "synth", "--course", "--duration", "1", "--still-start", "0", "--noise-off", "--camera", "course", "--images",
                  "--exposure", "0.08", "--output", path("blur")])
        if r0.returncode == 0 and r1.returncode == 0 and r2.returncode == 0:
            def image(root, stamp):
                return cv2.imread(os.path.join(root, "mav0", "cam0", "data", f"{stamp}.png"), cv2.IMREAD_UNCHANGED).astype(float)
            stamp = 500000000
            clean, grain, blur = image(path("sharp"), stamp), image(path("grain"), stamp), image(path("blur"), stamp)
            unclipped = (clean > 20) & (clean < 235)
            d = (grain - clean)[unclipped]
            check(abs(d.std() - 4) < 0.15 and abs(d.mean()) < 0.1, f"--image-noise 4: sigma {d.std():.3f} levels, mean {d.mean():.3f}")
            def sharpness(i):
                return np.mean(np.diff(i, axis=1)[:-1] ** 2 + np.diff(i, axis=0)[:, :-1] ** 2)
            check(sharpness(blur) < 0.8 * sharpness(clean),
                  f"--exposure 0.08 blurs: gradient energy {sharpness(blur):.2f} vs {sharpness(clean):.2f} sharp")
        else:
            check(False, f"synth --image-noise / --exposure: {r1.stderr.strip()[-160:]} {r2.stderr.strip()[-160:]}")

        # Noise: same visible sets, pixel differences with the stated sigma.
        r = run([vimu, "synth", "--course", "--duration", "10", "--still-start", "0", "--noise-off", "--camera", "course", "--features",
                 "--pixel-noise", "0.5", "--output", path("noisy")])
        if r.returncode == 0 and os.path.exists(path("house")):
            a = read_observations(path("house/mav0/cam0/observations.csv"))
            b = read_observations(path("noisy/mav0/cam0/observations.csv"))
            d = np.array([np.subtract(b[t][i], a[t][i]) for t in b if t in a for i in b[t] if i in a[t]])
            check(len(d) > 1000 and abs(d.std() - 0.5) < 0.02 and abs(d.mean()) < 0.02,
                  f"--pixel-noise 0.5: {len(d)} differences, sigma {d.std():.4f}, mean {d.mean():.4f}")
        else:
            check(False, f"synth --pixel-noise: {r.stderr.strip()[-200:]}")

        # Bad camera files and options: refused, naming the problem.
        def bad(change, expect):
            broken = yaml.safe_load(yaml.safe_dump(chain))
            change(broken)
            with open(path("bad.yaml"), "w") as f:
                yaml.safe_dump(broken, f)
            r = run([vimu, "synth", "--course", "--duration", "1", "--camera", path("bad.yaml"), "--output", path("bad")])
            check(r.returncode != 0 and r.returncode > 0 and expect in r.stderr, f"camchain {expect!r}: {r.stderr.strip()[-160:]!r}")
        bad(lambda c: c["cam0"].update(intrinsics=[float("nan"), 1, 2, 3]), "intrinsics")
        bad(lambda c: c["cam0"].pop("T_cam_imu"), "T_cam_imu")
        bad(lambda c: c["cam0"].update(camera_model="omni"), "omni")
        bad(lambda c: c["cam0"].update(distortion_model="kannala"), "kannala")
        bad(lambda c: c["cam0"].update(resolution=[0, 480]), "resolution")
        bad(lambda c: c["cam0"]["T_cam_imu"][0].__setitem__(0, 2.0), "T_cam_imu: the rotation part")
        bad(lambda c: c["cam0"].update(timeshift_cam_imu=2.0), "timeshift_cam_imu")
        bad(lambda c: c["cam1"].update(distortion_coeffs=[1, 2]), "distortion_coeffs")
        for args, expect in [(["--camera", "nope"], "nope"), (["--features"], "--camera"),
                             (["--camera", "course", "--camera-extrinsic", "0,0,0"], "--camera-extrinsic"),
                             (["--camera", "course", "--pixel-noise", "1"], "--features"),
                             (["--camera", "course", "--images", "--scene", "house"], "--scene room"),
                             (["--camera", "course", "--exposure", "0.01"], "--images")]:
            r = run([vimu, "synth", "--course", "--duration", "1", "--output", path("bad")] + args)
            check(r.returncode > 0 and expect in r.stderr, f"synth {' '.join(args)}: {r.stderr.strip()[-160:]!r}")

    return finish()


if __name__ == "__main__":
    sys.exit(main())
