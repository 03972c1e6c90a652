#!/usr/bin/env python3
"""`vimu allan` and `vimu calibrate` end to end: ADEV against an independent numpy
overlapping estimator, N recovered from synthetic white noise, every kind of bad input
refused with its line number (or repaired as documented), candump input, outputs written.

Usage: test_allan_cli.py VIMU_BINARY"""
import json
import math
import os
import random
import subprocess
import sys
import tempfile

import numpy as np
from vimu_check import check, finish


def run(args):
    return subprocess.run(args, capture_output=True, text=True)


def euroc_rows(n, rate, sigma, seed, start_ns=1_400_000_000_000_000_000):
    rng = random.Random(seed)
    period = int(1e9 / rate)
    rows = []
    for k in range(n):
        values = [rng.gauss(0, sigma) for _ in range(3)] + [9.81 * (i == 2) + rng.gauss(0, sigma) for i in range(3)]
        rows.append([start_ns + k * period] + values)
    return rows


def write_euroc(path, rows, header=True):
    with open(path, "w") as f:
        if header:
            f.write("#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
                    "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n")
        for r in rows:
            f.write(",".join([str(r[0])] + [repr(v) for v in r[1:]]) + "\n")


def numpy_oadev(y, m):
    theta = np.concatenate([[0.0], np.cumsum(y)])
    d = theta[2 * m:] - 2 * theta[m:-m] + theta[:-2 * m]
    return math.sqrt(np.mean(d * d) / (2 * m * m))


def check_any_scale(vimu, path):
    """The same series at any scale: 1e-8 +- 1e-11 against 1e9 times it (both written by
    repr), and 1e6 + noise against its noise alone: ADEV equal to 1e-9 relative (decimal
    text is read as the integers it spells)."""
    rng = np.random.default_rng(11)
    noise = rng.normal(0, 1, (20000, 6))
    # offset and bare: the same decimal noise (10 decimals) written alone and added to 1e6 in
    # decimal (Python's Decimal), so that the two texts hold exactly the same noise.
    from decimal import Decimal
    bare = [[f"{v:.10f}" for v in 1e-3 * row] for row in noise]
    offset = [[str(Decimal(1000000) + Decimal(v)) for v in row] for row in bare]
    cases = {"small": 1e-8 + 1e-11 * noise, "big": (1e-8 + 1e-11 * noise) * 1e9, "offset": offset, "bare": bare}
    adev = {}
    for name, values in cases.items():
        with open(path(name + ".csv"), "w") as f:
            for k, v in enumerate(values):
                f.write(",".join([str(1_400_000_000_000_000_000 + k * 5_000_000)] + [x if isinstance(x, str) else repr(x) for x in v]) + "\n")
        result = run([vimu, "allan", path(name + ".csv"), "--json", path(name + ".json")])
        check(result.returncode == 0, f"allan analyses the {name} series")
        if result.returncode != 0:
            return
        report = json.load(open(path(name + ".json")))
        adev[name] = [(np.array(c["tau_s"]), np.array(c["adev"])) for c in report["channels"]]
    for a, b, factor in (("small", "big", 1e-9), ("offset", "bare", 1.0)):
        worst = worst_many = 0.0
        for (tau, x), (_, y) in zip(adev[a], adev[b]):
            error = np.abs(x / (y * factor) - 1)
            worst = max(worst, error.max())
            worst_many = max(worst_many, error[tau * 200 * 100 <= 20000].max())
        check(np.all(adev[a][0][1] > 0) and worst < 1e-9 and worst_many < 1e-9,
              f"{a} vs {b}: ADEV equal to {worst:.2g} relative ({worst_many:.2g} at taus of >= 100 clusters)")
    # A first value far from the rest (a glitch): the running sums would leave int64 within a
    # few hundred samples (signed overflow in the estimator); refused naming the channel.
    rows = [[1_400_000_000_000_000_000 + k * 5_000_000] + list(1e6 + 1e-3 * noise[k] if k else np.zeros(6)) for k in range(5000)]
    write_euroc(path("glitch.csv"), rows)
    result = run([vimu, "allan", path("glitch.csv")])
    check(result.returncode == 1 and "64-bit range" in result.stderr and "gyro_x" in result.stderr,
          f"a series whose running sum leaves int64 is refused -> {result.stderr.strip()[:140]}")
    # One decimal series in several spellings (exponents, signs, leading and trailing zeros,
    # more than 18 digits): the same numbers, so exactly the same ADEV.
    spellings = [lambda d: f"{d:E}", lambda d: f"{d.scaleb(6):f}e-6", lambda d: ("+" if d >= 0 else "") + f"{d:f}",
                 lambda d: f"{d:f}" + "0000000000000", lambda d: f"{d.scaleb(-3):f}E+0003"]
    texts = {}
    for i, spell in enumerate([lambda d: f"{d:f}"] + spellings):
        with open(path(f"spelling{i}.csv"), "w") as f:
            for k, row in enumerate(bare):
                f.write(",".join([str(1_400_000_000_000_000_000 + k * 5_000_000)] + [spell(Decimal(v)) for v in row]) + "\n")
        result = run([vimu, "allan", path(f"spelling{i}.csv"), "--json", path(f"spelling{i}.json")])
        texts[i] = json.load(open(path(f"spelling{i}.json")))["channels"][0]["adev"] if result.returncode == 0 else None
    check(all(texts[i] == texts[0] for i in texts) and texts[0] is not None,
          "the same decimal values in six spellings give identical ADEV")
    rows = [[1_400_000_000_000_000_000 + k * 5_000_000] + [round(v, 2) for v in 1e-3 * noise[k]] for k in range(20000)]
    write_euroc(path("coarse.csv"), rows)
    result = run([vimu, "allan", path("coarse.csv"), "--json", path("coarse.json")])
    channels = json.load(open(path("coarse.json")))["channels"] if result.returncode == 0 else []
    check(result.returncode != 0 or all(not c["analysed"] for c in channels),
          f"a record written coarser than its noise is refused, not analysed as 0 -> {result.stderr.strip()[:120]}")


