#!/usr/bin/env python3
"""Device profile files end to end: `vimu emulate --profile-file` produces the Allan variance
of the profile's error model (against a brute-force numpy sum over the model's
autocovariance, independent of vimu's closed forms); every bad profile is refused naming the
file and key; `vimu allan --profile-out` writes a profile that emulate, calibrate and synth
accept, with no term it did not identify and every value commented; synth keeps a copy.

Usage: test_profiles.py VIMU_BINARY"""
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
import yaml
from vimu_check import check, finish

RATE = 100.0
TAU0 = 1.0 / RATE


def run(args):
    return subprocess.run(args, capture_output=True, text=True)


PROFILE = """\
vimu_profile: 1
name: test device
description: white + Gauss-Markov + sinusoid + narrow band (gyro), white through a 2-sample filter + random walk (accel)
rate_hz: 100
gyro_full_scale_dps: 2000
accel_full_scale_g: 16
gravity_m_s2: 9.81
gyro:
  output_lsb: 0
  all:
    white_noise_density: 0.002
    gauss_markov:
      - {sigma: 0.004, time_s: 2.0}
    sinusoids:
      - {amplitude: 0.003, frequency_hz: 7.0}
    oscillations:
      - {sigma: 0.003, frequency_hz: 20.0, time_s: 0.3}
accel:
  output_lsb: 0
  all:
    white_noise_density: 0.02
    output_filter_samples: 2
    bias_random_walk: 0.002
"""


def autocovariance_avar(r, m):
    """AVAR at cluster size m of a discrete stationary series with autocovariance r(k),
    by brute force: V(n) = sum_{|k|<n} (n - |k|) r(k), AVAR = (4 V(m) - V(2m)) / (2 m^2)."""
    def v(n):
        k = np.arange(1, n)
        return n * r(0) + 2 * np.sum((n - k) * r(k))
    return (4 * v(m) - v(2 * m)) / (2.0 * m * m)


def gyro_theory(m):
    white = 0.002 ** 2 / TAU0
    phi = math.exp(-TAU0 / 2.0)
    omega = 2 * math.pi * 7.0 * TAU0
    band_phi, band_omega = math.exp(-TAU0 / 0.3), 2 * math.pi * 20.0 * TAU0

    def r(k):
        k = np.abs(np.asarray(k, dtype=float))
        return (np.where(k == 0, white, 0.0) + 0.004 ** 2 * phi ** k + 0.003 ** 2 / 2 * np.cos(omega * k) +
                0.003 ** 2 * band_phi ** k * np.cos(band_omega * k))
    return autocovariance_avar(r, m)


def accel_theory(m):
    # White of variance s2 through a 2-sample moving average: r(0) = s2 / 2, r(1) = s2 / 4.
    s2 = 0.02 ** 2 / TAU0

    def r(k):
        k = np.abs(np.asarray(k, dtype=float))
        return np.where(k == 0, s2 / 2, np.where(k == 1, s2 / 4, 0.0))
    walk = 0.002 ** 2 * TAU0 * (2 * m * m + 1) / (6 * m)  # a random walk of steps K^2 tau0, summed
    return autocovariance_avar(r, m) + walk


