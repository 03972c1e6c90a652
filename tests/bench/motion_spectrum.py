#!/usr/bin/env python3
"""Where a moving record's noise can be seen: the power spectra of V1_02's noise-free IMU
(vimu synth --noise-off, 100 Hz, 0.2 s knots: the record of test_motion.py) and of the real
ADIS16405 noise (../shared/data), per axis. Prints, at each frequency, the motion's PSD over the
noise's, and the noise's PSD over its own level at 0.5-2 Hz (where the static full fit sets N).
Both spectra are Welch estimates (Hann, 512 samples, half overlap) in numpy.
Usage: tests/bench/motion_spectrum.py build/release/tools/vimu [DATA_DIR]   (docs/allan.md)"""
import os
import subprocess
import sys
import tempfile

import numpy as np

RATE_HZ = 100.0
SEGMENT = 512
FREQUENCIES_HZ = [1, 3, 5, 7, 10, 12, 15, 20, 25, 30, 40, 49]
AXES = ["gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"]


def welch(x):
    window = np.hanning(SEGMENT)
    segments = [np.abs(np.fft.rfft((x[s:s + SEGMENT] - x[s:s + SEGMENT].mean()) * window)) ** 2
                for s in range(0, len(x) - SEGMENT + 1, SEGMENT // 2)]
    return np.mean(segments, axis=0) * 2 / (RATE_HZ * (window ** 2).sum())


def main():
    vimu = sys.argv[1]
    data = sys.argv[2] if len(sys.argv) > 2 else os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared", "data")
    gt = os.path.join(data, "euroc_V1_02_medium", "groundtruth_200Hz.csv")
    adis = os.path.join(data, "adis16405_static_unit2", "imu0.csv.gz")
    if not (os.path.exists(gt) and os.path.exists(adis)):
        print(f"skip: {gt} or {adis} is absent")
        return 0
    with tempfile.TemporaryDirectory() as work:
        subprocess.run([vimu, "synth", gt, "--noise-off", "--rate", "100", "--knot-spacing", "0.2", "--output", work,
                        "--camera-rate", "0"], check=True, capture_output=True)
        ideal = np.loadtxt(os.path.join(work, "mav0", "imu0", "data.csv"), delimiter=",", comments="#")[:, 1:7]
    noise = np.loadtxt(adis, delimiter=",", comments="#")[:, 1:7]
    frequencies = np.fft.rfftfreq(SEGMENT, 1 / RATE_HZ)
    low = (frequencies >= 0.5) & (frequencies <= 2)
    print(f"V1_02 noise-free ({len(ideal)} samples) against the ADIS16405's noise ({len(noise)} samples)")
    print("axis     " + " ".join(f"{f:>9} Hz" for f in FREQUENCIES_HZ))
    for axis, name in enumerate(AXES):
        motion, sensor_short, sensor = welch(ideal[:, axis]), welch(noise[:len(ideal), axis]), welch(noise[:, axis])
        at = [int(np.argmin(np.abs(frequencies - f))) for f in FREQUENCIES_HZ]
        print(f"{name:8} motion/noise " + " ".join(f"{motion[i] / sensor_short[i]:>9.2g}" for i in at))
        print(f"{'':8} noise/level  " + " ".join(f"{sensor[i] / sensor[low].mean():>9.2f}" for i in at))
    return 0


if __name__ == "__main__":
    sys.exit(main())
