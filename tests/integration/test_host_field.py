#!/usr/bin/env python3
"""`vimu decode` and `vimu host` in field conditions, each against an
independent reference (the same-seed clean run, the emulator's own counts, the ground truth):

1. a sensor restart in a log (CAN FD and classic) and live through a pty relay: every sample
   of both runs kept, one restart, nothing reordered, host times increasing;
2. random 8-bit corruption of 5 % of the frames over 200,000 samples (classic and FD): no
   accepted sample differs from the clean run, sensor time strictly increasing without a jump,
   every frame with one verdict and every sample number accounted for; classic with 20 % of
   the samples carrying 3 flipped bits, and with 1-bit flips under a frozen counter: no accepted
   sample differs from the clean run (no sample built from two samples' frames);
3. a host that joins 5 s late, and a host restarted mid-stream: drift within 2 ppm after
   60 s, and no status line valid while more than 50 ppm off;
4. the noise-free course, 60 s, integrated by the host from the true initial state;
5. four nodes on one bus: each complete in decode, host logs, status and metrics; an alarm
   on one node neither raises nor clears another's.

Usage: test_host_field.py VIMU_BINARY"""
import json
import math
import os
import pty as ptylib
import select
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import tty
import urllib.request
from vimu_check import check, finish


def run(args, **kwargs):
    return subprocess.run(args, capture_output=True, text=True, **kwargs)


def emulate_log(vimu, log, *args):
    result = run([vimu, "emulate", "--fast", "--link", log] + list(args))
    assert result.returncode == 0, result.stderr
    return result


def decode(vimu, log, summary):
    result = run([vimu, "decode", "--format", "csv", "--summary-json", summary, log])
    rows = [line.split(",") for line in result.stdout.splitlines()[1:]]
    return result, rows, json.load(open(summary))


def statuses(path):
    return [json.loads(line) for line in open(path) if line.strip() and '"event"' not in line]


def last_node_status(path, node=0):
    lines = [s for s in statuses(path) if s.get("node") == node]
    return lines[-1] if lines else {}


def csv_times(path):
    return [int(line.split(",")[0]) for line in open(path) if not line.startswith("#")]


def restart_in_logs(vimu, work):
    for encoding, link in (("fd", "candump-fd:"), ("classic", "candump:")):
        a, b, joined = (os.path.join(work, f"{encoding}-{n}.log") for n in ("a", "b", "ab"))
        emulate_log(vimu, link + a, "--count", "2000", "--seed", "1")
        emulate_log(vimu, link + b, "--count", "1000", "--seed", "2")
        with open(joined, "w") as out:
            out.write(open(a).read() + open(b).read())
        _, rows, summary = decode(vimu, joined, joined + ".json")
        counts = summary["nodes"]["0"][encoding]
        epochs = [int(r[12]) for r in rows]
        check(len(rows) == 3000 and counts["restarts"] == 1 and counts["frames"]["reordered"] == 0 and
              epochs.count(0) == 2000 and epochs.count(1) == 1000,
              f"restart ({encoding} log): decode keeps {len(rows)} of 3000 samples, {counts['restarts']} restart, "
              f"{counts['frames']['reordered']} reordered")
        logs = os.path.join(work, f"restart-{encoding}")
        host = run([vimu, "host", "--link", "candump:" + joined, "--log-dir", logs, "--status",
                    os.path.join(logs, "status.jsonl"), "-q"])
        check_host_restart(f"{encoding} log", host.returncode, logs)


def check_host_restart(label, returncode, logs):
    """The host kept both runs: 3000 rows with increasing host times, one restart, nothing
    reordered or lost, the second run in epoch 1."""
    times = csv_times(os.path.join(logs, "imu0.csv"))
    status = last_node_status(os.path.join(logs, "status.jsonl"))
    check(returncode == 0 and len(times) == 3000 and all(b > a for a, b in zip(times, times[1:])) and
          status.get("restarts") == 1 and status.get("reordered") == 0 and status.get("lost") == 0 and
          status.get("epoch") == 1,
          f"restart ({label}): host logs {len(times)} of 3000 samples with increasing times, {status.get('restarts')} "
          f"restart, {status.get('reordered')} reordered, {status.get('lost')} lost")