def check_unidentified_writers(vimu, path):
    """15 s of white noise: no random walk can be identified. Every writer marks the bound as a
    bound (never 0, never bare)."""
    write_euroc(path("short.csv"), euroc_rows(3000, 200.0, 0.01, 3))
    result = run([vimu, "allan", path("short.csv"), "--kalibr", path("k.yaml"), "--vins", path("v.yaml"),
                  "--openvins", path("o.yaml"), "--json", path("short.json")])
    check(result.returncode == 0, "allan on 15 s of white noise")
    if result.returncode != 0:
        return
    for name, keys in (("k.yaml", ("gyroscope_random_walk", "accelerometer_random_walk")), ("v.yaml", ("gyr_w", "acc_w")),
                       ("o.yaml", ("gyroscope_random_walk", "accelerometer_random_walk"))):
        lines = {line.strip().split(":")[0]: line for line in open(path(name)) if not line.startswith("#")}
        for key in keys:
            line = lines.get(key, "")
            value = float(line.split(":")[1].split("#")[0]) if line else 0.0
            check(line and value > 0 and "upper bound" in line and "not identified" in line,
                  f"{name}: {key} is a marked 95 % bound, not 0 -> {line.strip()[:110]}")
    vio = json.load(open(path("short.json")))["vio"]
    walk = vio["gyroscope_random_walk"]
    check(walk["identified"] is False and walk["value"] > 0 and "bound" in walk["note"], "JSON: the random walk is a marked bound")
    for c in json.load(open(path("short.json")))["channels"]:
        k = c["parameters"]["random_walk"]
        check(not k["identified"] and k["estimate"] in (None, 0) and k["high"] > 0 and "not identified" in result.stdout,
              f"{c['name']}: K has no estimate, a bound {k['high']:.3g}, and the table says not identified")
        break


