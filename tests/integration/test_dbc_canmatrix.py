#!/usr/bin/env python3
"""Third-party check of the DBC: python3-canmatrix decodes vimu's classic and CAN FD frames
through `vimu dbc --profile P` and must agree with the C++ decoder (`vimu decode --format csv`)
on every signal of every sample, for every profile, and each classic TIME frame's SampleCrc
equals the spec's CRC-16 computed here. Frames come from `vimu pattern`.

Usage: test_dbc_canmatrix.py VIMU_BINARY
"""
import csv
import io
import logging
import os
import subprocess
import sys
import tempfile

logging.disable(logging.WARNING)  # canmatrix warns about formats it cannot load (ldf, xls)
import canmatrix  # noqa: E402
import canmatrix.formats  # noqa: E402
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "golden"))
from make_golden import crc16_m17  # noqa: E402  (the bitwise reference CRC)

PROFILES = ["course", "euroc-adis16448", "icm-42688-p", "bmi088"]
SAMPLES = 1500


def run(*args):
    return subprocess.run(args, check=True, capture_output=True, text=True).stdout


def close(a, b, tolerance=1e-12):
    return abs(a - b) <= tolerance * max(1.0, abs(a), abs(b))


def check_profile(vimu, profile, workdir):
    dbc_path = os.path.join(workdir, f"{profile}.dbc")
    run(vimu, "dbc", "--profile", profile, "-o", dbc_path)
    log = run(vimu, "pattern", "--profile", profile, "--count", str(SAMPLES), "--node", "5")
    log_path = os.path.join(workdir, f"{profile}.log")
    with open(log_path, "w") as f:
        f.write(log)
    cpp_rows = list(csv.DictReader(io.StringIO(run(vimu, "decode", "--format", "csv", log_path))))
    if len(cpp_rows) != SAMPLES:
        raise AssertionError(f"{profile}: vimu decoded {len(cpp_rows)} samples, expected {SAMPLES}")

    db = canmatrix.formats.loadp_flat(dbc_path)
    groups = {}  # counter sequence -> decoded signals of RATE/ACCEL/TIME
    info = {}
    sequence = -1
    raw = {}  # sequence -> [(id, bytes)] of RATE, ACCEL, TIME
    for line in log.splitlines():
        _, _, frame = line.split()
        can_id, data = frame.split("#")
        message = db.frame_by_id(canmatrix.ArbitrationId(int(can_id, 16)))
        if message is None:
            raise AssertionError(f"{profile}: DBC has no message for id {can_id}")
        decoded = {name: value.phys_value for name, value in message.decode(bytes.fromhex(data)).items()}
        if message.name.endswith("_INFO"):
            info.update(decoded)
            continue
        if message.name.endswith("_RATE"):  # each sample's frames come RATE, ACCEL, TIME
            sequence += 1
        groups.setdefault(sequence, {}).update(decoded)
        raw.setdefault(sequence, []).append((int(can_id, 16), bytes.fromhex(data)))

    expected_info = {"course": (1, 2000, 8), "euroc-adis16448": (2, 1000, 18), "icm-42688-p": (3, 2000, 16),
                     "bmi088": (4, 2000, 24)}[profile]
    got_info = (int(info["ProfileId"]), int(info["GyroRange"]), int(info["AccelRange"]))
    if got_info != expected_info:
        raise AssertionError(f"{profile}: INFO through DBC gives {got_info}, expected {expected_info}")

    checked = 0
    for index, row in enumerate(cpp_rows):
        g = groups[index]
        pairs = [
            (float(g["GyroX"]), float(row["gyro_x_rad_s"])), (float(g["GyroY"]), float(row["gyro_y_rad_s"])),
            (float(g["GyroZ"]), float(row["gyro_z_rad_s"])), (float(g["AccelX"]), float(row["accel_x_m_s2"])),
            (float(g["AccelY"]), float(row["accel_y_m_s2"])), (float(g["AccelZ"]), float(row["accel_z_m_s2"])),
            (float(g["Temperature"]), float(row["temperature_degc"])),
            (float(g["SensorTime"]), float(row["sensor_time_s"])),
        ]
        for dbc_value, cpp_value in pairs:
            if not close(dbc_value, cpp_value):
                raise AssertionError(f"{profile} sample {index}: canmatrix {dbc_value} vs vimu {cpp_value}")
            checked += 1
        status = (int(g["GyroSaturated"]) | int(g["AccelSaturated"]) << 1 | int(g["SyncInSeen"]) << 2 |
                  int(g["Fault"]) << 3)
        if status != int(row["status"]) or int(g["Counter"]) != int(row["counter"]):
            raise AssertionError(f"{profile} sample {index}: status/counter differ")
        (_, rate), (_, accel), (time_id, time) = raw[index]
        check = crc16_m17(bytes([time_id & 0xFF, time_id >> 8]) + rate[1:] + accel[1:] + time[2:])
        if int(g["SampleCrc"]) != check:
            raise AssertionError(f"{profile} sample {index}: SampleCrc {int(g['SampleCrc'])} through the DBC, "
                                 f"the spec's CRC-16 gives {check}")
        checked += 3
    # The pattern must have exercised the flags and the extremes, or the comparison is weak.
    flags = {int(r["status"]) for r in cpp_rows}
    if not {1, 2, 4, 8} <= {f & bit for f in flags for bit in (1, 2, 4, 8)}:
        raise AssertionError(f"{profile}: pattern did not exercise every status bit")
    return checked


