#!/usr/bin/env python3
"""No hang, no silence, no raw bytes: every combination of settings finishes or is refused,
an input with nothing to decode says so and exits 1, a write that fails (a full device, a
plot) fails the command, a plot's file is the name given, and a message quoting a binary
input shows its bytes escaped. The witnesses are exit codes, files and the bytes of stderr.

Usage: test_no_silence.py VIMU"""
import json
import os
import re
import subprocess
import sys
import tempfile

from vimu_check import check, finish

WORK = tempfile.mkdtemp(prefix="vimu-no-silence-")


def run(args, timeout=60, stdout=subprocess.PIPE):
    try:
        return subprocess.run(args, stdout=stdout, stderr=subprocess.PIPE, timeout=timeout, cwd=WORK)
    except subprocess.TimeoutExpired:
        return None


def text(result):
    return result.stderr.decode(errors="replace") if result else "(timed out)"


def no_hang(vimu):
    for rate in ("1e-300", "1e-320", "1e-9"):
        out = os.path.join(WORK, f"synth {rate}")
        result = run([vimu, "synth", "--course", "--duration", "2", "--camera-rate", rate, "--output", out], timeout=20)
        said = re.search(r"(\d+) camera frames", result.stdout.decode()) if result and result.returncode == 0 else None
        frames = int(said.group(1)) if said else -1
        check(result is not None and result.returncode == 0 and frames <= 1,
              f"synth --camera-rate {rate} over 2 s finishes with at most one frame ({frames}; {text(result).strip()[-80:]})")


def empty_feeds(vimu):
    header = "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n"
    for name, content in (("empty.csv", ""), ("header.csv", header)):
        path = os.path.join(WORK, name)
        with open(path, "w") as f:
            f.write(content)
        result = run([vimu, "emulate", "--motion", "feed:" + path, "--fast", "--link", "candump:" + os.path.join(WORK, "feed.log")])
        check(result.returncode == 1 and "no samples" in text(result), f"emulate --motion feed:{name} refused -> {text(result).strip()[:90]}")


def nothing_to_decode(vimu):
    log = os.path.join(WORK, "clean.log")
    with open(log, "wb") as f:
        f.write(run([vimu, "pattern", "-n", "30"]).stdout)
    result = run([vimu, "decode", log, "--nodes", "5"])
    check(result.returncode == 1 and "no frames of the selected nodes" in text(result) and "93 frames with other ids" in text(result),
          f"decode --nodes 5 of a node-0 log says so -> {text(result).strip()[:100]}")
    result = run([vimu, "host", "--link", "candump:" + log, "--bus-base", "0x200", "--log-dir", os.path.join(WORK, "host")])
    check(result.returncode == 1 and "no samples of the selected nodes" in text(result),
          f"host --bus-base 0x200 of a 0x100 log says so -> {text(result).strip()[-100:]}")
    zeros = os.path.join(WORK, "zeros.bin")
    with open(zeros, "wb") as f:
        f.write(bytes(1 << 20))
    result = run([vimu, "decode", "--serial", zeros])
    check(result.returncode == 1 and "no serial packets" in text(result), f"decode --serial of 1 MiB of zeros says so -> {text(result).strip()[:90]}")
    empty = os.path.join(WORK, "empty.log")
    open(empty, "w").close()
    result = run([vimu, "decode", empty])
    check(result.returncode == 1 and "no CAN frames" in text(result), f"decode of an empty log says so -> {text(result).strip()[:90]}")
    result = run([vimu, "decode", log, "-q"])
    check(result.returncode == 0, "decode of a log with its nodes still exits 0")
    # A host that joins late: its summary counts the samples before the first INFO, as decode does.
    late = os.path.join(WORK, "late.log")
    run([vimu, "emulate", "--fast", "--count", "3000", "--link", "candump:" + os.path.join(WORK, "full.log")])
    lines = open(os.path.join(WORK, "full.log")).read().splitlines()
    with open(late, "w") as f:
        f.write("\n".join(l for i, l in enumerate(lines) if not (i < 3000 and l.split()[2].startswith("103#"))) + "\n")
    said = re.search(r"node 0: (\d+) samples arrived before any INFO", text(run([vimu, "decode", late, "-q"])))
    result = run([vimu, "host", "--link", "candump:" + late, "--log-dir", os.path.join(WORK, "late")])
    told = re.search(r"node 0: (\d+) more samples arrived before its first INFO frame", text(result))
    check(said is not None and told is not None and said.group(1) == told.group(1) and int(said.group(1)) > 0,
          f"host's summary counts the samples before INFO as decode does ({said and said.group(1)} / {told and told.group(1)})")
    # A replay as fast as the file reads: the status's rate is the sensor's (200 Hz), its pace apart.
    status = os.path.join(WORK, "replay.jsonl")
    run([vimu, "host", "--link", "candump:" + os.path.join(WORK, "full.log"), "--log-dir", os.path.join(WORK, "replay"), "--status", status])
    last = json.loads(open(status).read().splitlines()[-1]) if os.path.exists(status) else {}
    check(abs(last.get("rate_hz", 0) - 200) < 2 and last.get("arrival_rate_hz", 0) > 1000,
          f"a fast replay's status: rate_hz {last.get('rate_hz')} (the sensor's 200), arrival_rate_hz {last.get('arrival_rate_hz')}")


