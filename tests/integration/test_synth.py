#!/usr/bin/env python3
"""`vimu synth`, `vimu integrate` and `vimu plot` end to end, against independent references:
  - the course trajectory (noise off, 32-bit, 200 Hz, 20 s): the issue's error bounds and
    ordering, and the classic simulator's own Euler scheme re-implemented here in numpy,
    which must give the classic simulator's 1.038 m on our data; the ground truth against
    the course's closed form;
  - the real EuRoC V1_02 ground truth: the synthesized IMU against numerical derivatives of
    the synthesized ground truth, RK4 within 1 cm of the spline over the whole 83 s, the
    gyro against the real ADIS16448 gyro minus the ground-truth bias, fit residuals for
    V1_02 and TUM fr1/xyz; the noise model's white noise against N sqrt(rate);
  - the same samples streamed over a link (decoded by vimu decode) equal the dataset's;
  - camera poses T_WC = T_WB T_BC by numpy; bad trajectories refused with the reason;
    repairs reported; plots written as PNG files.
The real-data parts need ../shared/data next to the source tree (VIMU_SHARED_DATA overrides);
without it they are skipped with a message and the other checks still decide the result.

Usage: test_synth.py VIMU_BINARY SOURCE_DIR"""
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
from vimu_check import check, finish


def run(args):
    return subprocess.run(args, capture_output=True, text=True, timeout=600)


def load_csv(path):
    return np.loadtxt(path, delimiter=",", comments="#", ndmin=2)


def qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def rotate(q, v):
    return qmul(qmul(q, np.concatenate([[0.0], v])), q * np.array([1, -1, -1, -1]))[1:]


def rotation_matrix(q):
    return np.column_stack([rotate(q, e) for e in np.eye(3)])


def quaternion_log(q):
    if q[0] < 0:
        q = -q
    s = np.linalg.norm(q[1:])
    return q[1:] * (2 * math.atan2(s, q[0]) / s if s > 1e-12 else 2.0)


def classic_euler(imu, gt, dt, gravity=9.81):
    """vio_data_simulation's testImu Euler: sample i drives the step ending at i, dq from the
    half-angle vector, normalized."""
    q, p, v = gt[0, 4:8].copy(), gt[0, 1:4].copy(), gt[0, 8:11].copy()
    g = np.array([0, 0, -gravity])
    for i in range(1, len(imu)):
        half = imu[i, 1:4] * dt / 2
        dq = np.array([1.0, *half])
        dq /= np.linalg.norm(dq)
        acc = rotate(q, imu[i, 4:7]) + g
        q = qmul(q, dq)
        q /= np.linalg.norm(q)
        p = p + v * dt + 0.5 * dt * dt * acc
        v = v + acc * dt
    return np.linalg.norm(p - gt[-1, 1:4])


def homework_midpoint(imu, gt, dt, gravity=9.81):
    """The course homework's midpoint: mean of the two samples' rates for dq, mean of the two
    samples' world forces (at the old and the new attitude)."""
    q, p, v = gt[0, 4:8].copy(), gt[0, 1:4].copy(), gt[0, 8:11].copy()
    g = np.array([0, 0, -gravity])
    for i in range(1, len(imu)):
        half = (imu[i - 1, 1:4] + imu[i, 1:4]) / 2 * dt / 2
        dq = np.array([1.0, *half])
        dq /= np.linalg.norm(dq)
        q_new = qmul(q, dq)
        q_new /= np.linalg.norm(q_new)
        acc = (rotate(q, imu[i - 1, 4:7]) + rotate(q_new, imu[i, 4:7])) / 2 + g
        q = q_new
        p = p + v * dt + 0.5 * dt * dt * acc
        v = v + acc * dt
    return np.linalg.norm(p - gt[-1, 1:4])


def write_tum(path, rows):
    with open(path, "w") as f:
        f.write("# t tx ty tz qx qy qz qw\n")
        for r in rows:
            f.write(" ".join(r) + "\n")


def tum_rows(n, period=0.01, start=100.0):
    rows = []
    for k in range(n):
        angle = 0.05 * k
        rows.append([f"{start + k * period:.4f}", f"{0.01 * k:.6f}", "0", "1", "0", "0", f"{math.sin(angle / 2):.9f}",
                     f"{math.cos(angle / 2):.9f}"])
    return rows