def check_emulated_adev(vimu, work, profile):
    log = os.path.join(work, "twin.log")
    result = run([vimu, "emulate", "--profile-file", profile, "--link", "candump-fd:" + log, "--fast", "--count", "400000"])
    check(result.returncode == 0, "emulate --profile-file runs" + (f" ({result.stderr.strip()[:200]})" if result.returncode else ""))
    report = os.path.join(work, "twin.json")
    result = run([vimu, "allan", log, "--json", report])
    check(result.returncode == 0, "allan reads the emulated log")
    if result.returncode != 0:
        print(result.stderr)
        return
    channels = json.load(open(report))["channels"]
    for channel, theory in (("gyro_x", gyro_theory), ("gyro_z", gyro_theory), ("accel_x", accel_theory), ("accel_y", accel_theory)):
        c = next(x for x in channels if x["name"] == channel)
        worst_z, judged = 0.0, 0
        for tau, adev, edf in zip(c["tau_s"], c["adev"], c["edf"]):
            if edf < 30 or tau > 200:
                continue
            m = int(round(tau / TAU0))
            expected = math.sqrt(theory(m))
            # log ADEV has sd sqrt(trigamma(edf/2))/2 ~ 1/sqrt(2 edf)
            z = abs(math.log(adev / expected)) * math.sqrt(2 * edf)
            worst_z = max(worst_z, z)
            judged += 1
        check(judged > 30 and worst_z < 4.5,
              f"{channel}: emulated ADEV = brute-force model ADEV at {judged} taus (worst {worst_z:.2f} sd)")


def check_bad_profiles(vimu, work, profile):
    base = yaml.safe_load(PROFILE)
    cases = []

    def case(name, edit, expect):
        doc = yaml.safe_load(PROFILE)
        edit(doc)
        cases.append((name, yaml.safe_dump(doc), expect))
    case("unknown key", lambda d: d["gyro"]["all"].update({"white_noise": 1}), "gyro.all.white_noise: unknown key")
    case("negative density", lambda d: d["gyro"]["all"].update({"white_noise_density": -0.1}), "white_noise_density: -0.1 is negative")
    case("NaN", lambda d: d["accel"]["all"].update({"bias_random_walk": float("nan")}), "bias_random_walk: not a finite number")
    case("text value", lambda d: d["accel"]["all"].update({"bias_random_walk": "lots"}), "bias_random_walk: not a number")
    case("seven GM terms", lambda d: d["gyro"]["all"].update({"gauss_markov": [{"sigma": 0.001, "time_s": 1}] * 7}),
         "gauss_markov: 7 terms")
    case("GM time 0", lambda d: d["gyro"]["all"].update({"gauss_markov": [{"sigma": 0.001, "time_s": 0}]}), "time_s: must be positive")
    case("sinusoid above Nyquist", lambda d: d["gyro"]["all"].update({"sinusoids": [{"amplitude": 0.001, "frequency_hz": 60}]}),
         "frequency")
    case("oscillation without time", lambda d: d["gyro"]["all"].update({"oscillations": [{"sigma": 0.001, "frequency_hz": 5}]}),
         "needs sigma, frequency_hz, time_s")
    case("oscillation above Nyquist",
         lambda d: d["gyro"]["all"].update({"oscillations": [{"sigma": 0.001, "frequency_hz": 50, "time_s": 1}]}), "frequency")
    case("three oscillations",
         lambda d: d["gyro"]["all"].update({"oscillations": [{"sigma": 0.001, "frequency_hz": 5, "time_s": 1}] * 3}),
         "oscillations: 3 terms")
    case("filter 0", lambda d: d["accel"]["all"].update({"output_filter_samples": 0}), "output_filter_samples")
    case("version 2", lambda d: d.update({"vimu_profile": 2}), "vimu_profile")
    case("no version", lambda d: d.pop("vimu_profile"), "vimu_profile")
    case("rate 0", lambda d: d.update({"rate_hz": 0}), "rate_hz")
    case("too small to represent", lambda d: d["gyro"]["all"].update({"white_noise_density": 1e-13}), "white_noise_density")
    check(base["rate_hz"] == 100, "base profile parses")
    for name, text, expect in cases:
        path = os.path.join(work, "bad profile " + name.replace(" ", "_") + ".yaml")
        with open(path, "w") as f:
            f.write(text)
        for command in (["emulate", "--fast", "--count", "10", "--link", "candump:" + os.path.join(work, "x.log")],
                        ["calibrate", "--duration", "100"]):
            result = run([vimu] + command + ["--profile-file", path])
            message = result.stderr.strip()
            check(result.returncode != 0 and path in message and expect in message,
                  f"{command[0]}: {name} refused naming file and key -> {message[:140]}")
    result = run([vimu, "calibrate", "--duration", "100", "--profile", "course", "--profile-file", profile])
    check(result.returncode != 0 and "excludes" in result.stderr.lower(),
          f"--profile and --profile-file exclude each other -> {result.stderr.strip()[:100]}")


