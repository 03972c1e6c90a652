#!/usr/bin/env python3
"""`vimu decode` end to end: each encoding round-trips the pattern; bad input gets a clear
error naming the line; a torn last line is skipped and reported; garbage in a serial
stream is counted while every good packet still decodes; frames before INFO are counted.

Usage: test_decode_cli.py VIMU_BINARY
"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "golden"))
from make_golden import crc8_sae_j1850  # noqa: E402  (the bitwise reference CRC)
from vimu_check import check, finish


def run(args, stdin=None):
    return subprocess.run(args, input=stdin, capture_output=True)


def main():
    vimu = sys.argv[1]
    with tempfile.TemporaryDirectory() as work:
        def path(name):
            return os.path.join(work, name)

        # Round trip per encoding; the three must decode to the same values within classic LSB.
        csv_by_encoding = {}
        for encoding in ("classic", "fd", "serial"):
            out = path(f"pattern.{encoding}")
            check(run([vimu, "pattern", "--encoding", encoding, "-n", "500", "-o", out]).returncode == 0,
                  f"pattern --encoding {encoding} writes {out}")
            args = [vimu, "decode", "--format", "csv", "--summary-json", path(f"{encoding}.json"), out]
            if encoding == "serial":
                args.insert(2, "--serial")
            result = run(args)
            check(result.returncode == 0, f"decode {encoding} exits 0")
            rows = result.stdout.decode().strip().splitlines()[1:]
            check(len(rows) == 500, f"decode {encoding}: 500 samples (got {len(rows)})")
            summary = json.load(open(path(f"{encoding}.json")))
            link = "classic" if encoding == "classic" else "fd"
            counters = summary["nodes"]["0"][link]
            rejected = sum(v for k, v in counters["frames"].items() if k != "accepted")
            check(rejected == 0 and counters["samples_lost"] == 0, f"decode {encoding}: no frame rejected, none lost")
            csv_by_encoding[encoding] = [r.split(",") for r in rows]
        check(csv_by_encoding["fd"] == [r for r in csv_by_encoding["serial"]], "fd and serial decode identically")
        # Rounding to 16 bits costs at most half an LSB, except at +full scale, where 32767 is
        # the largest value (one LSB short of the 32-bit maximum).
        worst = 0.0
        gyro_lsb = 2000 * 3.141592653589793 / 180 / 32768
        for c, f in zip(csv_by_encoding["classic"], csv_by_encoding["fd"]):
            for i in (4, 5, 6):
                allowed = gyro_lsb if float(f[i]) >= 34.9 else 0.5 * gyro_lsb
                worst = max(worst, abs(float(c[i]) - float(f[i])) / allowed)
        check(worst <= 1 + 1e-9, f"classic within its rounding bound of fd (worst {worst:.3f} of the bound)")

        # Malformed line in the middle: error names file and line, exit 1.
        lines = open(path("pattern.classic")).read().splitlines()
        bad = lines[:10] + ["(1700000000.000000) vcan0 1G0#00"] + lines[10:]
        open(path("bad.log"), "w").write("\n".join(bad) + "\n")
        result = run([vimu, "decode", path("bad.log")])
        message = result.stderr.decode()
        check(result.returncode == 1 and "bad.log:11:" in message and "bad CAN id" in message,
              f"malformed line reported with its number: {message.strip()[:100]}")

        # Torn last line (no newline): skipped with a message, exit 0.
        torn = "\n".join(lines) + "\n" + lines[5][:20]
        open(path("torn.log"), "w").write(torn)
        result = run([vimu, "decode", "-q", "--summary-json", path("torn.json"), path("torn.log")])
        check(result.returncode == 0 and "torn last line" in result.stderr.decode(), "torn last line skipped")
        check(json.load(open(path("torn.json")))["torn_lines"] == 1, "torn line counted in summary")

        # Missing file: clear error.
        result = run([vimu, "decode", path("does-not-exist.log")])
        check(result.returncode == 1 and "cannot open" in result.stderr.decode(), "missing file is a clear error")

        # Unknown profile: usage error naming it.
        result = run([vimu, "decode", "--profile", "nope", path("torn.log")])
        check(result.returncode == 2 and "unknown profile 'nope'" in result.stderr.decode(), "unknown profile refused")

        # Serial stream with garbage spliced between packets: all good packets survive.
        stream = open(path("pattern.serial"), "rb").read()
        packets = stream.split(b"\x00")[:-1]
        garbage = bytes([0x07, 0x42, 0x99, 0x13]) + bytes(range(1, 200))  # malformed, then oversize
        spliced = b"".join(p + b"\x00" + (garbage + b"\x00" if i % 50 == 3 else b"") for i, p in enumerate(packets))
        open(path("garbage.bin"), "wb").write(spliced)
        result = run([vimu, "decode", "--serial", "-q", "--summary-json", path("garbage.json"), path("garbage.bin")])
        summary = json.load(open(path("garbage.json")))
        fd = summary["nodes"]["0"]["fd"]
        inserted = sum(1 for i in range(len(packets)) if i % 50 == 3)
        check(fd["samples_complete"] == 500, f"garbage: all 500 samples decoded (got {fd['samples_complete']})")
        check(summary["serial"]["bytes_discarded"] == inserted * len(garbage),
              f"garbage: discarded bytes {summary['serial']['bytes_discarded']} == inserted {inserted * len(garbage)}")

        # Samples before INFO without --profile: counted, not decoded.
        no_info = [l for l in lines if " 103#" not in l]
        open(path("noinfo.log"), "w").write("\n".join(no_info) + "\n")
        result = run([vimu, "decode", "-q", "--summary-json", path("noinfo.json"), path("noinfo.log")])
        s = json.load(open(path("noinfo.json")))["nodes"]["0"]
        check(s["samples_without_scale"] == 500 and "pass --profile" in result.stderr.decode(),
              "samples without INFO are counted and the user told")
        result = run([vimu, "decode", "--profile", "course", "--format", "csv", path("noinfo.log")])
        check(len(result.stdout.decode().strip().splitlines()) == 501, "--profile decodes them")

        # Bare hex frames on stdin: one sample's RATE, ACCEL and TIME.
        first = [i for i, l in enumerate(lines) if " 100#" in l][0]
        bare = "".join(l.split()[2] + "\n" for l in lines[first:first + 3])
        result = run([vimu, "decode", "--profile", "course", "--summary-json", path("bare.json")], stdin=bare.encode())
        check(result.returncode == 0 and json.load(open(path("bare.json")))["nodes"]["0"]["classic"]["frames"][
            "accepted"] == 3, "bare ID#DATA frames from stdin accepted")
        # One RATE frame alone: counted, but no sample: said, exit 1.
        result = run([vimu, "decode", "--profile", "course", "--summary-json", path("bare1.json")],
                     stdin=(lines[first].split()[2] + "\n").encode())
        check(result.returncode == 1 and b"no sample decoded" in result.stderr and
              json.load(open(path("bare1.json")))["nodes"]["0"]["classic"]["frames"]["accepted"] == 1,
              "a lone RATE frame: counted, no sample, exit 1: " + result.stderr.decode().strip().splitlines()[-1])
        # A version-1 classic log (TIME with CRC-8 and counter, no sample check): named, exit 1.
        v1 = []
        for line in lines:
            stamp, iface, frame = line.split()
            can_id, data = frame.split("#")
            b = bytearray.fromhex(data)
            kind = int(can_id, 16) & 0xF
            if kind == 0:
                counter = b[1]
            if kind == 2:
                b[1] = counter
            if kind == 3 and b[2] == 0:
                b[3] = 1
            if kind in (2, 3):
                b[0] = crc8_sae_j1850(bytes([int(can_id, 16) & 0xFF, int(can_id, 16) >> 8]) + bytes(b[1:]))
            v1.append(f"{stamp} {iface} {can_id}#{b.hex().upper()}\n")
        open(path("v1.log"), "w").write("".join(v1))
        result = run([vimu, "decode", "-q", path("v1.log")])
        check(result.returncode == 1 and b"protocol version 1; this vimu reads version 2" in result.stderr,
              "a protocol-1 log: " + result.stderr.decode().strip().splitlines()[-2][:120])

    sys.exit(finish())


if __name__ == "__main__":
    main()
