#!/usr/bin/env python3
"""Noise estimates of a moving IMU, end to end.

Moving record = a real trajectory (EuRoC V1_02 ground truth, ../shared/data) through
`vimu synth --noise-off`, plus the noise of a static record added sample by sample: the
firmware's static output (course profile), and the real ADIS16405 record. `vimu allan` with
its defaults must give N within 5 % of the same noise analysed without the motion, with an
interval covering it, and K/B identified with intervals covering the static values or
reported not identified; `--reference` with the ground truth must do the same from the
residual. A trajectory with 600 s still periods (course noise) must give N within 2 %, the
still time within 5 % and < 1 % of its moving samples called still. `vimu demo` (30 s, with
the truth as reference) must write an imu0.yaml whose densities are within 5 % of the
profile's. The real-data parts need ../shared/data; without it they are skipped, said so.

Usage: test_motion.py VIMU_BINARY PROJECT_ROOT"""
import json
import math
import os
import subprocess
import sys
import tempfile

import warnings

import numpy as np
import yaml

warnings.filterwarnings("ignore", message="Input line 1 contained no data")

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import motion_records  # noqa: E402
from vimu_check import check, finish

COURSE_N = {"gyro_x": 0.015, "gyro_y": 0.015, "gyro_z": 0.015, "accel_x": 0.019, "accel_y": 0.019, "accel_z": 0.019}


def run(args, **kw):
    return subprocess.run(args, capture_output=True, text=True, **kw)


def allan_json(vimu, path, out, *extra):
    result = run([vimu, "allan", path, "--json", out, *extra])
    if result.returncode != 0:
        print(result.stderr[-2000:])
        return None
    return json.load(open(out))


def reported_white(channel):
    """The N vimu reports for a channel (the full fit's, the residual's or the differences')."""
    return channel["white_noise_reported"]


def slow_terms(channel):
    """K and B of the reported model: (name, parameter) pairs (absent terms are not listed)."""
    if "model" not in channel:
        return []
    return [(t["term"], next(iter(t["parameters"].values()))) for t in channel["model"]["terms"]
            if t["term"] in ("random_walk", "bias_instability")]


def compare(label, moving, static, rounding_n2=None, tolerance=0.05, skip_unsure=False, truth_n=None):
    """Per axis: the moving analysis's N against the static one's (and K/B). Two estimates of
    one noise agree when they are within `tolerance` and their 95 % intervals overlap; where
    the true N is known (the firmware's), the moving interval must cover it."""
    for m, s in zip(moving["channels"], static["channels"]):
        n_m, n_s = reported_white(m), reported_white(s)
        if not n_s["identified"]:
            print(f"info {label} {m['name']}: the static analysis does not identify N (nothing to compare)")
            if truth_n is not None:
                t = truth_n[m["name"]]
                check(n_m["identified"] and abs(n_m["estimate"] / t - 1) < tolerance and n_m["low"] <= t <= n_m["high"],
                      f"{label} {m['name']}: N {n_m['estimate']} within {100 * tolerance:.0f} % of and covering the "
                      f"firmware's {t}")
            continue
        truth = n_s["estimate"]
        if rounding_n2 is not None:  # the sum is off the noise's grid: its rounding is in N
            truth = math.sqrt(truth ** 2 + rounding_n2[m["name"]])
        if skip_unsure and n_s["high"] / n_s["low"] > 1.2:
            print(f"info {label} {m['name']}: static N {truth:.4g} [{n_s['low']:.4g}, {n_s['high']:.4g}] too uncertain "
                  f"to judge; moving {n_m['estimate']}")
            continue
        scale = truth / n_s["estimate"]
        check(n_m["identified"] and abs(n_m["estimate"] / truth - 1) < tolerance and n_m["low"] <= n_s["high"] * scale
              and n_s["low"] * scale <= n_m["high"],
              f"{label} {m['name']}: N {n_m['estimate']:.4g} [{n_m['low']:.4g}, {n_m['high']:.4g}] "
              f"({m['motion']['white_source']}) within {100 * tolerance:.0f} % of the static {truth:.4g} "
              f"[{n_s['low'] * scale:.4g}, {n_s['high'] * scale:.4g}], the intervals overlapping")
        if truth_n is not None:
            t = truth_n[m["name"]]
            check(n_m["low"] <= t <= n_m["high"], f"{label} {m['name']}: the interval covers the firmware's N {t}")
        static_slow = dict(slow_terms(s))
        for name, p in slow_terms(m):
            if not p["identified"]:
                continue
            ref = static_slow.get(name)
            ok = ref is not None and ref["identified"] and p["low"] <= ref["estimate"] <= p["high"]
            check(ok, f"{label} {m['name']}: {name} {p['estimate']:.3g} [{p['low']:.3g}, {p['high']:.3g}] covers the "
                  f"static value")


