#!/usr/bin/env python3
"""The calibration files `vimu synth` writes beside a dataset, read as each VIO reads them:
  - Kalibr's camchain.yaml and imu.yaml with its config reader's rules (kalibr_common's
    ConfigReader, restated here: every real a float, resolution ints, cam_overlaps indices of
    the chain, distortion coefficient counts per model, timeshift_cam_imu a float, positive
    noise densities and rate);
  - Basalt's calibration JSON (json: cereal's value0, T_imu_cam, camera types and parameters);
  - OpenVINS's kalibr_imu_chain.yaml, kalibr_imucam_chain.yaml and estimator_config.yaml
    through OpenCV's FileStorage (what OpenVINS parses them with);
and every value equal to the rig and noise the data was made with: the EuRoC pair's published
T_BS and intrinsics, the course camera, a camchain with an equidistant camera and a 5 ms
timeshift, and the euroc-adis16448 profile's published noise.
Usage: test_vio_files.py VIMU
"""
import json
import os
import subprocess
import sys
import tempfile

import cv2
import numpy as np
import yaml

from test_camera import quat_to_matrix
from vimu_check import check, finish


def kalibr_camchain_faults(chain):
    """Kalibr's CameraChainParameters / CameraParameters checks, in order, as messages."""
    faults, count = [], len(chain)
    for i in range(count):
        name = f"cam{i}"
        if name not in chain:
            return [f"Field '{name}' missing"]
        c = chain[name]
        for key in ("camera_model", "intrinsics", "distortion_model", "distortion_coeffs", "resolution", "rostopic", "T_cam_imu",
                    "timeshift_cam_imu", "cam_overlaps") + (("T_cn_cnm1",) if i > 0 else ()):
            if key not in c:
                faults.append(f"{name}: Field '{key}' missing")
        if faults:
            continue
        if c["camera_model"] not in ("pinhole", "omni", "ds") or len(c["intrinsics"]) != 4:
            faults.append(f"{name}: invalid intrinsics")
        if not all(isinstance(v, float) for v in c["intrinsics"]) or min(c["intrinsics"]) < 0:
            faults.append(f"{name}: invalid focalLength/principalPoint (floats)")
        needed = {"radtan": 4, "equidistant": 4, "fov": 1, "none": 0}.get(c["distortion_model"])
        if needed is None or len(c["distortion_coeffs"]) != needed:
            faults.append(f"{name}: distortion model '{c['distortion_model']}' requires {needed} coefficients")
        if len(c["resolution"]) != 2 or not all(isinstance(v, int) for v in c["resolution"]):
            faults.append(f"{name}: invalid resolution")
        if not isinstance(c["rostopic"], str):
            faults.append(f"{name}: rostopic has to be a string")
        if not isinstance(c["timeshift_cam_imu"], float):
            faults.append(f"{name}: invalid timeshift cam-imu")
        if any(not isinstance(j, int) or j >= count for j in c["cam_overlaps"]):
            faults.append(f"{name}: out-of-range camera id in cam_overlaps")
        for key in ("T_cam_imu",) + (("T_cn_cnm1",) if i > 0 else ()):
            m = np.array(c[key], dtype=float)
            if m.shape != (4, 4) or not np.allclose(m[:3, :3] @ m[:3, :3].T, np.eye(3), atol=1e-9):
                faults.append(f"{name}: invalid {key}")
    return faults


def kalibr_imu_faults(imu):
    faults = []
    for key in ("rostopic", "update_rate", "accelerometer_noise_density", "accelerometer_random_walk", "gyroscope_noise_density",
                "gyroscope_random_walk"):
        if key not in imu:
            faults.append(f"Field '{key}' missing")
        elif key != "rostopic" and not (isinstance(imu[key], float) and imu[key] > 0):
            faults.append(f"invalid {key} (a positive float)")
    return faults


