#!/usr/bin/env python3
"""`vimu emulate` end to end without root or CAN: a pty read by an independent Python COBS
reader (a 10^6-sample --fast burst and a 60 s real-time run at 200 Hz) must carry exactly the
frames of a candump log written with the same seed; every --inject kind is seen by a
receiver (vimu decode, or a comparison with a clean run) exactly as often as it was
injected; bad settings are refused with a clear message.

Usage: test_emulate_links.py VIMU_BINARY [--quick]"""
import hashlib
import json
import os
import subprocess
import sys
import tempfile
import termios
import time
import tty
from vimu_check import check, finish


def cobs_decode(packet):
    out = bytearray()
    i = 0
    while i < len(packet):
        code = packet[i]
        if code == 0:
            raise ValueError("zero inside a COBS packet")
        out += packet[i + 1:i + code]
        i += code
        if code < 255 and i < len(packet):
            out.append(0)
    return bytes(out)


def crc32c(data):
    crc = 0xFFFFFFFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = (crc >> 1) ^ (0x82F63B78 if crc & 1 else 0)
    return crc ^ 0xFFFFFFFF


class FrameDigest:
    """Order-sensitive digest and count of (id, data) frames."""

    def __init__(self):
        self.sha = hashlib.sha256()
        self.count = 0

    def add(self, can_id, data):
        self.sha.update(can_id.to_bytes(2, "little") + bytes([len(data)]) + data)
        self.count += 1


def read_pty(path, digest, crc_checks):
    fd = os.open(path, os.O_RDONLY | os.O_NOCTTY)
    tty.setraw(fd, termios.TCSANOW)  # TCSANOW: do not flush what is already queued
    pending = b""
    bad_crc = 0
    checked = 0
    while True:
        try:
            chunk = os.read(fd, 1 << 16)
        except OSError:
            break  # EIO: the emulator closed the master
        if not chunk:
            break
        pending += chunk
        *packets, pending = pending.split(b"\x00")
        for packet in packets:
            try:
                frame = cobs_decode(packet)
            except ValueError:
                frame = b""
            if len(frame) < 6:  # not a vimu packet (a stream shared with another reader): a FAIL, not a traceback
                bad_crc += 1
                checked += 1
                continue
            can_id, data = frame[0] | frame[1] << 8, frame[2:]
            if checked < crc_checks:  # pure-Python CRC is slow: check the first ones
                checked += 1
                expected = crc32c(frame[0:2] + data[4:])
                bad_crc += int.from_bytes(data[0:4], "little") != expected
            digest.add(can_id, data)
    os.close(fd)
    return bad_crc, checked


def log_digest(path):
    digest = FrameDigest()
    with open(path) as f:
        for line in f:
            frame = line.split()[2]
            can_id, data = frame.split("#", 1)
            if data.startswith("#"):
                data = data[2:]  # FD: flags nibble
            digest.add(int(can_id, 16), bytes.fromhex(data))
    return digest


def log_frames(path):
    """(id, data) of every frame of a candump log, in order."""
    frames = []
    with open(path) as f:
        for line in f:
            can_id, data = line.split()[2].split("#", 1)
            frames.append((int(can_id, 16), bytes.fromhex(data[2:] if data.startswith("#") else data)))
    return frames


def emulate(vimu, args):
    return subprocess.run([vimu, "emulate"] + args, capture_output=True, text=True)