def failed_writes(vimu):
    log = os.path.join(WORK, "static.log")
    run([vimu, "emulate", "--fast", "--count", "20000", "--link", "candump-fd:" + log])
    if os.path.exists("/dev/full"):
        before = os.path.exists("/dev/full.png")
        result = run([vimu, "allan", log, "--plot", "/dev/full"])
        check(result.returncode == 1 and "cannot write /dev/full" in text(result) and os.path.exists("/dev/full.png") == before,
              f"allan --plot /dev/full fails, no /dev/full.png -> {text(result).strip()[-90:]}")
        with open("/dev/full", "w") as full:
            result = run([vimu, "busload"], stdout=full)
        check(result.returncode == 1 and "cannot write the standard output" in text(result),
              f"busload > /dev/full fails -> {text(result).strip()[:90]}")
    result = run([vimu, "allan", log, "--plot", "name", "--json", "r.json"])
    written = os.path.join(WORK, "name")
    check(result.returncode == 0 and os.path.exists(written) and open(written, "rb").read(8) == b"\x89PNG\r\n\x1a\n"
          and not os.path.exists(written + ".png"), "allan --plot name writes the PNG 'name' itself, no 'name.png'")
    not_json = os.path.join(WORK, "not.json")
    with open(not_json, "w") as f:
        f.write("not json\n")
    result = run([vimu, "plot", "allan", not_json, os.path.join(WORK, "out.png")])
    check(result.returncode == 1 and "Traceback" not in text(result) and "is not the JSON of vimu allan" in text(result),
          f"plot allan of a non-JSON file: a message, no traceback -> {text(result).strip()[:90]}")


def escaped_bytes(vimu):
    garbage = os.path.join(WORK, "garbage.bin")
    with open(garbage, "wb") as f:
        f.write(bytes(range(1, 256)) * 3 + b"\n")
    result = run([vimu, "decode", garbage])
    raw = [b for b in result.stderr if not (0x20 <= b < 0x7F or b == 0x0A)]
    check(result.returncode != 0 and not raw, f"decode of binary bytes quotes them escaped ({len(raw)} raw bytes on stderr)")


def main():
    vimu = os.path.abspath(sys.argv[1])
    try:
        no_hang(vimu)
        empty_feeds(vimu)
        nothing_to_decode(vimu)
        failed_writes(vimu)
        escaped_bytes(vimu)
    finally:
        subprocess.run(["rm", "-rf", WORK])
    return finish()


if __name__ == "__main__":
    sys.exit(main())
