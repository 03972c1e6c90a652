#!/usr/bin/env python3
"""Writes the fuzzers' seed corpus (tests/fuzz/corpus/<target>/) from the golden vectors.
Run from the repository root: python3 tests/fuzz/make_seeds.py"""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def golden():
    samples, infos, current = [], [], None
    for line in open(os.path.join(HERE, "..", "golden", "golden_frames.txt")):
        parts = line.split()
        if not parts or parts[0].startswith("#"):
            continue
        if parts[0] in ("sample", "info"):
            fields = dict(p.split("=") for p in parts[2:])
            current = {"kind": parts[0], "node": int(fields["node"]), "base": int(fields["bus_base"]), "frames": {}}
            (samples if parts[0] == "sample" else infos).append(current)
        else:
            current["frames"].setdefault(parts[0], []).append(bytes.fromhex(parts[1]))
    return samples, infos


def write(target, name, data):
    folder = os.path.join(HERE, "corpus", target)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data)


def record(can_id, data, meta_flags):
    return struct.pack("<HB", can_id, (len(data) & 0x3F) | meta_flags) + data


def main():
    samples, infos = golden()
    for s in samples:
        base = s["base"] + 16 * s["node"]
        if s["base"] != 0x100:
            continue
        seq = b""
        for offset, tag in enumerate(("rate", "accel", "time")):
            seq += record(base + offset, s["frames"][tag][0], 0x00)
        write("fuzz_classic_reassembly", f"{s['frames']['rate'][0].hex()[:8]}", seq + seq)
        write("fuzz_fd_frame", f"{s['frames']['fd'][0].hex()[:8]}", record(base + 4, s["frames"]["fd"][0], 0x00))
        write("fuzz_cobs_stream", f"{s['frames']['fd'][0].hex()[:8]}", s["frames"]["serial"][0] * 2)
    for i in infos:
        base = i["base"] + 16 * i["node"]
        write("fuzz_classic_reassembly", f"info_{i['node']}",
              b"".join(record(base + 3, page, 0x00) for page in i["frames"]["info_page"]))
        write("fuzz_fd_frame", f"info_{i['node']}", record(base + 5, i["frames"]["fd"][0], 0x00))
    lines = [
        "(1700000000.123456) vcan0 100#1A11BC001DFA0F00",
        "(1700000000.123456) vcan0 144##1" + samples[1]["frames"]["fd"][0].hex().upper(),
        "(1.000001) can0 12345678#DEADBEEF",
        "123#R",
        "7FF#",
        "(1700000000.000000) vcan0 103#D700000101C80000 R",
    ]
    for n, line in enumerate(lines):
        write("fuzz_candump_line", f"line{n}", line.encode())
    # Trajectories: TUM (with a swapped and a repeated row), EuRoC state, EuRoC imu0.
    tum = ["# timestamp tx ty tz qx qy qz qw"]
    for k in range(12):
        tum.append(f"{1305031098.6659 + 0.01 * k:.4f} {0.01 * k:.4f} 0.0 1.0 0.0 0.0 {0.0499792 * (k % 3):.7f} "
                   f"{(1 - (0.0499792 * (k % 3)) ** 2) ** 0.5:.7f}")
    tum[5], tum[6] = tum[6], tum[5]
    tum.insert(8, tum[8])
    write("fuzz_trajectory_file", "tum", ("\n".join(tum) + "\n").encode())
    euroc = ["#timestamp, p, q, v, b_w, b_a"]
    for k in range(8):
        euroc.append(f"{1403715000000000000 + 5000000 * k},1,2,{k * 0.01},1,0,0,0,0.5,0,0,0.01,0.02,0.03,0.1,0.2,0.3")
    write("fuzz_trajectory_file", "euroc_state", ("\n".join(euroc) + "\n").encode())
    imu = ["#timestamp [ns],w x,w y,w z,a x,a y,a z"]
    for k in range(6):
        imu.append(f"{1403715000000000000 + 5000000 * k},0.1,-0.2,0.3,9.81,0,{k * 0.1}")
    write("fuzz_trajectory_file", "euroc_imu", ("\n".join(imu) + "\n").encode())


if __name__ == "__main__":
    main()
