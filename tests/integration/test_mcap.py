#!/usr/bin/env python3
"""vimu's ROS 2 bags (MCAP) read back by independent readers. The npm packages @mcap/core
(indexed and streaming readers, chunk and summary CRCs checked) with @foxglove/wasm-zstd and
@foxglove/wasm-lz4 (compressed chunks, as Foxglove reads them), @foxglove/rosmsg and
@foxglove/rosmsg2-serialization (schemas parsed, CDR decoded) run under Debian's nodejs; a
Python walk of the records (mcap/mcap_file.py: ids from 1, chunks decompressed by
python3-zstandard and python3-lz4) and the data-section CRC with zlib. Every message must be
present, the schemas and channels as stated, the decoded fields equal to the dataset's CSV files
and PNGs (synth) or to the host's own log (vimu host --mcap); a rosbag2 directory's
metadata.yaml must describe its bag; the compressed bag is at most 1.5 x its images' PNGs.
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

PACKAGES = ["@mcap/core@2.2.2", "@foxglove/rosmsg@5.0.5", "@foxglove/rosmsg2-serialization@3.1.0", "@foxglove/wasm-zstd@1.0.1",
            "@foxglove/wasm-lz4@1.0.2"]
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "mcap"))
import mcap_file  # noqa: E402
import yaml  # noqa: E402
from vimu_check import check, finish


def install_readers(npm_dir):
    if all(os.path.isdir(os.path.join(npm_dir, "node_modules", p.rsplit("@", 1)[0])) for p in PACKAGES):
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
    check(all(c["id"] >= 1 and c["schema_id"] >= 1 for c in bag["channels"]) and all(x["id"] >= 1 for x in bag["schemas"]),
          f"{label}: channel and schema ids from 1 (@mcap/core): {sorted(c['id'] for c in bag['channels'])}")
    check(all("offered_qos_profiles" in c["metadata"] and yaml.safe_load(c["metadata"]["offered_qos_profiles"])[0]["reliability"]
              == "reliable" for c in bag["channels"]), f"{label}: every channel offers its QoS (MCAP's ros2 profile)")
    try:
        walk = mcap_file.read(path)
        counts = {walk["channels"][i]["topic"]: n for i, n in walk["counts"].items()}
        check(counts == {t: len(m) for t, m in bag["messages"].items()},
              f"{label}: the Python walk ({walk['compressions']} chunks) counts the same messages per topic: {counts}")
    except ValueError as e:
        check(False, f"{label}: the Python walk of the records: {e}")
        return None
    return walk


def check_synth(vimu, npm_dir, work):
    root = os.path.join(work, "ds")
    bag_path = os.path.join(work, "bag.mcap")
    bag = record_and_read(npm_dir, [vimu, "synth", "--course", "--duration", "4", "--camera", "euroc", "--images", "--output", root,
                                    "--mcap", bag_path], bag_path, "synth --mcap")
    if bag is None:
        return
    topics = {"/imu0": "sensor_msgs/msg/Imu", "/ground_truth/pose": "geometry_msgs/msg/PoseStamped",
              "/cam0/image_raw": "sensor_msgs/msg/Image", "/cam1/image_raw": "sensor_msgs/msg/Image",
              "/tf_static": "tf2_msgs/msg/TFMessage"}
    walk = check_structure(bag, bag_path, topics, "synth bag")
    check(walk is not None and set(walk["compressions"]) == {"zstd"}, f"synth bag: zstd chunks by default ({walk and walk['compressions']})")
    pngs = sum(os.path.getsize(os.path.join(d, f)) for name in ("cam0", "cam1") for d in [os.path.join(root, "mav0", name, "data")]
               for f in os.listdir(d))
    check(os.path.getsize(bag_path) <= 1.5 * pngs,
          f"synth bag: {os.path.getsize(bag_path) / 1e6:.1f} MB for {pngs / 1e6:.1f} MB of PNGs (at most 1.5 x)")
    chain = yaml.safe_load(open(os.path.join(root, "camchain.yaml")))
    tf = bag["messages"]["/tf_static"]
    ok = len(tf) == 1 and len(tf[0]["transforms"]) == 2
    for t in tf[0]["transforms"] if ok else []:
        t_bc = np.linalg.inv(np.array(chain[t["child"]]["T_cam_imu"]))
        x, y, z, w = t["q"]
        r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        ok = ok and t["parent"] == "imu0" and np.allclose(r, t_bc[:3, :3], atol=1e-12) and np.allclose(t["t"], t_bc[:3, 3], atol=1e-15)
    check(ok, "/tf_static: one message, imu0 -> cam0 and cam1 equal to camchain.yaml's T_cam_imu inverted")
    imu_yaml = yaml.safe_load(open(os.path.join(root, "imu.yaml")))
    got = bag["messages"]["/imu0"]
    expect_w, expect_a = imu_yaml["gyroscope_noise_density"] ** 2 * 200, imu_yaml["accelerometer_noise_density"] ** 2 * 200
    check(all(abs(m["wc"][0] / expect_w - 1) < 1e-5 and abs(m["ac"][8] / expect_a - 1) < 1e-5 and m["wc"][1] == 0 for m in got),
          f"/imu0: covariances N^2 f from imu.yaml (gyro {expect_w:.4g}, accel {expect_a:.4g}), not 0 (known exactly)")
    imu = np.loadtxt(os.path.join(root, "mav0/imu0/data.csv"), delimiter=",", comments="#", dtype=float, ndmin=2)
    imu_ns = np.loadtxt(os.path.join(root, "mav0/imu0/data.csv"), delimiter=",", comments="#", dtype=np.int64, usecols=0)
    got = bag["messages"]["/imu0"]
    same = len(got) == len(imu) and all(stamp(m) == t and int(m["log_time"]) == t for m, t in zip(got, imu_ns))
    worst = max((np.abs(np.array(m["w"] + m["a"]) - row[1:7]).max() / max(np.abs(row[1:7]).max(), 1) for m, row in zip(got, imu)), default=1)
    check(same and worst < 1e-11 and all(m["frame_id"] == "imu0" and m["oc0"] == -1 for m in got),  # noqa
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


def rosbag2_faults(directory, walk):
    """What is wrong with a rosbag2 directory's metadata.yaml against its bag (empty: nothing)."""
    path = os.path.join(directory, "metadata.yaml")
    if not os.path.isfile(path):
        return ["no metadata.yaml (rosbag2 cannot open the directory)"]
    info = yaml.safe_load(open(path))["rosbag2_bagfile_information"]
    name = os.path.basename(os.path.normpath(directory)) + "_0.mcap"
    faults = []
    expect = {"version": 9, "storage_identifier": "mcap", "relative_file_paths": [name], "message_count": sum(walk["counts"].values()),
              "duration": {"nanoseconds": walk["last"] - walk["first"]}, "starting_time": {"nanoseconds_since_epoch": walk["first"]}}
    faults += [f"{key}: {info.get(key)!r}, the bag's {value!r}" for key, value in expect.items() if info.get(key) != value]
    topics = {t["topic_metadata"]["name"]: (t["topic_metadata"]["type"], t["message_count"]) for t in info["topics_with_message_count"]}
    bag_topics = {c["topic"]: (walk["schemas"][c["schema"]], walk["counts"].get(i, 0)) for i, c in walk["channels"].items()}
    if topics != bag_topics:
        faults.append(f"topics {topics} against the bag's {bag_topics}")
    if not all(t["topic_metadata"]["serialization_format"] == "cdr" and t["topic_metadata"]["offered_qos_profiles"][0]["reliability"] == "reliable"
               for t in info["topics_with_message_count"]):
        faults.append("a topic without cdr or its QoS")
    files = info.get("files", [{}])
    if files[0].get("path") != name or files[0].get("message_count") != expect["message_count"]:
        faults.append(f"files: {files}")
    return faults


