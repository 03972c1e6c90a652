#!/usr/bin/env python3
"""Numbers read as written, on the command line and in --config alike: a leading 0 is decimal
(not octal), hex only with 0x where an option documents it (--bus-base), trailing garbage
refused in every list, the range in --help the one that is checked, too-large numbers called
too large. The frames' CAN ids and the sample counts are the independent witnesses.

Usage: test_number_words.py VIMU"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

from vimu_check import check, finish


WORK = tempfile.mkdtemp(prefix="vimu-number-words-")


def run(args):  # in a scratch folder: a host that does run writes its logs there
    return subprocess.run(args, capture_output=True, text=True, cwd=WORK)


def frame_ids(log):
    return sorted({int(line.split()[2].split("#")[0], 16) for line in open(log) if "#" in line})


def leading_zeros(vimu, work):
    log = os.path.join(work, "e.log")
    for text, hz in (("010", 10), ("09", 9), ("0200", 200)):
        result = run([vimu, "emulate", "--rate", text, "--count", "3", "--fast", "--link", "candump:" + log])
        check(result.returncode == 0 and f"at {hz} Hz" in result.stderr + result.stdout,
              f"emulate --rate {text} is {hz} Hz -> {(result.stderr + result.stdout).strip()[-90:]}")
    result = run([vimu, "emulate", "--node", "011", "--count", "2", "--fast", "--link", "candump:" + log])
    ids = frame_ids(log) if result.returncode == 0 else []
    check(ids and all(0x100 + 16 * 11 <= i < 0x100 + 16 * 12 for i in ids), f"emulate --node 011 is node 11 (ids {[hex(i) for i in ids]})")
    ten, oh_ten = run([vimu, "pattern", "-n", "10"]), run([vimu, "pattern", "-n", "010"])
    check(ten.returncode == 0 and ten.stdout == oh_ten.stdout, "pattern -n 010 writes what -n 10 writes")
    config = os.path.join(work, "rate.yaml")
    with open(config, "w") as f:
        f.write("rate: 010\ncount: 3\nfast: true\n")
    result = run([vimu, "emulate", "--config", config, "--link", "candump:" + log])
    check(result.returncode == 0 and "at 10 Hz" in result.stderr + result.stdout, "--config rate: 010 is 10 Hz, as on the command line")


def hex_and_garbage(vimu, work):
    result = run([vimu, "emulate", "--rate", "0x10", "--count", "3", "--fast", "--link", "candump:" + os.path.join(work, "h.log")])
    check(result.returncode == 2 and "'0x10' is not a whole number" in result.stderr,
          f"--rate 0x10 refused (hex is documented for --bus-base only) -> {result.stderr.strip()[:90]}")
    for rate in ("10abc", "1e1", "10 0", "--"):
        result = run([vimu, "emulate", "--rate", rate, "--count", "3", "--fast", "--link", "candump:" + os.path.join(work, "h.log")])
        check(result.returncode == 2, f"--rate {rate!r} refused -> {result.stderr.strip()[:80]}")
    result = run([vimu, "emulate", "--rate", "99999999999999999999999", "--count", "3"])
    check(result.returncode == 2 and "too large" in result.stderr, f"a 23-digit rate is too large -> {result.stderr.strip()[:90]}")
    result = run([vimu, "emulate", "--count", "5", "--fast", "--link", "candump:" + os.path.join(work, "h.log"),
                  "--inject", "drop:at=99999999999999999999"])
    check(result.returncode != 0 and "too large" in result.stderr, f"--inject at= beyond 2^64 is too large -> {result.stderr.strip()[-90:]}")


def node_lists(vimu, work):
    log = os.path.join(work, "clean.log")
    with open(log, "w") as f:
        f.write(run([vimu, "pattern", "-n", "30"]).stdout)
    for nodes in ("0x5", "3abc", "1.5", "5-3", "1,,2", "16", "-1", ""):
        for command in (["decode", log], ["dbc"], ["host", "--link", "candump:" + log, "--duration", "1"]):
            result = run([vimu] + command + ["--nodes", nodes])
            check(result.returncode == 2 and "--nodes" in result.stderr,
                  f"{command[0]} --nodes {nodes!r} refused -> {result.stderr.strip()[:90]}")
    result = run([vimu, "decode", log, "--nodes", "0,2,5-7"])
    check(result.returncode == 0 and "node 0 classic: 30 samples" in result.stderr, "decode --nodes 0,2,5-7 reads node 0")


def bus_base(vimu):
    help_text = run([vimu, "pattern", "--help"]).stdout
    stated = re.search(r"multiple of 16 from 0 to (0x[0-9a-fA-F]+)", help_text)
    check(stated is not None, "pattern --help states the bus base's range")
    if stated is None:
        return
    most = int(stated.group(1), 16)
    check(most == 0x800 - 16 * 16, f"the stated maximum {stated.group(1)} keeps 16 nodes x 16 ids in 11 bits")
    for text, accepted in ((hex(most), True), (str(most), True), (hex(most + 16), False), ("0x108", False),
                           ("0100", False), ("256abc", False), ("0x", False)):
        result = run([vimu, "pattern", "-n", "1", "--bus-base", text])
        ok = result.returncode == 0 if accepted else result.returncode == 2 and "--bus-base" in result.stderr
        check(ok, f"--bus-base {text} {'accepted' if accepted else 'refused'} -> {(result.stderr or result.stdout).strip()[:80]}")
    result = run([vimu, "pattern", "-n", "1", "--bus-base", hex(most)])
    ids = {int(line.split()[2].split("#")[0], 16) for line in result.stdout.splitlines() if "#" in line}
    check(ids and min(ids) >= most, f"--bus-base {hex(most)} puts node 0 at {sorted(hex(i) for i in ids)}")


def main():
    vimu = sys.argv[1]
    vimu = os.path.abspath(vimu)
    try:
        leading_zeros(vimu, WORK)
        hex_and_garbage(vimu, WORK)
        node_lists(vimu, WORK)
        bus_base(vimu)
    finally:
        shutil.rmtree(WORK, ignore_errors=True)
    return finish()


if __name__ == "__main__":
    sys.exit(main())