def check_basalt(root, chain, imu, label):
    basalt = json.load(open(os.path.join(root, "basalt_calibration.json")))["value0"]
    ok = len(basalt["T_imu_cam"]) == len(basalt["intrinsics"]) == len(basalt["resolution"]) == len(chain)
    kinds = {"radtan": "pinhole-radtan8", "equidistant": "kb4", "none": "pinhole"}
    for i, (name, c) in enumerate(sorted(chain.items())):
        t_bc = np.linalg.inv(np.array(c["T_cam_imu"]))
        pose = basalt["T_imu_cam"][i]
        ok = ok and np.allclose(quat_to_matrix(pose["qx"], pose["qy"], pose["qz"], pose["qw"]), t_bc[:3, :3], atol=1e-12)
        ok = ok and np.allclose([pose["px"], pose["py"], pose["pz"]], t_bc[:3, 3], atol=1e-15)
        intr = basalt["intrinsics"][i]
        k = intr["intrinsics"]
        ok = ok and intr["camera_type"] == kinds[c["distortion_model"]] and [k["fx"], k["fy"], k["cx"], k["cy"]] == c["intrinsics"]
        if c["distortion_model"] == "radtan":
            ok = ok and [k["k1"], k["k2"], k["p1"], k["p2"]] == c["distortion_coeffs"] and k["k3"] == k["k4"] == k["k5"] == k["k6"] == 0
            ok = ok and k["rpmax"] > 0.5
        if c["distortion_model"] == "equidistant":
            ok = ok and [k["k1"], k["k2"], k["k3"], k["k4"]] == c["distortion_coeffs"]
        ok = ok and basalt["resolution"][i] == c["resolution"]
    check(ok, f"{label}: Basalt's T_imu_cam is camchain's T_cam_imu inverted, its camera types and parameters camchain's")
    # (imu.yaml's values have 6 digits, Basalt's all 17.)
    noise_ok = all(abs(max(basalt[k]) - imu[kalibr]) <= 1e-5 * imu[kalibr] and min(basalt[k]) > 0 for k, kalibr in (
        ("accel_noise_std", "accelerometer_noise_density"), ("gyro_noise_std", "gyroscope_noise_density"),
        ("accel_bias_std", "accelerometer_random_walk"), ("gyro_bias_std", "gyroscope_random_walk")))
    check(noise_ok and basalt["imu_update_rate"] == imu["update_rate"] and len(basalt["calib_accel_bias"]) == 9 and
          len(basalt["calib_gyro_bias"]) == 12 and basalt["cam_time_offset_ns"] == round(chain["cam0"]["timeshift_cam_imu"] * 1e9) and
          basalt["vignette"] == [],
          f"{label}: Basalt's noise per axis (largest = imu.yaml's), rate, bias models, time offset ({basalt['cam_time_offset_ns']} ns)")


def file_storage(path):
    fs = cv2.FileStorage(path, cv2.FILE_STORAGE_READ)
    if not fs.isOpened():
        raise ValueError(f"OpenCV cannot open {path}")
    return fs


def check_openvins(root, chain, imu, label):
    folder = os.path.join(root, "openvins")
    try:
        imu_storage = file_storage(os.path.join(folder, "kalibr_imu_chain.yaml"))  # (its nodes live as long as it)
        imu_chain = imu_storage.getNode("imu0")
        imucam = file_storage(os.path.join(folder, "kalibr_imucam_chain.yaml"))
        config = file_storage(os.path.join(folder, "estimator_config.yaml"))
    except ValueError as e:
        check(False, f"{label}: {e}")
        return
    ok = np.array_equal(np.array([[imu_chain.getNode("T_i_b").at(r).at(c).real() for c in range(4)] for r in range(4)]), np.eye(4))
    for key in ("accelerometer_noise_density", "accelerometer_random_walk", "gyroscope_noise_density", "gyroscope_random_walk",
                "update_rate"):
        ok = ok and imu_chain.getNode(key).real() == imu[key]
    ok = ok and imu_chain.getNode("rostopic").string() == imu["rostopic"] and imu_chain.getNode("model").string() == "kalibr"
    check(ok, f"{label}: OpenVINS's kalibr_imu_chain.yaml (OpenCV FileStorage): T_i_b identity, imu.yaml's noise and rate")
    ok = True
    for name, c in chain.items():
        node = imucam.getNode(name)
        t = np.array([[node.getNode("T_imu_cam").at(r).at(col).real() for col in range(4)] for r in range(4)])
        ok = ok and np.allclose(t, np.linalg.inv(np.array(c["T_cam_imu"])), atol=1e-12)
        ok = ok and [node.getNode("intrinsics").at(j).real() for j in range(4)] == c["intrinsics"]
        ok = ok and node.getNode("distortion_model").string() == c["distortion_model"]
        ok = ok and [int(node.getNode("resolution").at(j).real()) for j in range(2)] == c["resolution"]
        ok = ok and [int(node.getNode("cam_overlaps").at(j).real()) for j in range(node.getNode("cam_overlaps").size())] == c["cam_overlaps"]
        ok = ok and node.getNode("timeshift_cam_imu").real() == c["timeshift_cam_imu"]
    check(ok, f"{label}: OpenVINS's kalibr_imucam_chain.yaml: T_imu_cam = camchain's T_cam_imu inverted, intrinsics, overlaps")
    check(config.getNode("relative_config_imu").string() == "kalibr_imu_chain.yaml" and
          config.getNode("relative_config_imucam").string() == "kalibr_imucam_chain.yaml" and
          int(config.getNode("max_cameras").real()) == len(chain) and
          (config.getNode("use_stereo").string() == "true") == (len(chain) >= 2) and
          config.getNode("calib_cam_extrinsics").string() == "false" and abs(config.getNode("gravity_mag").real() - 9.81) < 1e-12,
          f"{label}: OpenVINS's estimator_config.yaml names the chains, {len(chain)} camera(s), nothing calibrated online")


