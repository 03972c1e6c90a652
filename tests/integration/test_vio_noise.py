#!/usr/bin/env python3
"""The noise values a VIO user copies out of vimu are the fit's:
  - `vimu calibrate --profile course --duration 7200`, seeds 1-20: imu.yaml's noise densities
    within 2 % of the values the emulator was set to, its random walks within [0.5, 2] x them
    (the fitted K, not a bound that covers the bias instability's terms); --vio-walk covering
    gives the old, larger covering value instead and says so;
  - `vimu allan` writes the same four numbers into --kalibr, --vins and --openvins;
  - a real ADIS16405 record (../shared/data/adis16405_static_unit2; skipped, said, where absent):
    every VIO-file random walk inside the fitted K's 95 % interval of its largest axis (or K's
    bound where not identified), the comment naming the other bias terms.
Usage: test_vio_noise.py VIMU PROJECT_DIR
"""
import json
import multiprocessing
import os
import subprocess
import sys
import tempfile

import cv2
import yaml

from vimu_check import check, finish

SET = {"gyroscope_noise_density": 0.015, "gyroscope_random_walk": 5e-5, "accelerometer_noise_density": 0.019,
       "accelerometer_random_walk": 5e-4}  # the course profile's (docs/profiles.md)


def calibrate(job):
    vimu, work, seed, extra = job
    out = os.path.join(work, f"seed{seed}{'-'.join(extra)}")
    r = subprocess.run([vimu, "calibrate", "--profile", "course", "--duration", "7200", "--seed", str(seed), "--out-dir", out, *extra],
                       capture_output=True, text=True)
    if r.returncode != 0:
        return seed, None, r.stderr.strip()[-200:]
    return seed, yaml.safe_load(open(os.path.join(out, "imu.yaml"))), open(os.path.join(out, "imu.yaml")).read()


def check_calibrate(vimu, work):
    with multiprocessing.Pool(2) as pool:
        results = pool.map(calibrate, [(vimu, work, seed, []) for seed in range(1, 21)])
    worst_density, walks = 0.0, []
    ok = True
    for seed, imu, text in results:
        if imu is None:
            check(False, f"calibrate seed {seed}: {text}")
            ok = False
            continue
        worst_density = max(worst_density, max(abs(imu[k] / SET[k] - 1) for k in SET if "density" in k))
        walks += [imu[k] / SET[k] for k in SET if "walk" in k]
        ok = ok and "fitted K" in text
    check(ok and worst_density < 0.02,
          f"calibrate, seeds 1-20: imu.yaml's noise densities within 2 % of the set values (worst {100 * worst_density:.2f} %)")
    check(ok and min(walks) >= 0.5 and max(walks) <= 2,
          f"calibrate, seeds 1-20: random walks {min(walks):.2f}-{max(walks):.2f} x the set values (within [0.5, 2]), the fitted K")
    _, covering, text = calibrate((vimu, work, 3, ["--vio-walk", "covering"]))
    _, fitted, _ = calibrate((vimu, work, 3, []))
    check(covering is not None and covering["gyroscope_random_walk"] > 2 * fitted["gyroscope_random_walk"] and "covers" in text,
          f"--vio-walk covering: the walk covering every slow term ({covering and covering['gyroscope_random_walk']:.3g}, "
          f"fitted {fitted['gyroscope_random_walk']:.3g}), said so")


def check_writers_agree(vimu, work):
    log = os.path.join(work, "static.log")
    subprocess.run([vimu, "emulate", "--fast", "--duration", "3600", "--seed", "4", "--link", "candump-fd:" + log], capture_output=True)
    files = {k: os.path.join(work, f"{k}.yaml") for k in ("kalibr", "vins", "openvins")}
    r = subprocess.run([vimu, "allan", log, "--kalibr", files["kalibr"], "--vins", files["vins"], "--openvins", files["openvins"]],
                       capture_output=True, text=True)
    if not check(r.returncode == 0, f"allan --kalibr --vins --openvins: {r.stderr.strip()[-200:]}"):
        return
    kalibr = yaml.safe_load(open(files["kalibr"]))
    fs_vins = cv2.FileStorage(files["vins"], cv2.FILE_STORAGE_READ)
    fs_openvins = cv2.FileStorage(files["openvins"], cv2.FILE_STORAGE_READ)
    imu0 = fs_openvins.getNode("imu0")
    pairs = [("accelerometer_noise_density", "acc_n"), ("accelerometer_random_walk", "acc_w"), ("gyroscope_noise_density", "gyr_n"),
             ("gyroscope_random_walk", "gyr_w")]
    same = all(kalibr[k] == fs_vins.getNode(v).real() == imu0.getNode(k).real() for k, v in pairs)
    check(same, f"--kalibr, --vins and --openvins hold the same four values: {[kalibr[k] for k, _ in pairs]}")


def check_real_record(vimu, project, work):
    record = os.path.join(project, "..", "shared", "data", "adis16405_static_unit2", "imu0.csv.gz")
    if not os.path.isfile(record):
        print(f"skip the real record: {record} is absent (the shared real datasets are not on this machine)")
        return
    out = {k: os.path.join(work, f"unit2.{k}") for k in ("yaml", "json")}
    r = subprocess.run([vimu, "allan", record, "--kalibr", out["yaml"], "--json", out["json"]], capture_output=True, text=True)
    if not check(r.returncode == 0, f"allan unit 2: {r.stderr.strip()[-200:]}"):
        return
    imu = yaml.safe_load(open(out["yaml"]))
    text = open(out["yaml"]).read()
    report = json.load(open(out["json"]))
    axes = report["vio"]["axes"]
    for sensor, key in (("gyro", "gyroscope_random_walk"), ("accel", "accelerometer_random_walk")):
        # The axis the file's value is from (the file has 6 digits), and that axis's K in the model.
        source = [name for name, a in axes.items() if name.startswith(sensor) and abs(a["random_walk"]["value"] / imu[key] - 1) < 1e-5]
        ok, said = bool(source), "no axis has this value"
        for name in source:
            channel = next(c for c in report["channels"] if c["name"] == name)
            k = [t["parameters"]["value"] for t in channel["model"]["terms"] if t["term"] == "random_walk"]
            walk = axes[name]["random_walk"]
            if walk["identified"]:
                ok = ok and len(k) == 1 and k[0]["identified"] and k[0]["low"] <= walk["value"] <= k[0]["high"]
                said = f"{name}: fitted K {walk['value']:.4g} in [{k[0]['low']:.4g}, {k[0]['high']:.4g}]"
            else:
                ok = ok and walk["note"].startswith("95 % upper bound") and (not k or abs(k[0]["high"] / walk["value"] - 1) < 1e-9)
                said = f"{name}: a bound on K, {walk['note'][:70]}"
        check(ok, f"unit 2 {key} {imu[key]:.4g}: {said}")
    line = next(l for l in text.splitlines() if l.startswith("gyroscope_random_walk"))
    check("Gauss-Markov" in line or "bias instability" in line, f"unit 2: the random walk's comment names the other bias terms: {line[:160]}")


def main():
    vimu, project = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory() as work:
        check_calibrate(vimu, work)
        check_writers_agree(vimu, work)
        check_real_record(vimu, project, work)
    return finish()


if __name__ == "__main__":
    sys.exit(main())