def firmware_noise(vimu, work, count):
    log = os.path.join(work, "static.log")
    run([vimu, "emulate", "--fast", "--motion", "static", "--count", str(count), "--seed", "3", "--link", "candump-fd:" + log])
    result = run([vimu, "decode", log, "--format", "csv"])
    rows = [line.split(",") for line in result.stdout.splitlines()[1:]]
    return np.array([[float(x) for x in r[4:10]] for r in rows])


def moving_records(vimu, project, work):
    gt = os.path.join(project, "..", "shared", "data", "euroc_V1_02_medium", "groundtruth_200Hz.csv")
    if not os.path.exists(gt):
        print("skip moving records: ../shared/data/euroc_V1_02_medium is absent")
        return False
    ideal = os.path.join(work, "ideal200")
    run([vimu, "synth", gt, "--noise-off", "--output", ideal, "--camera-rate", "0"])
    ideal_csv = os.path.join(ideal, "mav0/imu0/data.csv")
    count = sum(1 for line in open(ideal_csv) if not line.startswith("#"))
    noise = firmware_noise(vimu, work, count)
    moving, static = os.path.join(work, "moving_fw.csv"), os.path.join(work, "static_fw.csv")
    motion_records.add_noise(ideal_csv, noise, moving, static)
    s = allan_json(vimu, static, os.path.join(work, "s.json"))
    m = allan_json(vimu, moving, os.path.join(work, "m.json"))
    check(m is not None and all(c["motion"]["white_source"] == "moving" for c in m["channels"]),
          "firmware noise + V1_02: the moving record's N comes from the differences (it hardly stands still)")
    if m is not None and s is not None:
        compare("firmware noise + V1_02, defaults", m, s, truth_n=COURSE_N)
    r = allan_json(vimu, moving, os.path.join(work, "r.json"), "--reference", gt)
    if r is not None and s is not None:
        check(all(c["motion"]["white_source"] in ("reference", "moving") and c["motion"]["mode"] == "reference"
                  for c in r["channels"]), "--reference: the full fit is of the residual")
        compare("firmware noise + V1_02, --reference", r, s, truth_n=COURSE_N)

    # The real ADIS16405 at 100 Hz; the trajectory's spline at 0.2 s knots (at 0.05 s its
    # acceleration has a kink every 5 samples that the differences see: docs/allan.md).
    adis = os.path.join(project, "..", "shared", "data", "adis16405_static_unit2", "imu0.csv.gz")
    if not os.path.exists(adis):
        print("skip the real-noise record: ../shared/data/adis16405_static_unit2 is absent")
        return True
    ideal = os.path.join(work, "ideal100")
    run([vimu, "synth", gt, "--noise-off", "--rate", "100", "--knot-spacing", "0.2", "--output", ideal, "--camera-rate", "0"])
    ideal_csv = os.path.join(ideal, "mav0/imu0/data.csv")
    count = sum(1 for line in open(ideal_csv) if not line.startswith("#"))
    real = np.loadtxt(adis, delimiter=",", comments="#", max_rows=count + 5)[:, 1:7]
    moving, static = os.path.join(work, "moving_adis.csv"), os.path.join(work, "static_adis.csv")
    motion_records.add_noise(ideal_csv, real, moving, static)
    s = allan_json(vimu, static, os.path.join(work, "sa.json"))
    m = allan_json(vimu, moving, os.path.join(work, "ma.json"))
    r = allan_json(vimu, moving, os.path.join(work, "ra.json"), "--reference", gt, "--knot-spacing", "0.2")
    if s is None or m is None or r is None:
        check(False, "vimu allan ran on the real-noise records")
        return True
    # The static record sits on the ADIS grid (rounding its own term); the sums do not.
    rounding = {c["name"]: c["lsb"] ** 2 * 0.01 / 12 if c["lsb"] else 0.0 for c in s["channels"]}
    compare("ADIS16405 noise + V1_02, --reference", r, s, rounding, skip_unsure=True)
    # Defaults: the motion hides the noise at every tau a full fit would use (docs/allan.md), and
    # the differences see a filtered sensor: N must be within 5 % or said not identified, never
    # a confident wrong number.
    for c, st in zip(m["channels"], s["channels"]):
        d = c["white_noise_reported"]
        n_s = reported_white(st)
        if d["identified"]:
            check(n_s["identified"] and abs(d["estimate"] / n_s["estimate"] - 1) < 0.05,
                  f"ADIS16405 + V1_02 defaults {c['name']}: N {d['estimate']:.4g} within 5 % of the static {n_s['estimate']}")
        else:
            check(not c["motion"]["differences"]["white_near_nyquist"],
                  f"ADIS16405 + V1_02 defaults {c['name']}: N not identified, the reason given (not white near Nyquist)")
        check(not any(p["identified"] for _, p in slow_terms(c)), f"ADIS16405 + V1_02 defaults {c['name']}: no K/B claimed")
    return True