def main():
    vimu = sys.argv[1]
    rate, sigma, n = 200.0, 0.02, 24000
    with tempfile.TemporaryDirectory() as work:
        path = lambda name: os.path.join(work, name)  # noqa: E731
        rows = euroc_rows(n, rate, sigma, 7)
        write_euroc(path("good.csv"), rows)
        result = run([vimu, "allan", path("good.csv"), "--json", path("good.json"), "--overlap", "0",
                      "--kalibr", path("imu.yaml"), "--vins", path("vins.yaml"), "--openvins", path("openvins.yaml"),
                      "--csv", path("csv")])
        check(result.returncode == 0, "allan on a clean EuRoC file exits 0")
        report = json.load(open(path("good.json")))
        check(len(report["channels"]) == 6 and report["samples"] == n and abs(report["rate_hz"] - rate) < 1e-6,
              "JSON has 6 channels, all samples, the rate from the timestamps")
        gyro_x = report["channels"][0]
        y = np.array([r[1] for r in rows])
        worst = 0.0
        for tau, adev in zip(gyro_x["tau_s"], gyro_x["adev"]):
            m = int(round(tau * rate))
            if m > n // 4:
                continue
            worst = max(worst, abs(adev / numpy_oadev(y, m) - 1))
        check(worst < 1e-5, f"ADEV equals an independent numpy overlapping estimator (worst rel. diff {worst:.2e})")
        expected_n = sigma / math.sqrt(rate)
        for channel in report["channels"]:
            est = channel["parameters"]["white_noise"]["estimate"]
            check(abs(est / expected_n - 1) < 0.05, f"{channel['name']}: N {est:.4g} within 5 % of {expected_n:.4g}")
        check(abs(gyro_x["discrete_white_sigma"]["estimate"] / sigma - 1) < 0.05, "discrete sigma (N sqrt(rate)) reported beside N")
        vio = report["vio"]
        check(vio["gyroscope_noise_density"]["identified"] and
              abs(vio["gyroscope_noise_density"]["value"] / expected_n - 1) < 0.05 and "model" in gyro_x and
              len(gyro_x["model"]["fit_adev"]) == len(gyro_x["adev"]),
              "the VIO values (what imu.yaml gets) and the model's curve in JSON")
        yaml_text = open(path("imu.yaml")).read()
        check("gyroscope_noise_density:" in yaml_text and "update_rate: 200" in yaml_text, "Kalibr imu.yaml written")
        check("gyr_n:" in open(path("vins.yaml")).read() and "imu0:" in open(path("openvins.yaml")).read(),
              "VINS and OpenVINS snippets written")
        csv_lines = open(path("csv/allan_gyro_x.csv")).read().splitlines()
        check(csv_lines[0] == "tau_s,adev,ci_low,ci_high,terms,edf,fit_adev" and len(csv_lines) > 20, "per-axis CSV written")

        def bad(name, mutate, expect, line=None, extra=()):
            rs = [list(r) for r in rows[:2000]]
            text = mutate(rs)
            with open(path(name), "w") as f:
                f.write(text)
            result = run([vimu, "allan", path(name)] + list(extra))
            message = result.stderr
            ok = result.returncode == 1 and expect in message and (line is None or f"{name}:{line}:" in message)
            check(ok, f"{name}: refused with '{expect}'" + (f" at line {line}" if line else "") + f" -> {message.strip()[:110]}")

        def as_text(rs):
            return "\n".join(",".join([str(r[0])] + [repr(v) for v in r[1:]]) for r in rs) + "\n"

        def non_numeric(rs):
            t = as_text(rs).splitlines()
            t[500] = t[500].replace(t[500].split(",")[3], "abc")
            return "\n".join(t) + "\n"
        bad("non_numeric.csv", non_numeric, "not a number", 501)

        def wrong_columns(rs):
            t = as_text(rs).splitlines()
            t[700] = ",".join(t[700].split(",")[:5])
            return "\n".join(t) + "\n"
        bad("columns.csv", wrong_columns, "expected 7 fields", 701)

        def duplicate(rs):
            rs[300][0] = rs[299][0]
            return as_text(rs)
        bad("duplicate.csv", duplicate, "duplicate timestamp", 301)

        def backwards(rs):
            rs[400][0] = rs[398][0]
            return as_text(rs)
        bad("backwards.csv", backwards, "goes back in time", 401)

        def gap(rs):
            for r in rs[1000:]:
                r[0] += 2_000_000_000
            return as_text(rs)
        bad("gap.csv", gap, "gap of 2.005", 1001)

        def nan(rs):
            rs[1200][2] = float("nan")
            return as_text(rs)
        bad("nan.csv", nan, "not finite", 1201)

        # --gaps split: both pieces analysed, reported as two segments.
        with open(path("gap.csv")) as f:
            pass
        result = run([vimu, "allan", path("gap.csv"), "--gaps", "split", "--json", path("split.json")])
        check(result.returncode == 0 and json.load(open(path("split.json")))["segments"] == 2 and "split here" in result.stderr,
              "--gaps split analyses the pieces and says so")

        # gzip input (recognised by its magic bytes): the same analysis as the plain file; a
        # truncated archive is an error, not a shorter series.
        import gzip
        with open(path("good.csv"), "rb") as f, gzip.open(path("good.csv.gz"), "wb") as g:
            g.write(f.read())
        result = run([vimu, "allan", path("good.csv.gz"), "--json", path("gz.json"), "--overlap", "0"])
        check(result.returncode == 0 and json.load(open(path("gz.json")))["channels"][0]["adev"] == gyro_x["adev"],
              "a gzip-compressed record gives the plain file's ADEV")
        packed = open(path("good.csv.gz"), "rb").read()
        with open(path("cut.gz"), "wb") as f:
            f.write(packed[: len(packed) // 2])
        result = run([vimu, "allan", path("cut.gz")])
        check(result.returncode == 1 and "truncated" in result.stderr, f"a truncated gzip is refused -> {result.stderr.strip()[:110]}")

        result = run([vimu, "allan", path("missing.csv")])
        check(result.returncode == 2 and "missing.csv" in result.stderr, "missing file is a clear error")
        result = run([vimu, "allan", path("good.csv"), "--terms", "NX"])
        check(result.returncode == 1 and "unknown noise term" in result.stderr, "unknown fit term refused")

        # candump logs of vimu frames: the exact wire integers are analysed.
        run([vimu, "pattern", "-n", "3000", "-o", path("pattern.log")])
        result = run([vimu, "allan", path("pattern.log"), "--json", path("candump.json")])
        check(result.returncode == 0 and len(json.load(open(path("candump.json")))["channels"]) == 6,
              "candump -L input decoded and analysed")

        # calibrate: the emulator's N comes back (10 min, fixed seed; sigma of N is about 0.3 %).
        result = run([vimu, "calibrate", "--duration", "600", "--terms", "NK", "--out-dir", path("cal")])
        check(result.returncode == 0 and os.path.exists(path("cal/imu.yaml")) and os.path.exists(path("cal/allan.png")),
              "calibrate writes yaml and plot")
        cal = json.load(open(path("cal/allan.json")))
        for channel, truth in zip(cal["channels"], [0.015] * 3 + [0.019] * 3):
            est = channel["parameters"]["white_noise"]["estimate"]
            check(abs(est / truth - 1) < 0.03, f"calibrate {channel['name']}: N {est:.4g} within 3 % of {truth}")

        # K from white noise + random walk made here with numpy (30 min, fixed seed), plain columns;
        # then the same series cut in two by --gaps split (the likelihood sums both segments).
        rng = np.random.default_rng(5)
        true_n, true_k, count = 0.02, 1e-3, 360000
        walk = np.cumsum(rng.normal(0, true_k * math.sqrt(1 / rate), count))
        series = walk + rng.normal(0, true_n * math.sqrt(rate), count)
        np.savetxt(path("walk.txt"), series, fmt="%.9f")
        result = run([vimu, "allan", path("walk.txt"), "--format", "columns", "--columns", "0", "--rate", "200", "--unit", "rad/s",
                      "--terms", "NK", "--json", path("walk.json")])
        channel = json.load(open(path("walk.json")))["channels"][0]
        k = channel["parameters"]["random_walk"]
        check(result.returncode == 0 and channel["random_walk_method"] == "block likelihood",
              "K by the block likelihood for an N, K fit")
        check(k["identified"] and k["low"] <= true_k <= k["high"] and abs(k["estimate"] / true_k - 1) < 0.4,
              f"K {k['estimate']:.4g} [{k['low']:.4g}, {k['high']:.4g}] covers {true_k}")
        check("random_walk_variance_domain" in channel and "random_walk_gls" in result.stdout,
              "the variance-domain K is reported beside it")
        stamps = np.arange(count, dtype=np.int64) * 5_000_000 + 1_000_000_000_000
        stamps[count // 2:] += 3_000_000_000
        with open(path("walk_gap.csv"), "w") as f:
            for t, v in zip(stamps, series):
                f.write(f"{t},{v:.9f},0,0,0,0,9.81\n")
        result = run([vimu, "allan", path("walk_gap.csv"), "--gaps", "split", "--terms", "NK", "--json", path("gap.json")])
        channel = json.load(open(path("gap.json")))["channels"][0]
        k = channel["parameters"]["random_walk"]
        check(result.returncode == 0 and channel["random_walk_method"] == "block likelihood" and
              k["low"] <= true_k <= k["high"], f"K over two segments {k['estimate']:.4g} covers {true_k}")

        check_any_scale(vimu, path)
        check_unidentified_writers(vimu, path)

    sys.exit(finish())


if __name__ == "__main__":
    main()
