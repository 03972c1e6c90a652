#!/usr/bin/env python3
"""Issue 17: vimu's ROS 2 bags (MCAP) read back by independent readers. The npm packages
@mcap/core (indexed and streaming readers, chunk and summary CRCs checked), @foxglove/rosmsg
and @foxglove/rosmsg2-serialization (schemas parsed, CDR decoded) run under Debian's nodejs;
the data-section CRC is checked here with Python's zlib. Every message must be present, the
schemas and channels as stated, and the decoded fields equal to the dataset's CSV files and
PNGs (synth) or to the host's own log (vimu host --mcap).
Usage: test_mcap.py VIMU NPM_DIR
"""
import hashlib
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

import cv2
import numpy as np

PACKAGES = ["@mcap/core@2.2.2", "@foxglove/rosmsg@5.0.5", "@foxglove/rosmsg2-serialization@3.1.0"]
HERE = os.path.dirname(os.path.abspath(__file__))
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def install_readers(npm_dir):
    if os.path.isdir(os.path.join(npm_dir, "node_modules", "@mcap", "core")):
        return True
    if shutil.which("node") is None or shutil.which("npm") is None:
        print("FAIL nodejs and npm are needed (tools/install-deps.sh installs them)")
        return False
    os.makedirs(npm_dir, exist_ok=True)
    r = subprocess.run(["npm", "install", "--no-audit", "--no-fund", "--prefix", npm_dir] + PACKAGES,
                       capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        print(f"FAIL npm install {' '.join(PACKAGES)}: {r.stderr.strip()[-400:]}")
        return False
    return True


def read_bag(npm_dir, path):
    script = os.path.join(npm_dir, "read_mcap.mjs")
    shutil.copy(os.path.join(HERE, "mcap", "read_mcap.mjs"), script)  # resolves the packages from npm_dir
    r = subprocess.run(["node", script, path], capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        check(False, f"the independent reader reads {os.path.basename(path)}: {r.stderr.strip()[-400:]}")
        return None
    return json.loads(r.stdout)


def data_section_crc(path):
    """The MCAP records walked by hand: the CRC-32 of every byte before the Data End record,
    and the CRC that record holds."""
    data = open(path, "rb").read()
    at = 8
    while at < len(data):
        opcode, length = struct.unpack_from("<BQ", data, at)
        if opcode == 0x0F:
            return zlib.crc32(data[:at]), struct.unpack_from("<I", data, at + 9)[0]
        at += 9 + length
    return None, None


def record_and_read(npm_dir, args, bag_path, label):
    """Runs a vimu command that writes bag_path and reads the bag back (None when either fails)."""
    r = subprocess.run(args, capture_output=True, text=True, timeout=600)
    check(r.returncode == 0, f"{label}: {r.stderr.strip()[-300:]}")
    return read_bag(npm_dir, bag_path) if r.returncode == 0 else None


def stamp(row):
    return row["sec"] * 1_000_000_000 + row["nanosec"]


def check_structure(bag, path, topics, label):
    check(bag["header"]["profile"] == "ros2", f"{label}: profile ros2 (library {bag['header']['library']!r})")
    schemas = {s["name"]: s for s in bag["schemas"]}
    check(all(s["encoding"] == "ros2msg" for s in bag["schemas"]), f"{label}: schemas are ros2msg: {sorted(schemas)}")
    channels = {c["topic"]: c for c in bag["channels"]}
    check({t: channels.get(t, {}).get("schema") for t in topics} == topics and all(c["encoding"] == "cdr" for c in bag["channels"]),
          f"{label}: channels {sorted(channels)} with their schemas, CDR")
    total = sum(len(v) for v in bag["messages"].values())
    check(bag["statistics"]["messages"] == total and bag["statistics"]["chunks"] == bag["chunk_indexes"] == bag["records"].get("ChunkIndex"),
          f"{label}: statistics: {total} messages, {bag['statistics']['chunks']} chunks, each indexed")
    check(bag["stream_done"] and bag["records"].get("MessageIndex", 0) >= bag["statistics"]["chunks"] and bag["records"].get("Footer") == 1,
          f"{label}: the streaming reader walks to the footer: {bag['records']}")
    computed, stored = data_section_crc(path)
    check(computed is not None and computed == stored == bag["data_end_crc"], f"{label}: data section CRC {stored} (zlib: {computed})")
    check(bag["time_ordered"], f"{label}: messages in log-time order")


def check_synth(vimu, npm_dir, work):
    root = os.path.join(work, "ds")
    bag_path = os.path.join(work, "bag.mcap")
    bag = record_and_read(npm_dir, [vimu, "synth", "--course", "--duration", "4", "--camera", "euroc", "--images", "--output", root,
                                    "--mcap", bag_path], bag_path, "synth --mcap")
    if bag is None:
        return
    topics = {"/imu0": "sensor_msgs/msg/Imu", "/ground_truth/pose": "geometry_msgs/msg/PoseStamped",
              "/cam0/image_raw": "sensor_msgs/msg/Image", "/cam1/image_raw": "sensor_msgs/msg/Image"}
    check_structure(bag, bag_path, topics, "synth bag")
    imu = np.loadtxt(os.path.join(root, "mav0/imu0/data.csv"), delimiter=",", comments="#", dtype=float, ndmin=2)
    imu_ns = np.loadtxt(os.path.join(root, "mav0/imu0/data.csv"), delimiter=",", comments="#", dtype=np.int64, usecols=0)
    got = bag["messages"]["/imu0"]
    same = len(got) == len(imu) and all(stamp(m) == t and int(m["log_time"]) == t for m, t in zip(got, imu_ns))
    worst = max((np.abs(np.array(m["w"] + m["a"]) - row[1:7]).max() / max(np.abs(row[1:7]).max(), 1) for m, row in zip(got, imu)), default=1)
    check(same and worst < 1e-11 and all(m["frame_id"] == "imu0" and m["oc0"] == -1 for m in got),
          f"/imu0: {len(got)} Imu messages at the CSV's stamps, values equal to 12 digits (worst {worst:.2g}), orientation unknown")
    truth = np.loadtxt(os.path.join(root, "mav0/state_groundtruth_estimate0/data.csv"), delimiter=",", comments="#", ndmin=2)
    truth_ns = np.loadtxt(os.path.join(root, "mav0/state_groundtruth_estimate0/data.csv"), delimiter=",", comments="#",
                          dtype=np.int64, usecols=0)
    got = bag["messages"]["/ground_truth/pose"]
    worst = max((np.abs(np.array(m["p"] + [m["q"][3]] + m["q"][:3]) - row[1:8]).max() for m, row in zip(got, truth)), default=1)
    check(len(got) == len(truth) and all(stamp(m) == t for m, t in zip(got, truth_ns)) and worst < 1e-8,
          f"/ground_truth/pose: {len(got)} PoseStamped equal to the ground truth CSV (worst {worst:.2g})")
    for name in ("cam0", "cam1"):
        listed = [line.strip().split(",") for line in open(os.path.join(root, "mav0", name, "data.csv")) if not line.startswith("#")]
        got = bag["messages"][f"/{name}/image_raw"]
        ok = len(got) == len(listed) > 0
        for m, (t, f) in zip(got, listed):
            pixels = cv2.imread(os.path.join(root, "mav0", name, "data", f), cv2.IMREAD_UNCHANGED)
            ok = ok and stamp(m) == int(t) and m["width"] == 752 and m["height"] == 480 and m["encoding"] == "mono8" \
                and m["step"] == 752 and m["is_bigendian"] == 0 and m["frame_id"] == name \
                and m["sha256"] == hashlib.sha256(pixels.tobytes()).hexdigest()
        check(ok, f"/{name}/image_raw: {len(got)} mono8 Images, each the pixels of the PNG with its stamp")


def check_host(vimu, npm_dir, work):
    """Two nodes on one bus (their candump logs merged in time order): one topic pair per node."""
    logs = []
    for node in (0, 1):
        path = os.path.join(work, f"pattern{node}.log")
        subprocess.run([vimu, "pattern", "-n", "2000", "--node", str(node), "-o", path], check=True)
        logs += open(path).read().splitlines()
    log = os.path.join(work, "pattern.log")
    with open(log, "w") as f:
        f.write("\n".join(sorted(logs, key=lambda line: line.split()[0])) + "\n")  # stable: each node's order kept
    bag_path = os.path.join(work, "host.mcap")
    bag = record_and_read(npm_dir, [vimu, "host", "--link", "candump:" + log, "--quiet", "--log-dir", os.path.join(work, "host"),
                                    "--mcap", bag_path], bag_path, "vimu host --mcap")
    if bag is None:
        return
    check_structure(bag, bag_path, {"/imu0": "sensor_msgs/msg/Imu", "/imu0/pose": "geometry_msgs/msg/PoseStamped",
                                    "/imu1": "sensor_msgs/msg/Imu", "/imu1/pose": "geometry_msgs/msg/PoseStamped"}, "host bag")
    for node in (0, 1):
        csv_path = os.path.join(work, "host", f"imu{node}.csv")
        rows = np.loadtxt(csv_path, delimiter=",", comments="#", ndmin=2)
        got = bag["messages"].get(f"/imu{node}", [])
        stamps = np.loadtxt(csv_path, delimiter=",", comments="#", dtype=np.int64, usecols=0)
        worst = max((np.abs(np.array(m["w"] + m["a"]) - row[-6:]).max() for m, row in zip(got, rows)), default=1)
        check(len(got) == len(rows) == 2000 and worst < 1e-9 and all(stamp(m) == t for m, t in zip(got, stamps))
              and all(m["frame_id"] == f"imu{node}" for m in got),
              f"host bag node {node}: {len(got)} Imu messages at the host log's stamps, values equal to it (worst {worst:.2g})")
        trajectory = np.loadtxt(os.path.join(work, "host", f"trajectory{node}.tum"), comments="#", ndmin=2)
        poses = bag["messages"].get(f"/imu{node}/pose", [])
        worst = max((np.abs(np.array(m["p"] + m["q"]) - row[1:8]).max() for m, row in zip(poses, trajectory)), default=1)
        check(len(poses) == len(trajectory) > 0 and worst < 1e-6,
              f"host bag node {node}: {len(poses)} integrated poses equal to trajectory{node}.tum (worst {worst:.2g})")


def check_full_disk(vimu, work):
    """A bag on a full disk (/dev/full): the run stops with the file's name and the reason."""
    for args in (["synth", "--course", "--duration", "1", "--output", os.path.join(work, "full"), "--mcap", "/dev/full"],):
        r = subprocess.run([vimu] + args, capture_output=True, text=True, timeout=120)
        check(r.returncode > 0 and "/dev/full" in r.stderr and "No space" in r.stderr,
              f"{args[0]} --mcap /dev/full: exit {r.returncode}, {r.stderr.strip()[-160:]!r}")
    log = os.path.join(work, "pattern.log")
    r = subprocess.run([vimu, "host", "--link", "candump:" + log, "--quiet", "--log-dir", os.path.join(work, "host-full"),
                        "--mcap", "/dev/full"], capture_output=True, text=True, timeout=120)
    check(r.returncode > 0 and "/dev/full" in r.stderr, f"host --mcap /dev/full: exit {r.returncode}, {r.stderr.strip()[-160:]!r}")


def main():
    vimu, npm_dir = sys.argv[1], sys.argv[2]
    if not install_readers(npm_dir):
        return 1
    with tempfile.TemporaryDirectory() as work:
        check_synth(vimu, npm_dir, work)
        check_host(vimu, npm_dir, work)
        check_full_disk(vimu, work)
    if failures:
        print(f"{len(failures)} failed")
        return 1
    print("all passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