def still_periods(vimu, project, work):
    gt = os.path.join(project, "..", "shared", "data", "euroc_V1_02_medium", "groundtruth_200Hz.csv")
    if not os.path.exists(gt):
        print("skip still periods: ../shared/data/euroc_V1_02_medium is absent")
        return False
    tum = os.path.join(work, "still.tum")
    still = motion_records.still_periods_trajectory(gt, tum, repeats=1)
    out = os.path.join(work, "still_run")
    run([vimu, "synth", tum, "--seed", "7", "--output", out, "--camera-rate", "0"])
    r = allan_json(vimu, os.path.join(out, "mav0/imu0/data.csv"), os.path.join(work, "still.json"))
    if r is None:
        check(False, "vimu allan on the still-periods record")
        return True
    known = sum(e - s for s, e in still)
    found = r["channels"][0]["motion"]["still_s"]
    check(abs(found / known - 1) < 0.05, f"still periods: {found:.1f} s found still of {known:.1f} s known")
    moving = [(still[0][1], still[1][0]), (still[1][1], r["samples"] / r["rate_hz"])]
    called = sum(max(0.0, min(b * 1e-9, e) - max(a * 1e-9, s)) for a, b in r["still_runs"]["listed"] for s, e in moving)
    total = sum(e - s for s, e in moving)
    check(called < 0.01 * total, f"still periods: {called:.2f} s of {total:.1f} s of motion called still")
    for c, truth in zip(r["channels"], [0.015] * 3 + [0.019] * 3):
        n = reported_white(c)
        check(c["motion"]["white_source"] == "still" and abs(n["estimate"] / truth - 1) < 0.02,
              f"still periods {c['name']}: N {n['estimate']:.4g} from the still runs within 2 % of {truth}")
    return True