def main():
    vimu, source = sys.argv[1], sys.argv[2]
    data = os.environ.get("VIMU_SHARED_DATA", os.path.join(source, "..", "shared", "data"))
    v102 = os.path.join(data, "euroc_V1_02_medium")
    tum = os.path.join(data, "tum_rgbd_fr1_xyz", "groundtruth.txt")
    with tempfile.TemporaryDirectory() as work:
        path = lambda name: os.path.join(work, name)  # noqa: E731

        # 1. The course: bounds, ordering, the classic scheme, the closed form.
        result = run([vimu, "synth", "--course", "--duration", "20", "--noise-off", "--output", path("course")])
        check(result.returncode == 0, "synth --course writes a dataset: " + result.stderr.strip()[-200:])
        result = run([vimu, "integrate", path("course")])
        check(result.returncode == 0, "integrate the course dataset: " + result.stderr.strip()[-200:])
        report = json.load(open(path("course/integration/report.json")))
        errors = {m: report["methods"][m]["final_position_error_m"] for m in ("euler", "midpoint", "rk4")}
        check(abs(report["duration_s"] - 20) < 1e-9 and report["samples"] == 4001, f"20 s at 200 Hz: {report['samples']} samples")
        check(0.8 <= errors["euler"] <= 1.25, f"course Euler final position error {errors['euler']:.4f} m is about 1 m")
        check(errors["midpoint"] <= 0.01, f"course midpoint {errors['midpoint'] * 1e3:.3f} mm <= 1 cm")
        check(errors["rk4"] <= 0.001, f"course RK4 {errors['rk4'] * 1e3:.4f} mm <= 1 mm")
        check(errors["euler"] > errors["midpoint"] > errors["rk4"], "ordering Euler > midpoint > RK4")
        imu = load_csv(path("course/mav0/imu0/data.csv"))
        gt = load_csv(path("course/mav0/state_groundtruth_estimate0/data.csv"))
        classic = classic_euler(imu, gt, 0.005)
        check(abs(classic - 1.038) < 0.015, f"the classic simulator's Euler scheme on our data: {classic:.4f} m (it reports 1.038 m)")
        homework = homework_midpoint(imu, gt, 0.005)
        check(homework < 0.01, f"the homework's midpoint scheme on our data: {homework * 1e3:.2f} mm (it reports 9.3 mm; bound 1 cm)")
        t = gt[:, 0] * 1e-9
        k = math.pi / 10
        closed = np.column_stack([15 * np.cos(k * t) + 5, 20 * np.sin(k * t) + 5, np.sin(10 * k * t) + 5])
        check(np.abs(gt[:, 1:4] - closed).max() < 1e-6, "course ground truth equals the closed form within 1 um")
        lsb = 2000 * math.pi / 180 / 2**31
        check(np.abs(np.diff(imu[:, 0]) - 5e6).max() == 0, "IMU stamps every 5 ms exactly")
        frac = np.abs(imu[:, 1:4] / lsb - np.round(imu[:, 1:4] / lsb)).max()
        check(frac < 1e-3, f"gyro values are whole 32-bit LSBs (2000 dps / 2^31), off by {frac:.2g} LSB")

        # A progress bar on a terminal only (script(1) gives the program a pty).
        tty = run(["script", "-qec", f"'{vimu}' synth --course --duration 20 --output '{path('tty')}'", "/dev/null"])
        plain = run([vimu, "synth", "--course", "--duration", "20", "--output", path("plain")])
        check("vimu synth [" in tty.stdout and "100 %" in tty.stdout and "[#" not in plain.stderr + plain.stdout,
              "progress bar drawn on a TTY, not into a pipe")

        # 2. Plots.
        result = run([vimu, "plot", "integration", path("course/integration")])
        pngs = [path(f"course/integration/{name}.png") for name in ("trajectory_xy", "trajectory_3d", "errors")]
        check(result.returncode == 0 and all(os.path.exists(p) and open(p, "rb").read(8) == b"\x89PNG\r\n\x1a\n" for p in pngs),
              "vimu plot integration writes trajectory_xy, trajectory_3d and errors PNGs " + result.stderr[-200:])
        result = run([vimu, "plot", "trajectory", path("course/integration/rk4.tum"), path("rk4.png"),
                      path("course/mav0/state_groundtruth_estimate0/data.csv")])
        check(result.returncode == 0 and open(path("rk4.png"), "rb").read(4) == b"\x89PNG", "vimu plot trajectory")
        allan_input = path("static.csv")
        subprocess.run([vimu, "synth", "--course", "--duration", "60", "--output", path("noisy_course"), "--camera-rate", "0"],
                       capture_output=True)
        # The course moves all the time: no still data, so no Allan deviation to plot; the white
        # noise comes from the differences, within 5 % of the profile's (course set 1).
        result = run([vimu, "allan", path("noisy_course/mav0/imu0/data.csv"), "--json", path("moving.json")])
        moving = json.load(open(path("moving.json")))["channels"]
        check(result.returncode == 0 and all(c["motion"]["still_s"] < 1 and not c["motion"]["full_fit"] for c in moving),
              "vimu allan on the moving course finds no still data")
        for c, truth in zip(moving, [0.015] * 3 + [0.019] * 3):
            n = c["motion"]["differences"]["white_noise"]
            check(n["identified"] and abs(n["estimate"] / truth - 1) < 0.05 and n["low"] <= truth <= n["high"],
                  f"{c['name']} while moving: N {n['estimate']:.4g} [{n['low']:.4g}, {n['high']:.4g}] within 5 % of and "
                  f"covering {truth}")
        result2 = run([vimu, "plot", "allan", path("moving.json"), path("none.png")])
        check(result2.returncode != 0 and "no still data" in result2.stderr, "vimu plot allan says there is nothing to plot")
        result = run([vimu, "allan", path("noisy_course/mav0/imu0/data.csv"), "--motion", "still", "--json", path("allan.json")])
        result2 = run([vimu, "plot", "allan", path("allan.json"), path("allan.png")])
        check(result.returncode == 0 and result2.returncode == 0 and open(path("allan.png"), "rb").read(4) == b"\x89PNG",
              "vimu plot allan " + result.stderr[-200:] + result2.stderr[-200:])
        del allan_input

        # 3. Streaming: the same samples over a link as in the dataset.
        result = run([vimu, "synth", "--course", "--duration", "2", "--noise-off", "--fast", "--link", "candump-fd:" + path("s.log"),
                      "--output", path("stream")])
        decoded = run([vimu, "decode", "--format", "csv", path("s.log")]).stdout.splitlines()[1:]
        streamed = np.array([[float(v) for v in line.split(",")[4:10]] for line in decoded])
        written = load_csv(path("stream/mav0/imu0/data.csv"))[:, 1:7]
        check(result.returncode == 0 and streamed.shape == written.shape and np.abs(streamed - written).max() < 1e-9,
              f"--link streams the dataset's samples ({streamed.shape[0]} decoded)")

        # 4. Camera poses with an extrinsic: T_WC = T_WB T_BC.
        extrinsic = [0.1, -0.05, 0.02, math.cos(0.3), 0, math.sin(0.3), 0]
        result = run([vimu, "synth", "--course", "--duration", "2", "--noise-off", "--camera-rate", "10", "--camera-extrinsic",
                      ",".join(str(v) for v in extrinsic), "--output", path("cam")])
        cams = np.loadtxt(path("cam/mav0/cam0/data_tum.txt"), comments="#", ndmin=2)
        gt = load_csv(path("cam/mav0/state_groundtruth_estimate0/data.csv"))
        worst = 0.0
        for row in cams:
            body = gt[np.argmin(np.abs(gt[:, 0] * 1e-9 - row[0]))]
            q_wb = body[4:8]
            expected_p = body[1:4] + rotate(q_wb, np.array(extrinsic[:3]))
            expected_q = qmul(q_wb, np.array(extrinsic[3:]))
            got_q = np.array([row[7], row[4], row[5], row[6]])
            worst = max(worst, np.linalg.norm(expected_p - row[1:4]), np.linalg.norm(quaternion_log(qmul(expected_q * [1, -1, -1, -1], got_q))))
        check(result.returncode == 0 and len(cams) == 21 and worst < 1e-6, f"21 camera poses at 10 Hz equal T_WB T_BC (worst {worst:.2g})")

        # 5. Bad trajectories and repairs.
        write_tum(path("few.txt"), tum_rows(5))
        bad_rows = tum_rows(30)
        bad_rows[12][2] = "nan"
        write_tum(path("nan.txt"), bad_rows)
        gap_rows = tum_rows(30)[:15] + tum_rows(30, start=101.0)[15:]
        write_tum(path("gap.txt"), gap_rows)
        norm_rows = tum_rows(30)
        norm_rows[7][7] = "0.5"
        write_tum(path("norm.txt"), norm_rows)
        with open(path("garbage.txt"), "wb") as f:
            f.write(bytes(range(256)) * 8)
        cases = [("few.txt", [], "a spline needs at least 10"), ("nan.txt", [], "nan.txt:14: column 3 is nan"),
                 ("gap.txt", [], "longer than the limit 0.25 s"), ("norm.txt", [], "quaternion norm"),
                 ("garbage.txt", [], "garbage.txt:"), ("missing.txt", [], "cannot open trajectory")]
        for name, extra, words in cases:
            result = run([vimu, "synth", path(name), "--output", path("bad")] + extra)
            check(result.returncode == 1 and words in result.stderr, f"{name} refused: {result.stderr.strip()[:160]}")
        result = run([vimu, "synth", path("gap.txt"), "--max-gap", "2", "--output", path("gap_ok"), "--report-json", path("gap.json")])
        check(result.returncode == 0 and json.load(open(path("gap.json")))["gaps"] == 1, "--max-gap 2 accepts the 0.86 s gap and reports it")
        result = run([vimu, "synth", "--course", "--duration", "1", "--output", path("full"), "--report-json", "/dev/full"])
        check(result.returncode == 1 and "cannot write /dev/full" in result.stderr, "a full disk is named: " + result.stderr.strip()[-80:])
        write_tum(path("no_velocity.txt"), tum_rows(30))
        result = run([vimu, "integrate", "--imu", path("course/mav0/imu0/data.csv"), "--groundtruth", path("no_velocity.txt"),
                      "--output", path("int_bad")])
        check(result.returncode == 1 and "the initial velocity is needed" in result.stderr,
              "integrate refuses a ground truth without velocity: " + result.stderr.strip()[-120:])
        result = run([vimu, "integrate", path("nowhere")])
        check(result.returncode == 1 and "cannot open" in result.stderr, "integrate names a missing dataset: " + result.stderr.strip()[-120:])
        rows = tum_rows(40)
        rows[10], rows[11] = rows[11], rows[10]
        rows.insert(20, list(rows[20]))
        write_tum(path("repair.txt"), rows)
        result = run([vimu, "synth", path("repair.txt"), "--knot-spacing", "0.05", "--output", path("repair"),
                      "--report-json", path("repair.json")])
        repair = json.load(open(path("repair.json"))) if result.returncode == 0 else {}
        check(repair.get("out_of_order") == 1 and repair.get("duplicates_dropped") == 1 and repair.get("poses") == 40
              and "sorted by time" in result.stdout, "a swapped row is sorted in and a duplicate dropped, both reported")

        if not os.path.isdir(v102) or not os.path.exists(tum):
            print(f"SKIP real-data checks: {data} not found (set VIMU_SHARED_DATA)")
            return
        # 6. EuRoC V1_02: spline consistency over the whole 83 s.
        ground_truth = os.path.join(v102, "groundtruth_200Hz.csv")
        result = run([vimu, "synth", ground_truth, "--noise-off", "--profile", "euroc-adis16448", "--output", path("v102"),
                      "--report-json", path("v102.json")])
        check(result.returncode == 0, "synth V1_02: " + result.stderr[-200:])
        fit = json.load(open(path("v102.json")))["fit"]
        print(f"     V1_02 fit residual (knot 50 ms): position RMS {fit['position_rms_m'] * 1e3:.3f} mm, max "
              f"{fit['position_max_m'] * 1e3:.3f} mm; rotation RMS {math.degrees(fit['rotation_rms_rad']):.4f} deg, max "
              f"{math.degrees(fit['rotation_max_rad']):.4f} deg")
        check(fit["position_rms_m"] < 1e-3 and fit["rotation_rms_rad"] < math.radians(0.1), "V1_02 fit residual RMS < 1 mm, < 0.1 deg")
        result = run([vimu, "integrate", path("v102"), "--methods", "rk4"])
        rk4 = json.load(open(path("v102/integration/report.json")))
        check(rk4["duration_s"] > 83 and rk4["methods"]["rk4"]["max_position_error_m"] < 0.01,
              f"V1_02 RK4 from the spline's initial state: max {rk4['methods']['rk4']['max_position_error_m'] * 1e3:.2f} mm "
              f"over {rk4['duration_s']:.1f} s (< 1 cm)")
        # The synthesized IMU against central differences of the synthesized ground truth.
        imu = load_csv(path("v102/mav0/imu0/data.csv"))
        gt = load_csv(path("v102/mav0/state_groundtruth_estimate0/data.csv"))
        dt = 0.005
        rate_error, force_error = 0.0, 0.0
        for i in range(1, len(gt) - 1, 7):
            if i % 10 == 0:
                continue  # a knot (every 50 ms = 10 samples) between i-1 and i+1: p'' has a kink there
            q0, q1 = gt[i - 1, 4:8], gt[i + 1, 4:8]
            rate = quaternion_log(qmul(q0 * [1, -1, -1, -1], q1)) / (2 * dt)
            rate_error = max(rate_error, np.linalg.norm(rate - imu[i, 1:4]))
            accel = (gt[i + 1, 1:4] - 2 * gt[i, 1:4] + gt[i - 1, 1:4]) / dt**2
            force = rotation_matrix(gt[i, 4:8]).T @ (accel - np.array([0, 0, -9.81]))
            force_error = max(force_error, np.linalg.norm(force - imu[i, 4:7]))
        # Within one cubic segment the central second difference is exact: the force must agree to rounding.
        check(rate_error < 0.005 and force_error < 1e-4,
              f"V1_02 IMU vs differences of its ground truth: rate {rate_error:.2g} rad/s, force {force_error:.2g} m/s^2")
        # Real gyro.
        result = run([vimu, "synth", ground_truth, "--knot-spacing", "0.01", "--compare-imu", os.path.join(v102, "imu0_data_40s.csv"),
                      "--sweep-knot-spacing", "0.2", "--report-json", path("real.json")])
        real = json.load(open(path("real.json")))
        c = real["gyro_comparison"]
        diff, signal = np.array(c["difference_rms_rad_s"]), np.array(c["signal_rms_rad_s"])
        print(f"     real ADIS16448 gyro - bias vs synthesized (knot 10 ms, {c['duration_s']:.1f} s): RMS {diff.round(4)} rad/s, "
              f"signal RMS {signal.round(3)}")
        check(c["bias_subtracted"] and c["duration_s"] > 38.5 and np.all(diff < 0.05) and np.all(diff < 0.2 * signal),
              "real gyro matches the synthesized within 0.05 rad/s and 20 % of the signal on every axis")
        averaged = np.array(c["averaged_100ms_difference_rms_rad_s"])
        check(np.all(averaged < 0.005), f"below ~10 Hz (100 ms average) they agree within 5 mrad/s: {averaged.round(4)}")
        check(np.all(np.array(real["sweep"][0]["difference_rms_rad_s"]) > diff) and real["best_knot_spacing_s"] == 0.2,
              "a 0.2 s knot spacing fits the real gyro worse than 10 ms on every axis")
        # Noise on: white noise against N sqrt(rate).
        result = run([vimu, "synth", ground_truth, "--profile", "euroc-adis16448", "--seed", "3", "--output", path("noisy"),
                      "--camera-rate", "0"])
        noisy = load_csv(path("noisy/mav0/imu0/data.csv"))
        ngt = load_csv(path("noisy/mav0/state_groundtruth_estimate0/data.csv"))
        residual = noisy[:, 1:4] - imu[:, 1:4] - ngt[:, 11:14]
        expected = 1.6968e-4 * math.sqrt(200)
        measured = residual.std(axis=0)
        check(np.all(np.abs(measured / expected - 1) < 0.03),
              f"noisy gyro - ideal - true bias: std {measured.round(6)} vs N sqrt(rate) {expected:.6f}")
        yaml = open(path("noisy/mav0/imu0/sensor.yaml")).read()
        values = {line.split(":")[0]: float(line.split(":")[1].split("#")[0]) for line in yaml.splitlines()
                  if line.split(":")[0] in ("gyroscope_noise_density", "gyroscope_random_walk", "accelerometer_noise_density",
                                            "accelerometer_random_walk")}
        kalibr = {"gyroscope_noise_density": 1.6968e-4, "gyroscope_random_walk": 1.9393e-5,
                  "accelerometer_noise_density": 2.0e-3, "accelerometer_random_walk": 3.0e-3}  # EuRoC's sensor.yaml; Q32 rounding
        check(len(values) == 4 and all(abs(values[k] - v) < 2**-32 for k, v in kalibr.items()),
              "sensor.yaml carries the profile's true noise in Kalibr units")
        # TUM fr1/xyz fit residual.
        result = run([vimu, "synth", tum, "--noise-off", "--output", path("tum"), "--report-json", path("tum.json")])
        tum_report = json.load(open(path("tum.json")))
        f = tum_report["fit"]
        print(f"     TUM fr1/xyz fit residual (knot 50 ms): position RMS {f['position_rms_m'] * 1e3:.3f} mm, max "
              f"{f['position_max_m'] * 1e3:.3f} mm; rotation RMS {math.degrees(f['rotation_rms_rad']):.4f} deg, max "
              f"{math.degrees(f['rotation_max_rad']):.4f} deg; gaps {tum_report['gaps']}")
        check(result.returncode == 0 and tum_report["gaps"] == 1 and f["position_rms_m"] < 1e-3, "TUM fr1/xyz fitted, its gap reported")


if __name__ == "__main__":
    main()
    sys.exit(finish())