def check_profile_out(vimu, work):
    log = os.path.join(work, "twin.log")
    out = os.path.join(work, "fitted.yaml")
    result = run([vimu, "allan", log, "--profile-out", out])
    check(result.returncode == 0 and os.path.exists(out), "allan --profile-out writes a profile")
    if result.returncode != 0:
        print(result.stderr)
        return
    text = open(out).read()
    doc = yaml.safe_load(text)
    check(doc["vimu_profile"] == 1 and doc["rate_hz"] == 100, "the profile has its version and the record's rate")
    numbers, zeros, uncommented = 0, [], []
    for line in text.splitlines():
        stripped = line.split("#")[0].strip()
        if ":" not in stripped or stripped.startswith("-") and "{" not in stripped:
            continue
        key, _, value = stripped.partition(":")
        if key.strip() in ("white_noise_density", "quantization_noise", "bias_random_walk") or stripped.startswith("- {"):
            numbers += 1
            if "#" not in line:
                uncommented.append(line)
            try:
                if float(value) == 0:
                    zeros.append(line)
            except ValueError:
                pass
    check(numbers >= 6 and not zeros and not uncommented,
          f"every fitted value written is non-zero with its unit and interval ({numbers} values, zeros {zeros[:2]}, bare {uncommented[:2]})")
    gyro = doc["gyro"]
    gm_sigmas = [t["sigma"] for axis in ("x", "y", "z") for t in gyro[axis].get("gauss_markov", [])]
    check(all(0.002 < s < 0.008 for s in gm_sigmas) and len(gm_sigmas) >= 3,
          f"the gyro's Gauss-Markov term found on every axis near its 0.004 rad/s ({gm_sigmas})")
    check(all("random_walk" not in key for key in gyro["x"]), "a term the gyro does not have is not written (no random walk)")
    check_ranges(vimu, work, log, doc)
    result = run([vimu, "calibrate", "--profile-file", out, "--duration", "3000", "--json", os.path.join(work, "cal.json")])
    check(result.returncode == 0 and "profile's ADEV" in result.stdout, "calibrate --profile-file emulates the fitted profile")
    if result.returncode == 0:
        check_recovery(json.load(open(os.path.join(work, "cal.json"))))
    dataset = os.path.join(work, "odd name ds")
    result = run([vimu, "synth", "--course", "--duration", "4", "--profile-file", out, "--output", dataset])
    copy = os.path.join(dataset, "mav0", "imu0", "vimu_profile.yaml")
    check(result.returncode == 0 and os.path.exists(copy) and open(copy).read() == text,
          "synth --profile-file writes the dataset with a copy of the profile")
    if result.returncode == 0:
        sensor = open(os.path.join(dataset, "mav0", "imu0", "sensor.yaml")).read()
        check("vimu_profile.yaml" in sensor, "the dataset's sensor.yaml points at the profile")