def pty_run(vimu, work, name, args, crc_checks=2000):
    report = os.path.join(work, name + ".json")
    process = subprocess.Popen([vimu, "emulate", "--link", "pty", "--report-json", report] + args,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first = process.stdout.readline().split()
    digest = FrameDigest()
    bad_crc, checked = read_pty(first[1], digest, crc_checks) if first and first[0] == "pty" else (0, 0)
    process.wait(timeout=600)
    stderr = process.stderr.read()
    return process.returncode, digest, bad_crc, checked, json.load(open(report)) if os.path.exists(report) else {}, stderr


def decode_summary(vimu, log, work):
    summary = os.path.join(work, "summary.json")
    subprocess.run([vimu, "decode", "-q", "--summary-json", summary, log], capture_output=True, text=True)
    node = json.load(open(summary))["nodes"]["0"]
    return node


def decode_csv(vimu, log):
    result = subprocess.run([vimu, "decode", "--format", "csv", log], capture_output=True, text=True)
    rows = [line.split(",") for line in result.stdout.splitlines()[1:]]
    return {int(r[2]): r for r in rows}


def main():
    vimu = sys.argv[1]
    quick = "--quick" in sys.argv
    burst = 100_000 if quick else 1_000_000
    realtime_s = 5 if quick else 60
    with tempfile.TemporaryDirectory() as work:
        path = lambda name: os.path.join(work, name)  # noqa: E731

        # 1. pty, --fast burst: zero loss, exact equality with a candump log of the same seed.
        code, digest, bad_crc, checked, report, stderr = pty_run(vimu, work, "burst", ["--fast", "--count", str(burst), "--seed", "7"])
        emulate(vimu, ["--fast", "--count", str(burst), "--seed", "7", "--link", "candump-fd:" + path("burst.log")])
        reference = log_digest(path("burst.log"))
        check(code == 0 and report.get("frames_dropped") == 0 and report.get("samples") == burst,
              f"pty --fast {burst} samples: exit 0, none dropped ({stderr.strip().splitlines()[0] if stderr else ''})")
        check(digest.count == reference.count and digest.sha.digest() == reference.sha.digest(),
              f"pty frames equal the candump log's bit for bit ({digest.count} vs {reference.count} frames)")
        check(checked > 0 and bad_crc == 0, f"CRC-32C of {checked} frames recomputed independently: all good")

        # 2. pty in real time at 200 Hz: zero loss, same frames; tick lateness reported.
        count = 200 * realtime_s
        code, digest, bad_crc, _, report, stderr = pty_run(vimu, work, "realtime", ["--count", str(count), "--seed", "8"])
        emulate(vimu, ["--fast", "--count", str(count), "--seed", "8", "--link", "candump-fd:" + path("realtime.log")])
        reference = log_digest(path("realtime.log"))
        check(code == 0 and report.get("frames_dropped") == 0 and digest.sha.digest() == reference.sha.digest(),
              f"pty real time {realtime_s} s: all {digest.count} frames, equal to the log")
        late = report.get("lateness", {})
        check(late.get("ticks") == count and report.get("wall_s", 0) >= realtime_s * 0.99,
              f"real time paced: {report.get('wall_s')} s wall for {realtime_s} s of samples")
        print(f"     tick lateness over {late.get('ticks')} ticks: p50 {late.get('p50_us')} us, p99 {late.get('p99_us')} us, "
              f"p99.9 {late.get('p999_us')} us, max {late.get('max_us')} us; caught up {report.get('caught_up')}")
        with open(os.path.join(os.environ.get("VIMU_REPORT_DIR", work), "emulate_lateness.json"), "w") as f:
            json.dump(report, f)

        # vimu decode as the pty's receiver (what a user runs): every sample, nothing discarded.
        process = subprocess.Popen([vimu, "emulate", "--link", "pty", "--fast", "--count", "20000"],
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        pty_path = process.stdout.readline().split()[1]
        result = subprocess.run([vimu, "decode", "--serial", pty_path, "-q", "--summary-json", path("pty_decode.json")],
                                capture_output=True, text=True, timeout=120)
        process.wait(timeout=60)
        summary = json.load(open(path("pty_decode.json")))
        fd = summary["nodes"]["0"]["fd"]
        check(fd["samples_complete"] == 20000 and fd["samples_lost"] == 0 and summary["serial"]["bytes_discarded"] == 0,
              f"vimu decode --serial on the pty: {fd['samples_complete']} samples, {summary['serial']['bytes_discarded']} bytes discarded")

        # serial:TTY@BAUD: the slave side of a pty made here is a real tty (termios raw mode at
        # 921600 baud); Python reads the master side.
        master, slave = os.openpty()
        tty_path = os.ttyname(slave)
        process = subprocess.Popen([vimu, "emulate", "--link", f"serial:{tty_path}@921600", "--fast", "--count", "5000",
                                    "--seed", "9", "--report-json", path("tty.json")],
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        received = bytearray()
        os.set_blocking(master, False)
        deadline = time.time() + 60
        while time.time() < deadline:
            try:
                received += os.read(master, 1 << 16)
            except BlockingIOError:
                if process.poll() is not None:
                    time.sleep(0.2)
                    try:
                        received += os.read(master, 1 << 16)
                    except (BlockingIOError, OSError):
                        break
                time.sleep(0.005)
        process.wait(timeout=30)
        os.close(master)
        os.close(slave)
        digest = FrameDigest()
        for packet in bytes(received).split(b"\x00")[:-1]:
            frame = cobs_decode(packet)
            digest.add(frame[0] | frame[1] << 8, frame[2:])
        emulate(vimu, ["--fast", "--count", "5000", "--seed", "9", "--link", "candump-fd:" + path("tty_ref.log")])
        reference = log_digest(path("tty_ref.log"))
        check(process.returncode == 0 and digest.sha.digest() == reference.sha.digest(),
              f"serial:{tty_path}@921600 (a tty in raw mode): {digest.count} frames, equal to the log ({reference.count})")

        # 3. The frames do not depend on the link or the mode: classic log in real time and fast.
        emulate(vimu, ["--count", "400", "--seed", "3", "--link", "candump:" + path("rt.log")])
        emulate(vimu, ["--fast", "--count", "400", "--seed", "3", "--link", "candump:" + path("fast.log")])
        check(log_digest(path("rt.log")).sha.digest() == log_digest(path("fast.log")).sha.digest(),
              "real-time and fast runs give the same frames (only timestamps differ)")

        # 4. Fault injection: what the receiver counts equals what was injected.
        def injected(report_path, kind):
            return json.load(open(report_path))["injected"][kind]

        def run_fault(name, fault, link="candump-fd", extra=(), count=5000):
            log, report_path = path(name + ".log"), path(name + ".json")
            result = emulate(vimu, ["--fast", "--count", str(count), "--seed", "11", "--link", f"{link}:{log}",
                                    "--report-json", report_path, "--inject", fault] + list(extra))
            return log, report_path, result

        log, rep, _ = run_fault("drop", "drop:rate=0.01")
        n = injected(rep, "drop")["events"]
        fd = decode_summary(vimu, log, work)["fd"]
        check(n > 0 and fd["samples_lost"] == n, f"drop: {n} injected, receiver lost {fd['samples_lost']}")

        log, rep, _ = run_fault("corrupt", "corrupt:rate=0.01,bits=1")
        n = injected(rep, "corrupt")["events"]
        fd = decode_summary(vimu, log, work)["fd"]
        check(n > 0 and fd["frames"]["corrupted"] == n, f"corrupt (FD): {n} injected, {fd['frames']['corrupted']} corrupted")
        log, rep, _ = run_fault("corrupt_classic", "corrupt:every=97", link="candump")
        n = injected(rep, "corrupt")["events"]
        classic = decode_summary(vimu, log, work)["classic"]
        # With an 8-bit CRC a flipped frame can match another vimu id's CRC: the receiver then
        # calls it misrouted. Either way it is rejected.
        # A corrupted RATE or ACCEL leaves its TIME frame unverified (nothing to check it against).
        rejected = classic["frames"]["corrupted"] + classic["frames"]["misrouted"]
        unverified = classic["frames"]["unverified"]
        check(n > 0 and rejected == n and unverified <= n and
              classic["frames"]["accepted"] == log_digest(log).count - n - unverified,
              f"corrupt (classic): {n} injected, {rejected} rejected (corrupted or misrouted), {unverified} unverified")

        # frames=3: every frame of a struck classic sample carries its own `bits` flips; seen by
        # comparing each frame with the clean run of the same seed.
        log, rep, _ = run_fault("corrupt_all", "corrupt:every=97,frames=3,bits=2", link="candump")
        _, clean_rep, _ = run_fault("corrupt_none", "corrupt:at=999999", link="candump")
        n, struck = injected(rep, "corrupt")["events"], injected(rep, "corrupt")["samples"]
        flips = [bin(int.from_bytes(a[1], "little") ^ int.from_bytes(b[1], "little")).count("1")
                 for a, b in zip(log_frames(log), log_frames(path("corrupt_none.log"))) if a != b]
        check(struck == 5000 // 97 and n == 3 * struck and len(flips) == n and set(flips) == {2},
              f"corrupt frames=3 (classic): {struck} samples, {n} frames counted, {len(flips)} frames differ "
              f"from the clean run, bits flipped per frame {sorted(set(flips))}")

        log, rep, _ = run_fault("duplicate", "duplicate:rate=0.01")
        n = injected(rep, "duplicate")["events"]
        fd = decode_summary(vimu, log, work)["fd"]
        check(n > 0 and fd["frames"]["duplicate"] == n, f"duplicate: {n} injected, {fd['frames']['duplicate']} duplicates")

        log, rep, _ = run_fault("reorder", "reorder:every=50")
        n = injected(rep, "reorder")["events"]
        fd = decode_summary(vimu, log, work)["fd"]
        check(n > 0 and fd["frames"]["reordered"] == n, f"reorder: {n} injected, {fd['frames']['reordered']} reordered")

        log, rep, _ = run_fault("frozen", "frozen:at=1000;3000,length=5")
        s = injected(rep, "frozen")["samples"]
        fd = decode_summary(vimu, log, work)["fd"]
        check(s == 10 and fd["frames"]["stale"] == s, f"frozen: {s} samples injected, {fd['frames']['stale']} stale")

        clean = decode_csv(vimu, path("clean.log")) if emulate(
            vimu, ["--fast", "--count", "5000", "--seed", "11", "--link", "candump-fd:" + path("clean.log")]).returncode == 0 else {}
        for name, fault, column in [("stuck", "stuck:at=700,axis=gyro_y,length=40", 5),
                                    ("outlier", "outlier:rate=0.002,axis=accel_z,size=0.1", 9)]:
            log, rep, _ = run_fault(name, fault)
            s = injected(rep, name)["samples"]
            faulty = decode_csv(vimu, log)
            differing = sum(1 for counter, row in faulty.items() if counter in clean and row[column] != clean[counter][column])
            others = sum(1 for counter, row in faulty.items()
                         if counter in clean and [v for i, v in enumerate(row) if i != column] !=
                         [v for i, v in enumerate(clean[counter]) if i != column])
            check(s > 0 and differing == s and others == 0,
                  f"{name}: {s} samples injected, {differing} differ from a clean run on that axis, {others} elsewhere")

        # delay: real time, the log's reception times show one gap per injected spike.
        log, rep = path("delay.log"), path("delay.json")
        emulate(vimu, ["--count", "600", "--seed", "11", "--link", "candump-fd:" + log, "--report-json", rep,
                       "--inject", "delay:at=100;300;450,ms=40"])
        n = injected(rep, "delay")["events"]
        times = []
        with open(log) as f:
            for line in f:
                if "104##" in line:
                    times.append(float(line[1:line.index(")")]))
        # A busy scheduler can only add gaps: each injected sample's own gap must be there (>= 35 ms
        # of the 40), wherever else the machine was late.
        at = (100, 300, 450)
        own = [times[k] - times[k - 1] for k in at] if len(times) == 600 else []
        check(n == 3 and len(own) == 3 and min(own) >= 0.035,
              f"delay: {n} injected, the gaps before samples {at}: {[round(g * 1000, 1) for g in own]} ms (>= 35)")

        # Faults no receiver can see are reported as such: what decode counts equals
        # events - unobservable, and the unobservable ones are exactly the listed cases.
        for name, fault, kind, unobservable, seen in [
                ("drop_first", "drop:at=0;1;50", "drop", 2, lambda fd: fd["samples_lost"]),
                ("drop_last", "drop:at=50;98;99", "drop", 2, lambda fd: fd["samples_lost"]),
                ("reorder_last", "reorder:at=40;99", "reorder", 1, lambda fd: fd["frames"]["reordered"]),
                ("delay_fast", "delay:at=10;20,ms=40", "delay", 2, None)]:
            log, rep, _ = run_fault(name, fault, count=100)
            counts = injected(rep, kind)
            observed = None if seen is None else seen(decode_summary(vimu, log, work)["fd"])
            check(counts["unobservable"] == unobservable and
                  (observed is None or observed == counts["events"] - counts["unobservable"]),
                  f"{fault} in --fast: {counts['events']} injected, {counts['unobservable']} reported unobservable, "
                  f"receiver saw {observed}")

        # 5. Truth output against the course trajectory's closed form, and a motion feed.
        import math
        emulate(vimu, ["--fast", "--count", "2000", "--motion", "course", "--truth", path("truth.csv"),
                       "--link", "candump:" + path("course.log")])
        rows = [list(map(float, line.split(","))) for line in open(path("truth.csv")) if not line.startswith("#")]
        worst_position, worst_norm, steps_ok = 0.0, 0.0, True
        for i, r in enumerate(rows):
            t = r[0] * 1e-9
            expected = (15 * math.cos(math.pi * t / 10) + 5, 20 * math.sin(math.pi * t / 10) + 5, math.sin(math.pi * t) + 5)
            worst_position = max(worst_position, max(abs(r[1 + j] - expected[j]) for j in range(3)))
            worst_norm = max(worst_norm, abs(math.sqrt(sum(q * q for q in r[4:8])) - 1))
            steps_ok &= int(r[0]) == i * 5_000_000
        check(len(rows) == 2000 and steps_ok and worst_position < 1e-6 and worst_norm < 1e-9,
              f"--truth: {len(rows)} rows, 5 ms steps, position within {worst_position:.1e} m of the course closed form, "
              f"|q| - 1 within {worst_norm:.1e}")
        feed_values = [0.1, -0.2, 0.3, 0.5, -0.4, 9.81]
        with open(path("feed.csv"), "w") as f:
            f.write("#timestamp [ns],w_RS_S_x,w_RS_S_y,w_RS_S_z,a_RS_S_x,a_RS_S_y,a_RS_S_z\n")
            for i in range(2000):
                f.write(",".join([str(1_000_000_000 + i * 5_000_000)] + [repr(v) for v in feed_values]) + "\n")
        result = emulate(vimu, ["--fast", "--count", "5000", "--motion", "feed:" + path("feed.csv"),
                                "--link", "candump-fd:" + path("feed.log")])
        decoded = decode_csv(vimu, path("feed.log"))
        means = [sum(float(r[4 + j]) for r in decoded.values()) / max(1, len(decoded)) for j in range(6)]
        # Course noise: gyro sigma 0.015 * sqrt(200) = 0.21 rad/s per sample, so the mean of 2000 is within 0.03.
        check(result.returncode == 0 and len(decoded) == 2000 and "feed ended after 2000" in result.stderr and
              all(abs(m - v) < 0.03 for m, v in zip(means, feed_values)),
              f"motion feed: 2000 samples, means {[round(m, 3) for m in means]} match the feed")
        lines = open(path("feed.csv")).read().splitlines()
        lines[100] = lines[100].replace(lines[100].split(",")[0], str(int(lines[100].split(",")[0]) + 1_000_000))
        open(path("feed_bad.csv"), "w").write("\n".join(lines) + "\n")
        result = emulate(vimu, ["--fast", "--count", "500", "--motion", "feed:" + path("feed_bad.csv"), "--link", "candump:-"])
        check(result.returncode == 1 and "feed_bad.csv:101:" in result.stderr and "does not match --rate" in result.stderr,
              f"a feed with a wrong time step is refused with its line: {result.stderr.strip()[-120:]}")

        # 6. Bad settings: clear errors, exit 1.
        with open(path("unknown_profile.yaml"), "w") as f:
            f.write("profile: nosuch\n")
        for args, expect in [(["--link", "can:vcan0", "--rate", "5000"], "cannot carry"),
                             (["--link", "serial:/dev/null@115200"], "not a serial port"),
                             (["--link", "bogus"], "unknown link"),
                             (["--link", "pty:"], "give a path for the pty's name"),
                             (["--link", "pty:" + path("unknown_profile.yaml")], "exists and is not a symbolic link"),
                             (["--config", path("unknown_profile.yaml")], "unknown profile 'nosuch'"),
                             (["--inject", "drop"], "give rate="),
                             (["--inject", "stuck:at=1,axis=gyro_w"], "unknown axis"),
                             (["--motion", "feed:" + path("missing.csv")], "motion feed: cannot open"),
                             (["--link", "candump:/nonexistent/dir/x.log"], "cannot create"),
                             (["--gpio-chip", "gpiochip_vimu_missing", "--data-ready", "3:8"], "cannot open GPIO chip 'gpiochip_vimu_missing'"),
                             (["--data-ready", "3"], "need --gpio-chip"),
                             (["--gpio-chip", "gpiochip0", "--camera-trigger", "x:2"], "is not a non-negative number"),
                             (["--gpio-chip", "gpiochip0", "--data-ready", "3:6000"], "shorter than the sample period")]:
            result = emulate(vimu, ["--fast", "--count", "10"] + args)
            check(result.returncode == 1 and expect in result.stderr, f"{' '.join(args)}: '{result.stderr.strip()[:100]}'")
        with open(path("bad.yaml"), "w") as f:
            f.write("link: pty\nrate: [1, 2]\n")
        result = emulate(vimu, ["--config", path("bad.yaml")])
        check(result.returncode == 1 and "bad.yaml:2: rate: expected a single value" in result.stderr, f"bad YAML value: {result.stderr.strip()}")
        with open(path("good.yaml"), "w") as f:
            f.write(f"link: candump-fd:{path('yaml.log')}\nfast: true\ncount: 400\nseed: 3\n")
        result = emulate(vimu, ["--config", path("good.yaml")])
        emulate(vimu, ["--fast", "--count", "400", "--seed", "3", "--link", "candump-fd:" + path("flags.log")])
        check(result.returncode == 0 and log_digest(path("yaml.log")).sha.digest() == log_digest(path("flags.log")).sha.digest(),
              "a YAML config gives the same frames as the same flags")

    sys.exit(finish())


if __name__ == "__main__":
    main()