def check_dataset(vimu, root, camera, label, expect_chain, profile_noise):
    r = subprocess.run([vimu, "synth", "--course", "--duration", "0.5", "--camera", camera, "--profile", "euroc-adis16448",
                        "--output", root], capture_output=True, text=True)
    check(r.returncode == 0, f"{label}: synth: {r.stderr.strip()[-200:]}")
    if r.returncode != 0:
        return
    chain = yaml.safe_load(open(os.path.join(root, "camchain.yaml")))
    imu = yaml.safe_load(open(os.path.join(root, "imu.yaml")))
    faults = kalibr_camchain_faults(chain)
    check(not faults, f"{label}: camchain.yaml passes Kalibr's config reader rules: {faults}")
    check(not kalibr_imu_faults(imu), f"{label}: imu.yaml passes Kalibr's rules: {kalibr_imu_faults(imu)}")
    for name, (t_cam_imu, intrinsics, overlaps) in expect_chain.items():
        c = chain[name]
        check(np.allclose(np.array(c["T_cam_imu"]), t_cam_imu, atol=1e-9) and c["intrinsics"] == intrinsics and c["cam_overlaps"] == overlaps,
              f"{label} {name}: T_cam_imu, intrinsics and cam_overlaps {c['cam_overlaps']} as the rig")
    # (The profile's values as the firmware holds them, in Q32: 2^-32 apart, 1e-5 of a 2e-5 walk.)
    check(all(abs(imu[k] / v - 1) < 1e-4 for k, v in profile_noise.items()) and imu["update_rate"] == 200.0,
          f"{label}: imu.yaml holds the profile's noise {[imu[k] for k in profile_noise]} at 200.0 Hz")
    check_basalt(root, chain, imu, label)
    check_openvins(root, chain, imu, label)


def main():
    vimu = sys.argv[1]
    # EuRoC MAV's cam0 and cam1 sensor.yaml T_BS (published), as T_cam_imu = T_BS^-1.
    t0 = np.array([[0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975],
                   [0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768],
                   [-0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949], [0, 0, 0, 1]])
    t1 = np.array([[0.0125552670891, -0.999755099723, 0.0182237714554, -0.0198435579556],
                   [0.999598781151, 0.0130119051815, 0.0251588363115, 0.0453689425024],
                   [-0.0253898008918, 0.0179005838253, 0.999517347078, 0.00786212447038], [0, 0, 0, 1]])
    euroc_noise = {"gyroscope_noise_density": 1.6968e-04, "gyroscope_random_walk": 1.9393e-05,
                   "accelerometer_noise_density": 2.0e-3, "accelerometer_random_walk": 3.0e-3}
    course_t = np.linalg.inv(np.array([[0, 0, -1, 0.05], [-1, 0, 0, 0.04], [0, 1, 0, 0.03], [0, 0, 0, 1]]))
    with tempfile.TemporaryDirectory() as work:
        check_dataset(vimu, os.path.join(work, "euroc"), "euroc", "EuRoC rig",
                      {"cam0": (np.linalg.inv(t0), [458.654, 457.296, 367.215, 248.375], [1]),
                       "cam1": (np.linalg.inv(t1), [457.587, 456.134, 379.999, 255.238], [0])}, euroc_noise)
        check_dataset(vimu, os.path.join(work, "course"), "course", "course camera",
                      {"cam0": (course_t, [460.0, 460.0, 255.0, 255.0], [])}, euroc_noise)
        chain = {"cam0": {"camera_model": "pinhole", "intrinsics": [458.654, 457.296, 367.215, 248.375], "distortion_model": "radtan",
                          "distortion_coeffs": [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05], "resolution": [752, 480],
                          "T_cam_imu": [[0, -1, 0, 0.04], [0, 0, 1, -0.03], [-1, 0, 0, 0.05], [0, 0, 0, 1]], "timeshift_cam_imu": 0.005},
                 "cam1": {"camera_model": "pinhole", "intrinsics": [380.0, 381.0, 376.0, 240.0], "distortion_model": "equidistant",
                          "distortion_coeffs": [0.01, -0.02, 0.003, -0.001], "resolution": [752, 480],
                          "T_cam_imu": [[0, 1, 0, -0.06], [0, 0, 1, -0.03], [1, 0, 0, 0.05], [0, 0, 0, 1]], "timeshift_cam_imu": 0.005}}
        path = os.path.join(work, "chain.yaml")
        with open(path, "w") as f:
            yaml.safe_dump(chain, f)
        check_dataset(vimu, os.path.join(work, "mixed"), path, "radtan + equidistant (back to back)",
                      {"cam0": (np.array(chain["cam0"]["T_cam_imu"]), chain["cam0"]["intrinsics"], []),
                       "cam1": (np.array(chain["cam1"]["T_cam_imu"]), chain["cam1"]["intrinsics"], [])}, euroc_noise)
        # The rules can fail: the camchain vimu wrote before (an int timeshift, no cam_overlaps).
        old = {"cam0": {k: v for k, v in chain["cam0"].items()}}
        old["cam0"]["timeshift_cam_imu"] = 0
        old["cam0"]["rostopic"] = "/cam0/image_raw"
        check(kalibr_camchain_faults(old) == ["cam0: Field 'cam_overlaps' missing"] and
              "cam0: invalid timeshift cam-imu" in kalibr_camchain_faults(dict(old, cam0=dict(old["cam0"], cam_overlaps=[]))),
              "the Kalibr rules refuse a camchain without cam_overlaps or with an int timeshift_cam_imu")
    return finish()


if __name__ == "__main__":
    sys.exit(main())
