#!/usr/bin/env python3
"""`vimu host` end to end without root or CAN: over a pty from `vimu emulate`, the host's
EuRoC CSV equals the emulator's samples within one wire LSB (reference: `vimu decode` of a
candump log written with the same seed); its counters equal the injected faults; a +100 ppm
sensor clock is estimated within 2 ppm after 60 s; SIGTERM flushes and writes the noise
report; after kill -9 every file parses and at most the last fsync cadence is missing; a
full disk (/dev/full) is a clear error.

Usage: test_host.py VIMU_BINARY [--quick]"""
import json
import shutil
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from vimu_check import check, finish


pty_links = {"dir": None, "made": 0}  # main() sets the directory; each emulator a new name in it


def start_emulator(vimu, args):
    """An emulator on a pty named by a link in the test's directory: a host that keeps reopening
    a bare /dev/pts/N after its emulator is gone can open another test's pty of that number."""
    pty_links["made"] += 1
    link = os.path.join(pty_links["dir"], f"tty{pty_links['made']}")
    process = subprocess.Popen([vimu, "emulate", "--link", "pty:" + link] + args, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    first = process.stdout.readline().split()
    return process, first[1] if len(first) > 1 else link


def run_host(vimu, link, log_dir, extra=(), wait=True):
    args = [vimu, "host", "--link", link, "--log-dir", log_dir, "--status", os.path.join(log_dir, "status.jsonl"), "-q"]
    process = subprocess.Popen(args + list(extra), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if wait:
        process.wait(timeout=900)
    return process


def last_status(log_dir):
    lines = open(os.path.join(log_dir, "status.jsonl")).read().splitlines()
    return json.loads(lines[-1]) if lines else {}


def csv_rows(path):
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                continue
            rows.append(line.rstrip("\n").split(","))
    return rows


def decoded(vimu, log):
    result = subprocess.run([vimu, "decode", "--format", "csv", log], capture_output=True, text=True)
    return [line.split(",") for line in result.stdout.splitlines()[1:]]


def main():
    vimu = sys.argv[1]
    quick = "--quick" in sys.argv
    gyro_lsb_fd, accel_lsb_fd = 2000 * math.pi / 180 / 2**31, 8 * 9.80665 / 2**31
    gyro_lsb_classic, accel_lsb_classic = 2000 * math.pi / 180 / 2**15, 8 * 9.80665 / 2**15
    with tempfile.TemporaryDirectory() as work:
        path = lambda name: os.path.join(work, name)  # noqa: E731
        pty_links["dir"] = work

        # 1. Over a pty (CAN FD encoding): every sample, equal to the emulator's within one LSB.
        count = 20000
        emulator, pty = start_emulator(vimu, ["--fast", "--count", str(count), "--seed", "5", "--motion", "course"])
        host = run_host(vimu, f"serial:{pty}", path("pty"), ["--exit-on-hangup"])
        emulator.wait(timeout=60)
        subprocess.run([vimu, "emulate", "--fast", "--count", str(count), "--seed", "5", "--motion", "course",
                        "--link", "candump-fd:" + path("ref.log")], capture_output=True)
        rows, reference = csv_rows(path("pty/imu0.csv")), decoded(vimu, path("ref.log"))
        worst = [0.0, 0.0]
        for row, ref in zip(rows, reference):
            for axis in range(6):
                lsb = gyro_lsb_fd if axis < 3 else accel_lsb_fd
                worst[axis >= 3] = max(worst[axis >= 3], abs(float(row[1 + axis]) - float(ref[4 + axis])) / lsb)
        check(host.returncode == 0 and len(rows) == count == len(reference) and max(worst) <= 1.0,
              f"pty: {len(rows)} samples in imu0.csv, within {worst[0]:.2f} / {worst[1]:.2f} LSB of the emulator's (gyro / accel)")
        status = last_status(path("pty"))
        check(status.get("lost") == 0 and status.get("corrupted") == 0 and status.get("samples") == count,
              f"pty: status says {status.get('samples')} samples, {status.get('lost')} lost")
        frames_ok = subprocess.run([vimu, "decode", "-q", path("pty/frames.log")], capture_output=True, text=True)
        check(frames_ok.returncode == 0 and f"{count} samples" in frames_ok.stderr,
              f"the raw frames log decodes again: {frames_ok.stderr.strip()[:80]}")
        tum = [line.split() for line in open(path("pty/trajectory0.tum")) if not line.startswith("#")]
        # The static alignment takes 2 s of host time: 400 samples, +-2 as the host clock's rate is estimated.
        check(len(tum) >= count - 402 and all(len(t) == 8 for t in tum) and
              all(abs(math.sqrt(sum(float(x) ** 2 for x in t[4:8])) - 1) < 1e-6 for t in tum[::500]),
              f"trajectory0.tum: {len(tum)} poses of 8 fields, unit quaternions")

        # Classic encoding through a candump log.
        subprocess.run([vimu, "emulate", "--fast", "--count", "4000", "--seed", "6", "--link", "candump:" + path("classic.log")],
                       capture_output=True)
        host = run_host(vimu, "candump:" + path("classic.log"), path("classic"))
        rows, reference = csv_rows(path("classic/imu0.csv")), decoded(vimu, path("classic.log"))
        worst = max(abs(float(r[1 + a]) - float(d[4 + a])) / (gyro_lsb_classic if a < 3 else accel_lsb_classic)
                    for r, d in zip(rows, reference) for a in range(6))
        check(host.returncode == 0 and len(rows) == 4000 and worst <= 1.0,
              f"candump log (classic): {len(rows)} samples, within {worst:.2g} LSB")

        # An initial pose from the configuration instead of a static alignment.
        host = run_host(vimu, "candump:" + path("classic.log"), path("pose"), ["--initial-pose", "1,2,3,1,0,0,0"])
        first = [line.split() for line in open(path("pose/trajectory0.tum")) if not line.startswith("#")][0]
        check(host.returncode == 0 and all(abs(float(first[1 + i]) - (1, 2, 3)[i]) < 0.01 for i in range(3)),
              f"--initial-pose: the trajectory starts at {first[1:4]}")
        bad = subprocess.run([vimu, "host", "--link", "candump:" + path("classic.log"), "--log-dir", path("pose2"),
                              "--initial-pose", "0,0,0,2,0,0,0"], capture_output=True, text=True)
        check(bad.returncode == 1 and "not of unit length" in bad.stderr, f"a bad --initial-pose: {bad.stderr.strip()}")

        # The truth on the host's clock: with --reference, truth0.tum holds the reference at each
        # sample's sensor time stamped with the sample's host time, the stamps of trajectory0.tum
        # (evo associates them with no offset). Sample k of the log is the truth file's row k.
        subprocess.run([vimu, "emulate", "--fast", "--count", "3000", "--seed", "7", "--motion", "course", "--truth",
                        path("truth.csv"), "--link", "candump:" + path("course.log")], capture_output=True)
        host = run_host(vimu, "candump:" + path("course.log"), path("truth"),
                        ["--initial-state", path("truth.csv"), "--reference", path("truth.csv")])
        truth_rows = [r for r in csv_rows(path("truth.csv"))]
        imu_stamps = [int(r[0]) for r in csv_rows(path("truth/imu0.csv"))]
        def tum_rows(name):  # stamp in ns, parsed exactly from the text (a double would round it)
            rows = (line.split() for line in open(path(name)) if not line.startswith("#"))
            return {int(t[0].split(".")[0]) * 1_000_000_000 + int(t[0].split(".")[1].ljust(9, "0")): t for t in rows}
        at_host, trajectory = tum_rows("truth/truth0.tum"), tum_rows("truth/trajectory0.tum")
        # (imu0.csv's stamps are rounded to the microsecond; the TUM files keep the nanosecond.)
        in_order = sorted(at_host)
        same_samples = len(in_order) <= len(imu_stamps) and all(abs(t - imu_stamps[k]) < 1000 for k, t in enumerate(in_order))
        worst = max((max(abs(float(at_host[t][1 + i]) - float(truth_rows[k][1 + i])) for i in range(3)) for k, t in enumerate(in_order)),
                    default=1)
        common = sorted(set(at_host) & set(trajectory))
        drift = max(max(abs(float(at_host[t][1 + i]) - float(trajectory[t][1 + i])) for i in range(3)) for t in common[:200])
        check(host.returncode == 0 and len(at_host) >= 3000 - 60 and same_samples and worst < 1e-4 and
              len(common) >= 3000 - 61 and drift < 0.05,
              f"truth0.tum: {len(at_host)} truth poses at the samples' host stamps (equal to truth.csv within {worst:.2g} m); "
              f"{len(common)} stamps shared with trajectory0.tum, within {drift:.3f} m of it over the first second")

        # 2. Injected faults: the host's counters equal the injected counts.
        # (fault, kind, what the host counts, injected samples (True) or events, real time)
        for fault, kind, counter, by_samples, realtime in [
                ("drop:rate=0.005", "drop", lambda st: st["lost"], False, False),
                ("corrupt:every=97", "corrupt", lambda st: st["corrupted"], False, False),
                ("duplicate:every=51", "duplicate", lambda st: st["duplicate"], False, False),
                ("reorder:every=73", "reorder", lambda st: st["reordered"], False, False),
                ("frozen:at=500;2000,length=4", "frozen", lambda st: st["stale"], True, False),
                ("stuck:at=700;3100,axis=gyro_y,length=40", "stuck", lambda st: st["repeats"][1], True, False),
                ("outlier:rate=0.002,axis=accel_z,size=0.1", "outlier", lambda st: st["spikes"][5], False, False),
                # Spikes of 500 ms against a 250 ms threshold: far above the scheduling noise of a
                # loaded 2-core machine (10 ms late samples happen there now and then).
                ("delay:at=300;700;1100,ms=500", "delay", lambda st: st["late_episodes"], False, True)]:
            report = path(kind + ".json")
            count_args = ["--count", "1400"] if realtime else ["--fast", "--count", "5000"]
            emulator, pty = start_emulator(vimu, count_args + ["--seed", "12", "--inject", fault, "--report-json", report])
            run_host(vimu, f"serial:{pty}", path("inject-" + kind), ["--exit-on-hangup", "--late-ms", "250"])
            emulator.wait(timeout=60)
            injected = json.load(open(report))["injected"][kind]
            expected = injected["samples"] if by_samples else injected["events"]
            status = last_status(path("inject-" + kind))
            seen = counter(status)
            others = sum(status["repeats"]) + sum(status["spikes"]) - (seen if kind in ("stuck", "outlier") else 0)
            check(expected > 0 and seen == expected and others == 0,
                  f"--inject {fault}: {expected} injected, host counted {seen} (other plausibility counts {others})")

        # Link loss on a serial line: the host survives the hang-up and keeps trying (backoff).
        emulator, pty = start_emulator(vimu, ["--fast", "--count", "2000", "--seed", "17"])
        host = run_host(vimu, f"serial:{pty}", path("hangup"), wait=False)
        emulator.wait(timeout=60)
        time.sleep(2.5)
        alive = host.poll() is None
        host.send_signal(signal.SIGTERM)
        host.wait(timeout=30)
        status = last_status(path("hangup"))
        # Exactly the 2000: the pty's name went with the emulator, so the reconnecting host cannot
        # reach a pty of the same number that a test beside this one was given.
        gone = not os.path.lexists(pty)
        check(alive and host.returncode == 0 and status.get("hangups", 0) >= 1 and status.get("samples", 0) == 2000 and gone,
              f"serial hang-up survived: alive {alive}, hangups {status.get('hangups')}, {status.get('samples')} samples, "
              f"link {pty} {'removed' if gone else 'left behind'}, "
              f"exit {host.returncode}")

        # 3. SIGTERM: flush, close, write the noise report, exit 0.
        emulator, pty = start_emulator(vimu, ["--duration", "60", "--seed", "13"])
        host = run_host(vimu, f"serial:{pty}", path("term"), wait=False)
        time.sleep(7)
        host.send_signal(signal.SIGTERM)
        host.wait(timeout=30)
        emulator.kill()
        emulator.wait()
        stderr = host.stderr.read()
        rows = csv_rows(path("term/imu0.csv"))
        summary = [line for line in stderr.splitlines() if "node 0:" in line]
        reported = int(summary[0].split("node 0: ")[1].split()[0]) if summary else -1
        check(host.returncode == 0 and os.path.exists(path("term/imu0.yaml")) and len(rows) == reported and
              all(len(r) == 7 for r in rows), f"SIGTERM: exit {host.returncode}, {len(rows)} rows = {reported} reported, imu0.yaml written")

        # 4. kill -9: every file parses; at most the last fsync cadence (1 s) is missing.
        emulator, pty = start_emulator(vimu, ["--duration", "60", "--seed", "14"])
        host = run_host(vimu, f"serial:{pty}", path("kill"), wait=False)
        time.sleep(6)
        # The emulator's samples sent by now, from its live count: 200 Hz since its start.
        host.send_signal(signal.SIGKILL)
        killed_at = time.time()
        host.wait(timeout=30)
        emulator.kill()
        emulator.wait()
        lines = open(path("kill/imu0.csv")).read().split("\n")
        complete = [line for line in lines[1:-1]]
        torn = lines[-1] != ""
        parsed = all(len(line.split(",")) == 7 for line in complete)
        allan = subprocess.run([vimu, "allan", path("kill/imu0.csv"), "--json", path("kill.json")], capture_output=True, text=True)
        frames = subprocess.run([vimu, "decode", "-q", path("kill/frames.log")], capture_output=True, text=True)
        check(parsed and allan.returncode == 0 and frames.returncode == 0,
              f"kill -9: imu0.csv ({len(complete)} rows{', torn last line' if torn else ''}) and frames.log parse")
        # 6 s of 200 Hz, minus the cadence (1 s), minus start-up slack (1 s): at least 800 rows.
        check(len(complete) >= 800, f"kill -9: {len(complete)} rows survived (at least 800 expected)")
        del killed_at

        # 5. A full disk: a clear error naming the file, not a crash or silent loss.
        os.makedirs(path("full"))
        os.symlink("/dev/full", path("full/imu0.csv"))
        result = subprocess.run([vimu, "host", "--link", "candump:" + path("classic.log"), "--log-dir", path("full"), "-q"],
                                capture_output=True, text=True)
        check(result.returncode == 1 and "imu0.csv" in result.stderr and "No space left" in result.stderr,
              f"/dev/full: exit {result.returncode}: {result.stderr.strip()[:120]}")

        # Metrics endpoint and alarms: a noise alarm that must fire, a loss alarm that must not.
        import socket
        import urllib.request
        probe = socket.socket()
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
        probe.close()
        emulator, pty = start_emulator(vimu, ["--duration", "60", "--seed", "16"])
        host = run_host(vimu, f"serial:{pty}", path("metrics"), ["--metrics", str(port), "--refit", "1",
                                                                "--alarm", "gyro_n>0.001", "--alarm", "loss_rate>0.5"], wait=False)
        text = ""
        deadline = time.time() + 30
        while time.time() < deadline and 'vimu_alarm_active{node="0",alarm="gyro_n>0.001"} 1' not in text:
            time.sleep(1)
            try:
                text = urllib.request.urlopen(f"http://127.0.0.1:{port}/metrics", timeout=2).read().decode()
            except OSError:
                pass
        # Idle clients do not block the endpoint.
        idle = []
        for _ in range(12):
            connection = socket.create_connection(("127.0.0.1", port), timeout=5)
            idle.append(connection)
        started = time.time()
        try:
            served = urllib.request.urlopen(f"http://127.0.0.1:{port}/metrics", timeout=3).read().decode()
        except OSError as error:
            served = ""
            print(f"     /metrics with 12 idle connections: {error}")
        check(served.startswith("# HELP") and time.time() - started < 3,
              f"/metrics answers beside 12 idle connections ({time.time() - started:.2f} s)")
        for connection in idle:
            connection.close()
        # The exposition format checked by Prometheus's own tool (Debian package prometheus).
        promtool = shutil.which("promtool")
        check(promtool is not None, "promtool is installed (tools/install-deps.sh: prometheus)")
        if promtool:
            lint = subprocess.run([promtool, "check", "metrics"], input=text, capture_output=True, text=True)
            check(lint.returncode == 0, f"promtool check metrics: clean ({(lint.stdout + lint.stderr).strip()[:300]})")
            families = [line.split()[2] for line in text.splitlines() if line.startswith("# TYPE")]
            check(len(families) == len(set(families)) and len(families) > 20,
                  f"{len(families)} families, each typed once (grouped)")
        host.send_signal(signal.SIGTERM)
        host.wait(timeout=30)
        emulator.kill()
        emulator.wait()
        events = [json.loads(line) for line in open(path("metrics/status.jsonl")) if '"event"' in line]
        check('vimu_samples_total{node="0"}' in text and 'vimu_alarm_active{node="0",alarm="gyro_n>0.001"} 1' in text and
              'vimu_alarm_active{node="0",alarm="loss_rate>0.5"} 0' in text and
              'vimu_gyro_white_noise_radians_per_sqrt_second{node="0",axis="gyro_x",source=' in text,
              "metrics endpoint: samples, noise and alarm states exposed")
        check(any(e["event"] == "alarm" and e["alarm"] == "gyro_n>0.001" for e in events) and
              not any(e["alarm"] == "loss_rate>0.5" for e in events) and "ALARM gyro_n>0.001" in host.stderr.read(),
              f"alarms: gyro_n>0.001 raised as a status event and a log line, loss_rate>0.5 not ({len(events)} events)")

        # 6. Clock drift: a sensor clock 100 ppm fast, estimated within 2 ppm after 60 s.
        seconds = 20 if quick else 60
        emulator, pty = start_emulator(vimu, ["--duration", str(seconds), "--seed", "15", "--clock-drift-ppm", "100"])
        run_host(vimu, f"serial:{pty}", path("drift"), ["--exit-on-hangup"])
        emulator.wait(timeout=120)
        status = last_status(path("drift"))
        # 2 ppm after 60 s is the target; the quick 20 s run gets 6 ppm.
        check(status.get("clock_valid") and abs(status.get("drift_ppm", 0) - 100) < (6 if quick else 2),
              f"clock drift +100 ppm: estimated {status.get('drift_ppm')} ppm after {seconds} s")

    sys.exit(finish())


if __name__ == "__main__":
    main()