def check_ranges(vimu, work, log, doc):
    """The twin's ranges: the smallest common ones holding 1.5 x the static record's largest
    values (gravity plus noise: 2 g; a few deg/s: 125 deg/s), not the 2000 deg/s and 16 g the
    record was emulated with; --full-scale gives the part's; bad ranges are refused."""
    check(doc["gyro_full_scale_dps"] == 125 and doc["accel_full_scale_g"] == 2,
          f"the twin's ranges come from the record: {doc['gyro_full_scale_dps']} deg/s, {doc['accel_full_scale_g']} g (want 125, 2)")
    out = os.path.join(work, "ranged.yaml")
    result = run([vimu, "allan", log, "--profile-out", out, "--full-scale", "300,18"])
    ranged = yaml.safe_load(open(out)) if result.returncode == 0 else {}
    check(ranged.get("gyro_full_scale_dps") == 300 and ranged.get("accel_full_scale_g") == 18,
          "--full-scale 300,18 gives the part's ranges")
    result = run([vimu, "allan", log, "--profile-out", out, "--full-scale", "300,1"])
    check(result.returncode != 0 and "accel_z reaches" in result.stderr and "beyond the given 1 g" in result.stderr,
          f"a range the record exceeds is refused -> {result.stderr.strip()[:140]}")
    for bad in ("300", "300,x", "0,18", "300,256", "0x12c,18", "300,18,1", "-300,18", ",18"):
        result = run([vimu, "allan", log, "--profile-out", out, "--full-scale", bad])
        check(result.returncode != 0 and "--full-scale" in result.stderr, f"--full-scale {bad!r} refused -> {result.stderr.strip()[:120]}")
    result = run([vimu, "allan", log, "--full-scale", "300,18"])
    check(result.returncode != 0 and "--profile-out" in result.stderr, f"--full-scale without --profile-out refused -> {result.stderr.strip()[:100]}")


def check_recovery(cal):
    parameters = [p for channel in cal["profile_check"] for p in channel["parameters"]]
    covered = sum(1 for p in parameters if p["covered"])
    check(len(parameters) >= 12 and covered >= 0.85 * len(parameters),
          f"the twin's fit recovers the profile's parameters within their intervals ({covered} of {len(parameters)})")
    unidentified = [p for p in parameters if not p["identified"]]
    check(all(p["estimate"] is None and p["low"] == 0 for p in unidentified),
          f"unidentified parameters have no estimate and a 0 lower bound ({len(unidentified)})")


def check_nonlinearity(vimu, work):
    """A profile's second-order nonlinearity through emulate: level and still, the accel z output
    is g + k2 g^2 (closed form), the other axes 0."""
    path = os.path.join(work, "nonlinear.yaml")
    k2, g = -3.0e-4, 9.81
    with open(path, "w") as f:
        f.write(f"vimu_profile: 1\nrate_hz: 100\ngravity_m_s2: {g}\ngyro:\n  all: {{white_noise_density: 0}}\n"
                f"accel:\n  x: {{white_noise_density: 0}}\n  y: {{white_noise_density: 0}}\n"
                f"  z: {{white_noise_density: 0, second_order_nonlinearity: {k2}}}\n")
    log = os.path.join(work, "nonlinear.log")
    result = run([vimu, "emulate", "--fast", "--count", "50", "--profile-file", path, "--link", "candump-fd:" + log])
    check(result.returncode == 0, "emulate takes a profile's second_order_nonlinearity" + (f" ({result.stderr.strip()[:200]})" if result.returncode else ""))
    decoded = run([vimu, "decode", log, "--format", "csv"])
    rows = [line.split(",") for line in decoded.stdout.splitlines()[1:]]
    accel_z = [float(r[9]) for r in rows]
    expected = g + k2 * g * g
    check(len(accel_z) == 50 and all(abs(z - expected) < 1e-6 for z in accel_z) and all(float(r[7]) == 0 for r in rows),
          f"accel z = g + k2 g^2 = {expected:.6f} m/s^2 (k2 {k2} 1/(m/s^2)): {accel_z[0] if accel_z else None}")


def main():
    vimu = sys.argv[1]
    with tempfile.TemporaryDirectory() as work:
        profile = os.path.join(work, "device profile.yaml")
        with open(profile, "w") as f:
            f.write(PROFILE)
        check_emulated_adev(vimu, work, profile)
        check_bad_profiles(vimu, work, profile)
        check_profile_out(vimu, work)
        check_nonlinearity(vimu, work)
    return finish()


if __name__ == "__main__":
    sys.exit(main())