class Relay:
    """Two pty pairs and a copy loop: emulators write one slave, the host reads the other, so
    that the host sees one byte stream in which the sender restarts."""

    def __init__(self):
        self.in_master, self.in_slave = ptylib.openpty()
        self.out_master, self.out_slave = ptylib.openpty()
        for fd in (self.in_slave, self.out_slave):
            tty.setraw(fd)
        self.in_path, self.out_path = os.ttyname(self.in_slave), os.ttyname(self.out_slave)
        self.running = True
        self.thread = threading.Thread(target=self.copy, daemon=True)

    def copy(self):
        while self.running:
            ready, _, _ = select.select([self.in_master], [], [], 0.05)
            if ready:
                data = os.read(self.in_master, 65536)
                view = memoryview(data)
                while view:
                    view = view[os.write(self.out_master, view):]

    def start(self):
        os.close(self.out_slave)  # the host has it open now; two readers would share the bytes
        self.thread.start()

    def stop(self):
        time.sleep(0.5)
        self.running = False
        self.thread.join()
        os.close(self.out_master)  # the host sees a hang-up and exits
        os.close(self.in_master)
        os.close(self.in_slave)


def restart_live(vimu, work):
    relay = Relay()
    logs = os.path.join(work, "restart-live")
    host = subprocess.Popen([vimu, "host", "--link", "serial:" + relay.out_path, "--exit-on-hangup", "--log-dir", logs,
                             "--status", os.path.join(logs, "status.jsonl"), "-q"], stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)
    relay.start()
    for count, seed in ((2000, 1), (1000, 2)):  # 10 s, a reboot of 0.5 s, then 5 s
        result = run([vimu, "emulate", "--link", "serial:" + relay.in_path, "--count", str(count), "--seed", str(seed)])
        assert result.returncode == 0, result.stderr
        time.sleep(0.5)
    relay.stop()
    host.wait(timeout=30)
    check_host_restart("live pty", host.returncode, logs)