def check_rosbag2(vimu, npm_dir, work):
    """--rosbag2 DIR: a bag directory rosbag2 opens (metadata.yaml of its current version 9)."""
    directory = os.path.join(work, "bag dir")  # a space in the name
    r = subprocess.run([vimu, "synth", "--course", "--duration", "3", "--camera", "euroc", "--images", "--output",
                        os.path.join(work, "ds2"), "--rosbag2", directory, "--mcap-compression", "lz4"], capture_output=True, text=True)
    check(r.returncode == 0, f"synth --rosbag2 --mcap-compression lz4: {r.stderr.strip()[-300:]}")
    if r.returncode != 0:
        return
    path = os.path.join(directory, "bag dir_0.mcap")
    check(sorted(os.listdir(directory)) == ["bag dir_0.mcap", "metadata.yaml"], f"the bag directory holds {sorted(os.listdir(directory))}")
    bag = read_bag(npm_dir, path)
    if bag is None:
        return
    walk = check_structure(bag, path, {"/imu0": "sensor_msgs/msg/Imu", "/ground_truth/pose": "geometry_msgs/msg/PoseStamped",
                                       "/cam0/image_raw": "sensor_msgs/msg/Image", "/cam1/image_raw": "sensor_msgs/msg/Image",
                                       "/tf_static": "tf2_msgs/msg/TFMessage"}, "rosbag2 lz4 bag")
    if walk is None:
        return
    check(set(walk["compressions"]) == {"lz4"}, f"rosbag2 bag: lz4 chunks ({walk['compressions']})")
    faults = rosbag2_faults(directory, walk)
    check(not faults, f"metadata.yaml describes the bag (version 9, topics, counts, start, duration, files): {faults}")
    # The checks can fail: a directory without metadata.yaml, a channel numbered 0.
    bare = os.path.join(work, "bare")
    os.makedirs(bare)
    check(rosbag2_faults(bare, walk) == ["no metadata.yaml (rosbag2 cannot open the directory)"], "a bag directory without metadata.yaml is refused")
    raw = bytearray(open(path, "rb").read())
    at = 8
    while True:  # the first channel record: its id set to 0
        opcode, length = struct.unpack_from("<BQ", raw, at)
        if opcode == 0x04:
            struct.pack_into("<H", raw, at + 9, 0)
            break
        at += 9 + length
    zero = os.path.join(work, "zero.mcap")
    open(zero, "wb").write(raw)
    try:
        mcap_file.read(zero)
        check(False, "a bag with channel id 0 is refused by the Python walk")
    except ValueError as e:
        check("id 0" in str(e), f"a bag with channel id 0 is refused: {e}")
    r = subprocess.run([vimu, "synth", "--course", "--duration", "1", "--output", os.path.join(work, "ds3"), "--rosbag2", directory],
                       capture_output=True, text=True)
    check(r.returncode == 1 and "exists" in r.stderr and os.path.getsize(path) > 0,
          f"--rosbag2 into an existing bag directory is refused, the bag kept: {r.stderr.strip()[-160:]!r}")
    r = subprocess.run([vimu, "synth", "--course", "--duration", "1", "--output", os.path.join(work, "ds4"), "--rosbag2",
                        os.path.join(work, "new"), "--mcap", os.path.join(work, "x.mcap")], capture_output=True, text=True)
    check(r.returncode == 1 and "not both" in r.stderr, f"--mcap with --rosbag2 is refused: {r.stderr.strip()[-160:]!r}")


def main():
    vimu, npm_dir = sys.argv[1], sys.argv[2]
    if not install_readers(npm_dir):
        return 1
    with tempfile.TemporaryDirectory() as work:
        check_synth(vimu, npm_dir, work)
        check_rosbag2(vimu, npm_dir, work)
        check_host(vimu, npm_dir, work)
        check_full_disk(vimu, work)
    return finish()


if __name__ == "__main__":
    sys.exit(main())