def demo(vimu, work):
    out = os.path.join(work, "demo")
    result = run([vimu, "demo", "--out", out, "--duration", "30"], timeout=300)
    check(result.returncode == 0, "vimu demo runs " + result.stderr[-300:])
    y = yaml.safe_load(open(os.path.join(out, "host", "imu0.yaml")))
    text = open(os.path.join(out, "host", "imu0.yaml")).read()
    for key, truth in [("gyroscope_noise_density", 0.015), ("accelerometer_noise_density", 0.019)]:
        check(abs(y[key] / truth - 1) < 0.05, f"demo imu0.yaml {key} {y[key]:.4g} within 5 % of the profile's {truth}")
    for key, truth in [("gyroscope_random_walk", 5e-5), ("accelerometer_random_walk", 5e-4)]:
        line = next(line for line in text.splitlines() if line.startswith(key))
        flagged = "upper bound" in line
        check(y[key] > 0 and (flagged or truth / 3 <= y[key] <= 3 * truth),
              f"demo imu0.yaml {key} {y[key]:.3g}: {'a flagged bound' if flagged else 'within [truth/3, 3 truth]'}")
    status = [json.loads(line) for line in open(os.path.join(out, "host", "status.jsonl")) if '"node"' in line]
    last = status[-1]
    check(last["motion"]["reference"] and all(v["N"]["source"] == "reference" for v in last["noise"].values()),
          "demo status: the noise is the residual's against the truth, said so per term")


def growing_reference(vimu, work):
    """vimu host --reference on the truth file the emulator writes while it runs (read as it grows)."""
    folder = os.path.join(work, "live")
    os.makedirs(folder)
    truth = os.path.join(folder, "truth.csv")
    # 60 s: the residual's N interval is then +-2.3 % (at 20 s +-4 %, so that 5 % failed one run in a few).
    emulator = subprocess.Popen([vimu, "emulate", "--link", "pty", "--motion", "course", "--duration", "60", "--seed", "4",
                                 "--truth", truth], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    pty = emulator.stdout.readline().split()[1]
    host = run([vimu, "host", "--link", "serial:" + pty, "--exit-on-hangup", "--log-dir", os.path.join(folder, "h"),
                "--status", os.path.join(folder, "status.jsonl"), "--reference", truth, "-q"], timeout=120)
    emulator.wait(timeout=60)
    last = [json.loads(line) for line in open(os.path.join(folder, "status.jsonl")) if '"node"' in line][-1]
    m = last["motion"]
    check(host.returncode == 0 and m["reference"] and m["outside_reference"] < 0.02 * last["samples"],
          f"growing truth file: {last['samples'] - m['outside_reference']} of {last['samples']} samples analysed against it")
    for name, noise in last["noise"].items():
        truth_n = COURSE_N[name]
        n = noise["N"]
        check(n["source"] == "reference" and n["identified"] and abs(n["estimate"] / truth_n - 1) < 0.05,
              f"growing truth file {name}: N {n['estimate']} from the residual within 5 % of {truth_n}")


def main():
    vimu, project = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory() as work:
        ran = moving_records(vimu, project, work)
        ran = still_periods(vimu, project, work) or ran
        record = os.path.join(work, "record.csv")
        motion_records.write_euroc_imu(record, np.arange(1000, dtype=np.int64) * 5_000_000,
                                       np.random.default_rng(1).normal(0, 0.1, (1000, 6)))
        bad = run([vimu, "allan", record, "--reference", os.path.join(work, "nothing.tum")])
        check(bad.returncode != 0 and "nothing.tum" in bad.stderr, "a missing --reference is a clear error")
        elsewhere = os.path.join(work, "elsewhere.tum")
        with open(elsewhere, "w") as f:  # a trajectory 1000 s after the record
            for k in range(200):
                f.write(f"{1000 + k * 0.05:.3f} 0 0 0 0 0 0 1\n")
        bad = run([vimu, "allan", record, "--reference", elsewhere])
        check(bad.returncode != 0 and "reference" in bad.stderr and "time range" in bad.stderr,
              "a reference that covers no sample is a clear error: " + bad.stderr.strip()[-200:])
        demo(vimu, work)
        growing_reference(vimu, work)
    if not ran:
        print("the ../shared/data parts were skipped (absent); the demo and error checks ran")
    return finish()


if __name__ == "__main__":
    sys.exit(main())