def corruption(vimu, work):
    count = 200000
    for encoding, link, frames_per_sample in (("classic", "candump:", 3), ("fd", "candump-fd:", 1)):
        clean, bad = os.path.join(work, f"clean-{encoding}.log"), os.path.join(work, f"bad-{encoding}.log")
        emulate_log(vimu, link + clean, "--count", str(count))
        report = bad + ".report.json"
        emulate_log(vimu, link + bad, "--count", str(count), "--inject", "corrupt:rate=0.05,bits=8", "--report-json", report)
        injected = json.load(open(report))["injected"]["corrupt"]["events"]
        _, clean_rows, _ = decode(vimu, clean, clean + ".json")
        _, rows, summary = decode(vimu, bad, bad + ".json")
        c = summary["nodes"]["0"][encoding]
        reference = {r[3]: r for r in clean_rows}
        differ = [r for r in rows if reference.get(r[3]) != r]
        times = [float(r[3]) for r in rows]
        steps = [b - a for a, b in zip(times, times[1:])]
        verdicts = sum(c["frames"].values())
        # A TIME frame whose RATE or ACCEL was corrupted cannot be checked: unverified, not itself corrupted.
        unverified = c["frames"].get("unverified", 0)
        rejected = verdicts - c["frames"]["accepted"] - unverified
        accounted = c["samples_complete"] + c["samples_incomplete"] + c["samples_lost"]
        check(len(differ) == 0 and len(rows) > 0.9 * count, f"corruption ({encoding}): {len(rows)} samples accepted, "
              f"{len(differ)} differ from the clean run ({injected} frames corrupted)")
        check(all(s > 0 for s in steps) and max(steps) < 0.2,
              f"corruption ({encoding}): sensor time strictly increasing, largest step {max(steps):.3f} s")
        info_frames = (count // 200) * (3 if encoding == "classic" else 1)  # INFO once a second
        check(verdicts == count * frames_per_sample + info_frames and accounted == count and
              injected <= rejected <= injected + 5 and unverified <= injected and c["samples_incomplete"] + c["samples_lost"] <= injected + 5,
              f"corruption ({encoding}): every frame one verdict ({verdicts}), {rejected} rejected by reason "
              f"(and {unverified} unverified) "
              f"{ {k: v for k, v in c['frames'].items() if v and k != 'accepted'} }, implausible {c['implausible']}; "
              f"samples {accounted} = complete + incomplete + lost")
        if encoding == "classic":  # the host on the same log: nothing beyond the run, values as decoded
            logs = os.path.join(work, "corrupt-host")
            run([vimu, "host", "--link", "candump:" + bad, "--log-dir", logs, "-q"])
            host_rows = [line.rstrip("\n").split(",") for line in open(os.path.join(logs, "imu0.csv"))
                         if not line.startswith("#")]
            span_s = (int(host_rows[-1][0]) - int(host_rows[0][0])) * 1e-9
            same = all(abs(float(h[1 + a]) - float(d[4 + a])) < 1e-9 for h, d in zip(host_rows, rows) for a in range(6))
            check(len(host_rows) == len(rows) and same and abs(span_s - (count - 1) / 200) < 1,
                  f"corruption (classic): host imu0.csv {len(host_rows)} rows equal to decode's, covering {span_s:.1f} s "
                  f"of a {count / 200:.0f} s run")


def free_port():
    probe = socket.socket()
    probe.bind(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()
    return port


def drift_checks(label, status_path, truth_ppm, started):
    lines = statuses(status_path)
    dishonest = [s for s in lines if s.get("clock_valid") and abs(s["drift_ppm"] - truth_ppm) > 50]
    at_60 = [s for s in lines if s["time_ns"] * 1e-9 - started >= 60]
    first = at_60[0] if at_60 else {}
    error = abs(first["drift_ppm"] - truth_ppm) if first.get("clock_valid") else float("inf")
    check(not dishonest and error <= 2, f"{label}: drift {first.get('drift_ppm')} ppm (truth {truth_ppm:+}) 60 s after "
          f"joining; {len(dishonest)} of {len(lines)} status lines valid while more than 50 ppm off")


def late_join_and_host_restart(vimu, work):
    # A: the host joins 5 s after a stream that does not wait for readers.
    late = subprocess.Popen([vimu, "emulate", "--link", "pty", "--wait-reader", "0", "--duration", "80",
                             "--clock-drift-ppm", "100", "--seed", "21"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    late_pty = late.stdout.readline().split()[1]
    # B: a host that is restarted mid-stream (down for 3 s).
    running = subprocess.Popen([vimu, "emulate", "--link", "pty", "--duration", "90", "--clock-drift-ppm", "-60",
                                "--seed", "22"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    running_pty = running.stdout.readline().split()[1]
    first = subprocess.Popen([vimu, "host", "--link", "serial:" + running_pty, "--log-dir", os.path.join(work, "first"),
                              "-q"], stderr=subprocess.PIPE)
    time.sleep(5)
    logs_a, logs_b = os.path.join(work, "late"), os.path.join(work, "restarted")
    started_a = time.time()
    host_a = subprocess.Popen([vimu, "host", "--link", "serial:" + late_pty, "--duration", "63", "--log-dir", logs_a,
                               "--status", os.path.join(logs_a, "status.jsonl"), "-q"], stderr=subprocess.PIPE)
    time.sleep(5)
    first.send_signal(signal.SIGTERM)
    first.wait(timeout=30)
    time.sleep(3)  # the host is down for 3 s: the stream queues up in the pty meanwhile
    started_b = time.time()
    host_b = subprocess.Popen([vimu, "host", "--link", "serial:" + running_pty, "--duration", "63", "--log-dir", logs_b,
                               "--status", os.path.join(logs_b, "status.jsonl"), "-q"], stderr=subprocess.PIPE)
    host_a.wait(timeout=120)
    host_b.wait(timeout=120)
    for process in (late, running):
        process.kill()
        process.wait()
    drift_checks("host joins 5 s late", os.path.join(logs_a, "status.jsonl"), 100, started_a)
    drift_checks("host restarted mid-stream", os.path.join(logs_b, "status.jsonl"), -60, started_b)


def gravity(vimu, work):
    for encoding, link in (("classic", "candump:"), ("fd", "candump-fd:")):
        log = os.path.join(work, f"course-{encoding}.log")
        dataset = os.path.join(work, f"course-{encoding}")
        truth = os.path.join(dataset, "mav0", "state_groundtruth_estimate0", "data.csv")
        result = run([vimu, "synth", "--course", "--duration", "60", "--noise-off", "--output", dataset,
                      "--link", link + log, "--fast"])
        assert result.returncode == 0, result.stderr
        final_truth = [float(x) for x in open(truth).read().splitlines()[-1].split(",")[1:4]]
        for extra, bound in (([], 0.5), (["--gravity", "9.80665"], None)):
            logs = os.path.join(work, f"course-host-{encoding}-{len(extra)}")
            run([vimu, "host", "--link", "candump:" + log, "--initial-state", truth, "--log-dir", logs, "-q"] + extra)
            last = open(os.path.join(logs, "trajectory0.tum")).read().splitlines()[-1].split()
            error = math.dist([float(x) for x in last[1:4]], final_truth)
            if bound is not None:
                check(error < bound, f"noise-free course 60 s ({encoding}) through vimu host: final position error {error:.3f} m")
            else:
                check(error > 3, f"... and with the standard 9.80665 instead of the course's 9.81: {error:.2f} m (the "
                      "error the world's gravity removes)")


def four_nodes(vimu, work):
    # Nodes 0, 1, 3: a quiet ADIS16448; node 2: the noisy course IMU. Classic and FD mixed.
    lines = []
    for node, profile, link in ((0, "euroc-adis16448", "candump:"), (1, "euroc-adis16448", "candump-fd:"),
                                (2, "course", "candump:"), (3, "euroc-adis16448", "candump-fd:")):
        log = os.path.join(work, f"node{node}.log")
        emulate_log(vimu, link + log, "--count", "4000", "--node", str(node), "--profile", profile, "--seed", str(30 + node))
        lines += [(float(line[1:line.index(")")]), line) for line in open(log)]
    lines.sort(key=lambda entry: entry[0])
    bus = os.path.join(work, "bus.log")
    with open(bus, "w") as out:
        out.writelines(line for _, line in lines)
    _, rows, summary = decode(vimu, bus, bus + ".json")
    per_node = {n: sum(summary["nodes"][str(n)][e]["samples_complete"] for e in ("classic", "fd")) for n in range(4)}
    check(all(v == 4000 for v in per_node.values()) and len(rows) == 16000, f"4 nodes, decode: {per_node}")
    logs = os.path.join(work, "four")
    port = free_port()
    host = subprocess.Popen([vimu, "host", "--link", "candump:-", "--log-dir", logs, "--status",
                             os.path.join(logs, "status.jsonl"), "--metrics", str(port), "--refit", "1", "--alarm",
                             "gyro_n>0.001", "-q"], stdin=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    host.stdin.write(open(bus).read())
    host.stdin.flush()
    text, deadline = "", time.time() + 60
    wanted = [f'vimu_samples_total{{node="{n}"}} 4000' for n in range(4)] + \
             [f'vimu_alarm_active{{node="{n}",alarm="gyro_n>0.001"}} {int(n == 2)}' for n in range(4)]
    while time.time() < deadline and not all(w in text for w in wanted):
        time.sleep(0.5)
        try:
            text = urllib.request.urlopen(f"http://127.0.0.1:{port}/metrics", timeout=2).read().decode()
        except OSError:
            pass
    missing = [w for w in wanted if w not in text]
    check(not missing, f"4 nodes, metrics: every node's samples and its own alarm state{' (missing ' + str(missing) + ')' if missing else ''}")
    host.stdin.close()
    host.wait(timeout=60)
    rows_per_node = {n: len(csv_times(os.path.join(logs, f"imu{n}.csv"))) for n in range(4)}
    check(all(v == 4000 for v in rows_per_node.values()), f"4 nodes, host logs: {rows_per_node}")
    finals = {n: last_node_status(os.path.join(logs, "status.jsonl"), n) for n in range(4)}
    check(all(finals[n].get("samples") == 4000 and finals[n].get("final") for n in range(4)),
          f"4 nodes, status: {[finals[n].get('samples') for n in range(4)]} samples in each node's final line")
    events = [json.loads(line) for line in open(os.path.join(logs, "status.jsonl")) if '"event"' in line]
    check(len(events) == 1 and events[0]["node"] == 2 and events[0]["event"] == "alarm",
          f"4 nodes, alarms: {[(e['node'], e['event']) for e in events]} (node 2 raised once, nobody cleared)")


def mixed_corruption(vimu, work):
    """Classic: 20 % of the samples with 3 flipped bits in one frame, half of them with 5 bits in
    each of their three frames, and 5 % with 1 bit under a frozen counter: every accepted sample equals the clean run's at its sensor time (no wrong
    values, no sample built from the frames of two), sensor time and values compared."""
    count = 20000
    for name, faults in (("flips3", ["corrupt:rate=0.2,bits=3"]), ("all3", ["corrupt:rate=0.5,frames=3,bits=5"]),
                         ("frozen", ["corrupt:rate=0.05,bits=1", "frozen:rate=0.01,length=3"])):
        clean, bad = os.path.join(work, f"mixed-clean-{name}.log"), os.path.join(work, f"mixed-{name}.log")
        emulate_log(vimu, "candump:" + clean, "--count", str(count), "--seed", "9")
        args = ["--count", str(count), "--seed", "9"]
        for fault in faults:
            args += ["--inject", fault]
        emulate_log(vimu, "candump:" + bad, *args)
        _, clean_rows, _ = decode(vimu, clean, clean + ".json")
        _, rows, _ = decode(vimu, bad, bad + ".json")
        reference = {r[3]: r[3:] for r in clean_rows}
        wrong = [r for r in rows if reference.get(r[3]) != r[3:]]
        check(len(wrong) == 0 and len(rows) > (0.45 if name == "all3" else 0.7) * count,
              f"classic, {' + '.join(faults)}: {len(rows)} samples accepted, {len(wrong)} differ from the clean run")


def main():
    vimu = sys.argv[1]
    with tempfile.TemporaryDirectory() as work:
        restart_in_logs(vimu, work)
        restart_live(vimu, work)
        corruption(vimu, work)
        mixed_corruption(vimu, work)
        gravity(vimu, work)
        four_nodes(vimu, work)
        late_join_and_host_restart(vimu, work)
    return finish()


if __name__ == "__main__":
    sys.exit(main())