def check_fd_profile(vimu, profile, workdir):
    """The CAN FD frames (FD_SAMPLE 0x104, FD_INFO 0x105 + 16 n) through the same DBC."""
    dbc_path = os.path.join(workdir, f"{profile}.dbc")
    run(vimu, "dbc", "--profile", profile, "-o", dbc_path)
    log = run(vimu, "pattern", "--encoding", "fd", "--profile", profile, "--count", str(SAMPLES), "--node", "3")
    log_path = os.path.join(workdir, f"{profile}.fd.log")
    with open(log_path, "w") as f:
        f.write(log)
    cpp_rows = list(csv.DictReader(io.StringIO(run(vimu, "decode", "--format", "csv", log_path))))
    if len(cpp_rows) != SAMPLES:
        raise AssertionError(f"{profile} FD: vimu decoded {len(cpp_rows)} samples, expected {SAMPLES}")
    db = canmatrix.formats.loadp_flat(dbc_path)
    samples, info = [], {}
    for line in log.splitlines():
        _, _, frame = line.split()
        can_id, data = frame.split("##")
        message = db.frame_by_id(canmatrix.ArbitrationId(int(can_id, 16)))
        if message is None:
            raise AssertionError(f"{profile} FD: DBC has no message for id {can_id} (FD frames missing from the DBC)")
        if not message.is_fd:
            raise AssertionError(f"{profile} FD: canmatrix does not see {message.name} as a CAN FD frame")
        payload = bytes.fromhex(data[1:])  # after the flags nibble
        if len(payload) != message.size:
            raise AssertionError(f"{profile} FD: {message.name} has {len(payload)} bytes, the DBC says {message.size}")
        decoded = {name: value.phys_value for name, value in message.decode(payload).items()}
        if message.name.endswith("_FD_INFO"):
            info.update(decoded)
        else:
            samples.append(decoded)
    expected_info = {"course": (1, 2000, 8), "euroc-adis16448": (2, 1000, 18), "icm-42688-p": (3, 2000, 16),
                     "bmi088": (4, 2000, 24)}[profile]
    got_info = (int(info["ProfileId"]), int(info["GyroRange"]), int(info["AccelRange"]))
    if got_info != expected_info:
        raise AssertionError(f"{profile} FD: FD_INFO through the DBC gives {got_info}, expected {expected_info}")
    if len(samples) != SAMPLES:
        raise AssertionError(f"{profile} FD: {len(samples)} FD_SAMPLE frames, expected {SAMPLES}")
    checked = 0
    for index, (g, row) in enumerate(zip(samples, cpp_rows)):
        pairs = [(g["GyroX"], "gyro_x_rad_s"), (g["GyroY"], "gyro_y_rad_s"), (g["GyroZ"], "gyro_z_rad_s"),
                 (g["AccelX"], "accel_x_m_s2"), (g["AccelY"], "accel_y_m_s2"), (g["AccelZ"], "accel_z_m_s2"),
                 (g["Temperature"], "temperature_degc"), (g["SensorTime"], "sensor_time_s")]
        for dbc_value, column in pairs:
            if not close(float(dbc_value), float(row[column]), 1e-9):
                raise AssertionError(f"{profile} FD sample {index} {column}: canmatrix {dbc_value} vs vimu {row[column]}")
            checked += 1
        status = (int(g["GyroSaturated"]) | int(g["AccelSaturated"]) << 1 | int(g["SyncInSeen"]) << 2 |
                  int(g["Fault"]) << 3)
        if status != int(row["status"]) or int(g["Counter"]) != int(row["counter"]):
            raise AssertionError(f"{profile} FD sample {index}: status/counter differ")
        checked += 2
    return checked


def main():
    vimu = sys.argv[1]
    total = 0
    with tempfile.TemporaryDirectory() as workdir:
        for profile in PROFILES:
            total += check_profile(vimu, profile, workdir)
            print(f"{profile}: canmatrix and vimu agree")
            total += check_fd_profile(vimu, profile, workdir)
            print(f"{profile} CAN FD: canmatrix and vimu agree")
    print(f"{total} values compared")


if __name__ == "__main__":
    main()
