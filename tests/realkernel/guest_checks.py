#!/usr/bin/env python3
"""Runs inside the real-kernel guest (tests/realkernel/run.sh), as root, on vcan0.

`vimu emulate` on classic CAN and CAN FD, received by can-utils `candump -L` and by
python3-can, must give exactly the frames of a candump log written with the same seed; a
candump log replayed with canplayer decodes to the same samples; injected faults are
detected as injected; the SocketCAN driver's own checks (socketcan_check) pass.
Prints ok/FAIL lines and "VIMU-REALKERNEL-RESULT passed=N failed=M".

Usage: guest_checks.py VIMU SOCKETCAN_CHECK QUICK(0|1)"""
import hashlib
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time

passed = 0
failed = 0
# Scratch space: a tmpfs the guest mounts on /run (this machine's /tmp stays visible,
# read-only, since the checkout or its build may live there).
SCRATCH = "/run/vimu"


def check(condition, what):
    global passed, failed
    print(("ok   " if condition else "FAIL ") + what, flush=True)
    if condition:
        passed += 1
    else:
        failed += 1


def on_one_cpu(index=0):
    """A child's start-up hook keeping it on one CPU. vcan delivers a sent frame through the
    sending CPU's backlog, so a sender that migrates between CPUs while the guest is starved can
    have two frames delivered in reverse order, which no CAN bus does; a sender that stays on one
    CPU sees its frames in the order it sent them."""
    cpus = sorted(os.sched_getaffinity(0))
    return lambda: os.sched_setaffinity(0, {cpus[index % len(cpus)]})


def sh(command, pinned=False):
    return subprocess.run(command, shell=True, capture_output=True, text=True, preexec_fn=on_one_cpu() if pinned else None)


def order_note(received, expected):
    """For a mismatch: whether the frames are the expected ones in another order, and how many
    stand elsewhere."""
    if len(received) != len(expected) or sorted(received) != sorted(expected):
        return "other frames"
    return f"the same frames, {sum(1 for a, b in zip(received, expected) if a != b)} at another position"


def wait_for_host(status_path, timeout_s=60):
    """Until vimu host has opened its link: it creates the status file right after (under qemu
    without KVM and a loaded machine its start-up can take longer than any fixed sleep)."""
    deadline = time.time() + timeout_s
    while not os.path.exists(status_path) and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.2)


def wait_for_samples(status_path, at_least, timeout_s=60):
    """Until the host's status counts `at_least` samples, so that a step that needs the stream
    running (a link taken down under it) comes after its start on a machine of any speed: taken
    down before a slow emulator's first frame, the loss would precede the first sample, which no
    receiver can count."""
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        try:
            with open(status_path) as status:
                lines = status.read().splitlines()
            if lines and json.loads(lines[-1]).get("samples", 0) >= at_least:
                return True
        except (OSError, ValueError):  # not written yet, or a line being written
            pass
        time.sleep(0.05)
    return False


def kernel_drops(interface):
    """Frames the kernel dropped: the interface's rx/tx drop counters and the backlog drops."""
    total = 0
    for name in ("rx_dropped", "tx_dropped"):
        with open(f"/sys/class/net/{interface}/statistics/{name}") as counter:
            total += int(counter.read())
    with open("/proc/net/softnet_stat") as softnet:
        total += sum(int(line.split()[1], 16) for line in softnet if line.strip())
    return total


def shortfalls(node_summary):
    """A node's samples lost or incomplete and frames rejected, by name (non-zero ones), per encoding."""
    found = {}
    for encoding in ("classic", "fd"):
        part = node_summary.get(encoding, {})
        counts = {k: part.get(k, 0) for k in ("samples_lost", "samples_incomplete")}
        counts.update({k: v for k, v in part.get("frames", {}).items() if k != "accepted"})
        found.update({f"{encoding} {k}": v for k, v in counts.items() if v})
    return found


def digest_frames(frames):
    sha = hashlib.sha256()
    for can_id, data in frames:
        sha.update(can_id.to_bytes(2, "little") + bytes([len(data)]) + data)
    return sha.hexdigest(), len(frames)


def log_frames(path):
    frames = []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if len(parts) < 3 or line.startswith("DROPCOUNT"):
                continue
            can_id, data = parts[2].split("#", 1)
            if data.startswith("#"):
                data = data[2:]
            frames.append((int(can_id, 16), bytes.fromhex(data)))
    return frames


class Candump:
    def __init__(self, path):
        self.out = open(path, "w")
        # -d: the kernel's count of frames dropped at this socket (SO_RXQ_OVFL), as DROPCOUNT lines.
        self.path = path
        self.process = subprocess.Popen(["candump", "-L", "-d", "-r", str(256 << 20), "vcan0"], stdout=self.out)
        time.sleep(0.3)

    def stop(self):
        # Under software emulation candump can be seconds behind a fast burst, with the rest
        # still queued at its socket: stop it only when its log has stopped growing.
        last, stable_since, deadline = -1, time.time(), time.time() + 120
        while time.time() < deadline:
            self.out.flush()
            size = os.path.getsize(self.path)
            if size != last:
                last, stable_since = size, time.time()
            elif time.time() - stable_since >= 1.0:
                break
            time.sleep(0.2)
        self.process.send_signal(signal.SIGINT)
        self.process.wait(timeout=10)
        self.out.close()

    def dropped(self):
        """Frames the kernel dropped at candump's socket (the last 'total drops' it printed)."""
        total = 0
        with open(self.path) as f:
            for line in f:
                if line.startswith("DROPCOUNT") and "total drops" in line:
                    total = int(line.rsplit("total drops", 1)[1].strip(" )\n"))
        return total


class PythonCan:
    def __init__(self, fd):
        import can
        self.bus = can.Bus(interface="socketcan", channel="vcan0", fd=fd)
        self.bus.socket.setsockopt(socket.SOL_SOCKET, getattr(socket, "SO_RCVBUFFORCE", 33), 256 << 20)  # 33: Linux value
        self.frames = []
        self.running = True
        self.thread = threading.Thread(target=self.loop)
        self.thread.start()

    def loop(self):
        # After stop() it drains the socket's backlog and ends at the first idle second.
        while True:
            message = self.bus.recv(timeout=1.0 if not self.running else 0.2)
            if message is not None:
                self.frames.append((message.arbitration_id, bytes(message.data)))
            elif not self.running:
                break

    def stop(self):
        self.running = False
        self.thread.join()
        self.bus.shutdown()


def frame_run(vimu, name, link, reference_link, samples, seed, realtime, with_python):
    """One emulator run on vcan0 against the same seed's log: every frame received, in order."""
    mode = "real time" if realtime else "fast"
    tag = f"{name}-{'rt' if realtime else 'fast'}-{samples}"
    sh(f"{vimu} emulate --fast --count {samples} --seed {seed} --link {reference_link}:{SCRATCH}/ref-{tag}.log")
    reference = digest_frames(log_frames(f"{SCRATCH}/ref-{tag}.log"))
    dump = Candump(f"{SCRATCH}/candump-{tag}.log")
    listener = PythonCan(fd=name == "fd") if with_python else None
    run = sh(f"{vimu} emulate {'' if realtime else '--fast'} --count {samples} --seed {seed} --link {link}:vcan0 "
             f"--report-json {SCRATCH}/report-{tag}.json", pinned=True)
    dump.stop()
    if listener:
        listener.stop()
    report = json.load(open(f"{SCRATCH}/report-{tag}.json")) if os.path.exists(f"{SCRATCH}/report-{tag}.json") else {}
    check(run.returncode == 0 and report.get("frames_dropped") == 0,
          f"{name} {mode}: emulate sent {report.get('frames_sent')} frames, dropped {report.get('frames_dropped')} "
          f"{run.stderr.strip()[:200]}")
    received_frames = log_frames(f"{SCRATCH}/candump-{tag}.log")
    received = digest_frames(received_frames)
    if realtime or received == reference:
        check(received == reference, f"{name} {mode}: candump received {received[1]} frames, equal to the log "
                                     f"({reference[1]}): {received[0] == reference[0]}"
                                     + ("" if received == reference else
                                        f" ({order_note(received_frames, log_frames(f'{SCRATCH}/ref-{tag}.log'))})"))
    else:
        # A fast burst under software emulation can overrun candump's socket (python-can's
        # copy must still be exact): then every frame is either received, in order, or
        # counted by the kernel as dropped at that socket; none is lost unaccounted. (On
        # 2026-12-18 candump lacked 1,420 of 50,250 FD frames with no drop counted: it had
        # been stopped 0.5 s after the burst with frames still queued; stop() now waits.)
        expected = log_frames(f"{SCRATCH}/ref-{tag}.log")
        position = 0
        for frame in received_frames:
            while position < len(expected) and expected[position] != frame:
                position += 1
            position += 1
        in_order = position <= len(expected)
        dropped = dump.dropped()
        check(in_order and received[1] + dropped == reference[1],
              f"{name} {mode}: candump received {received[1]} frames in order and the kernel counted {dropped} "
              f"dropped at its socket: {received[1] + dropped} of {reference[1]}")
    if listener:
        python = digest_frames(listener.frames)
        check(python == reference, f"{name} {mode}: python-can received {python[1]} frames, equal: {python[0] == reference[0]}"
              + ("" if python == reference else f" ({order_note(listener.frames, log_frames(f'{SCRATCH}/ref-{tag}.log'))})"))
    if realtime:
        late = report.get("lateness", {})
        print(f"     {name} real-time lateness under qemu: p50 {late.get('p50_us')} us, p99 {late.get('p99_us')} us, "
              f"max {late.get('max_us')} us", flush=True)


def main():
    vimu, socketcan_check, quick = sys.argv[1], sys.argv[2], sys.argv[3] == "1"
    realtime_samples = 1000 if quick else 12000   # 5 s / 60 s at 200 Hz
    fast_samples = 20000 if quick else 50000
    for command in ["ip link add dev vcan0 type vcan", "ip link set vcan0 mtu 72", "ip link set vcan0 up",
                    "ip link add dev vcan1 type vcan", "ip link set vcan1 mtu 16", "ip link set vcan1 up"]:
        result = sh(command)
        check(result.returncode == 0, f"{command} {result.stderr.strip()}")
    os.chdir(SCRATCH)

    # (encoding, link, reference log kind, samples, seed, real time, python-can too)
    runs = [("classic", "can", "candump", realtime_samples, 21, True, True),
            ("fd", "canfd", "candump-fd", realtime_samples, 22, True, True),
            ("classic", "can", "candump", fast_samples, 23, False, True),
            ("fd", "canfd", "candump-fd", fast_samples, 24, False, True)]
    # No 10^6-sample burst here: under software emulation the emulator sends it without a
    # drop (1,005,000 FD frames in 14.6 s, measured) but candump keeps only about 77 % of it
    # even with a 256 MiB receive buffer; the 10^6 burst is checked on the pty instead.
    for run in runs:
        frame_run(vimu, *run)

    # canplayer: the recorded classic log replayed onto vcan0 decodes to the same samples.
    dump = Candump(f"{SCRATCH}/replayed.log")
    play = sh(f"canplayer -I {SCRATCH}/candump-classic-rt-{realtime_samples}.log")
    dump.stop()
    original = sh(f"{vimu} decode --format csv {SCRATCH}/candump-classic-rt-{realtime_samples}.log").stdout
    replayed = sh(f"{vimu} decode --format csv {SCRATCH}/replayed.log").stdout
    rows = len(original.splitlines()) - 1
    check(play.returncode == 0 and rows == realtime_samples and original == replayed,
          f"canplayer replay decodes to the same {rows} samples {play.stderr.strip()[:100]}")

    # Injected faults on the bus are detected as injected.
    for name, link, fault, kind, counter in [("drop", "can", "drop:every=100", "drop", ("classic", "samples_lost")),
                                              ("corrupt", "canfd", "corrupt:every=50", "corrupt", ("fd", "corrupted")),
                                              ("duplicate", "canfd", "duplicate:every=40", "duplicate", ("fd", "duplicate"))]:
        dump = Candump(f"{SCRATCH}/fault-{name}.log")
        sh(f"{vimu} emulate --fast --count 4000 --seed 31 --link {link}:vcan0 --inject {fault} --report-json {SCRATCH}/fault-{name}.json",
           pinned=True)
        dump.stop()
        injected = json.load(open(f"{SCRATCH}/fault-{name}.json"))["injected"][kind]["events"]
        sh(f"{vimu} decode -q --summary-json {SCRATCH}/fault-{name}-summary.json {SCRATCH}/fault-{name}.log")
        node = json.load(open(f"{SCRATCH}/fault-{name}-summary.json"))["nodes"]["0"][counter[0]]
        seen = node[counter[1]] if counter[1] in node else node["frames"][counter[1]]
        check(injected > 0 and seen == injected, f"{fault} on {link}:vcan0: {injected} injected, receiver counted {seen}")

    # vimu host on vcan0: its EuRoC CSV equals the emulator's samples (classic: within one LSB).
    import math
    lsb = [2000 * math.pi / 180 / 2**15] * 3 + [8 * 9.80665 / 2**15] * 3
    host = subprocess.Popen([vimu, "host", "--link", "can:vcan0", "--log-dir", f"{SCRATCH}/host", "-q",
                             "--status", f"{SCRATCH}/host/status.jsonl"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for_host(f"{SCRATCH}/host/status.jsonl")
    sh(f"{vimu} emulate --count 1000 --seed 41 --link can:vcan0", pinned=True)
    time.sleep(1)
    host.send_signal(signal.SIGTERM)
    host.wait(timeout=240)
    sh(f"{vimu} emulate --fast --count 1000 --seed 41 --link candump:{SCRATCH}/host-ref.log")
    reference = [line.split(",") for line in sh(f"{vimu} decode --format csv {SCRATCH}/host-ref.log").stdout.splitlines()[1:]]
    rows = [line.split(",") for line in open(f"{SCRATCH}/host/imu0.csv") if not line.startswith("#")] \
        if os.path.exists(f"{SCRATCH}/host/imu0.csv") else []
    worst = max((abs(float(r[1 + a]) - float(d[4 + a])) / lsb[a] for r, d in zip(rows, reference) for a in range(6)), default=99)
    check(host.returncode == 0 and len(rows) == 1000 and worst <= 1.0,
          f"vimu host on can:vcan0: {len(rows)} samples, within {worst:.2g} LSB of the emulator's")

    # Four nodes on one bus (two classic, two CAN FD, in real time at once): each complete in
    # candump + decode, and in the host's logs and status.
    four_samples = 1000 if quick else 4000
    dump = Candump(f"{SCRATCH}/four.log")
    host = subprocess.Popen([vimu, "host", "--link", "canfd:vcan0", "--log-dir", f"{SCRATCH}/four", "-q",
                             "--status", f"{SCRATCH}/four/status.jsonl"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for_host(f"{SCRATCH}/four/status.jsonl")
    kernel_before = kernel_drops("vcan0")
    emulators = [subprocess.Popen([vimu, "emulate", "--count", str(four_samples), "--node", str(node), "--seed", str(50 + node),
                                   "--link", f"{'can' if node % 2 == 0 else 'canfd'}:vcan0",
                                   "--report-json", f"{SCRATCH}/four-emulate-{node}.json"], stderr=subprocess.PIPE, text=True,
                                  preexec_fn=on_one_cpu(node))
                 for node in range(4)]
    for emulator in emulators:
        emulator.wait(timeout=120)
    time.sleep(1)
    host.send_signal(signal.SIGTERM)
    host.wait(timeout=240)  # four nodes x six channels fitted at exit, under qemu without KVM
    dump.stop()
    summary = f"{SCRATCH}/four-summary.json"
    sh(f"{vimu} decode -q --summary-json {summary} {SCRATCH}/four.log")
    nodes = json.load(open(summary))["nodes"] if os.path.exists(summary) else {}
    decoded = {n: sum(nodes.get(str(n), {}).get(e, {}).get("samples_complete", 0) for e in ("classic", "fd")) for n in range(4)}
    # What the receiver saw missing or rejected; a loss at the very end shows in none.
    gaps = {n: shortfalls(nodes.get(str(n), {})) for n in range(4)}
    logged = {n: len([line for line in open(f"{SCRATCH}/four/imu{n}.csv") if not line.startswith("#")])
              if os.path.exists(f"{SCRATCH}/four/imu{n}.csv") else 0 for n in range(4)}
    finals = {}
    if os.path.exists(f"{SCRATCH}/four/status.jsonl"):
        for line in open(f"{SCRATCH}/four/status.jsonl"):
            entry = json.loads(line)
            if "node" in entry and "samples" in entry:
                finals[entry["node"]] = entry["samples"]
    # Every receiver agrees, and a sample missing from all of them is one whose frame the sender
    # or the kernel counted as dropped (a frame the bus never carried), never a silent loss.
    sent_dropped = {n: json.load(open(f"{SCRATCH}/four-emulate-{n}.json")).get("frames_dropped", -1)
                    if os.path.exists(f"{SCRATCH}/four-emulate-{n}.json") else -1 for n in range(4)}
    kernel_dropped = kernel_drops("vcan0") - kernel_before
    missing = sum(four_samples - decoded[n] for n in range(4))
    agree = all(decoded[n] == logged[n] == finals.get(n) for n in range(4))
    explained = missing == 0 or (min(sent_dropped.values()) >= 0 and sum(sent_dropped.values()) + kernel_dropped >= missing)
    check(agree and explained,
          f"4 nodes on vcan0 ({four_samples} samples each): decode {decoded}, host logs {logged}, status {finals}; "
          f"frames dropped by the emulators {sent_dropped}, by the kernel {kernel_dropped}; gaps seen by decode {gaps}")
    if missing:  # where the loss was (start, middle or end of a stream) and what the qdisc saw
        ends = {}
        for row in sh(f"{vimu} decode --format csv {SCRATCH}/four.log").stdout.splitlines()[1:]:
            fields = row.split(",")
            first_last = ends.setdefault(fields[0], [fields[2], fields[2], 0])
            first_last[1], first_last[2] = fields[2], first_last[2] + 1
        print(f"     counters per node (first, last, samples): {ends}", flush=True)
        print("     " + sh("tc -s qdisc show dev vcan0").stdout.replace("\n", " "), flush=True)

    # Link down and up under a running host and emulator: both survive, the gap is counted.
    # The host runs until the emulator has finished (a fixed --duration raced the emulator's
    # start-up under qemu without KVM and cut off its last 200 samples).
    host = subprocess.Popen([vimu, "host", "--link", "can:vcan0", "--log-dir", f"{SCRATCH}/down", "-q",
                             "--status", f"{SCRATCH}/down/status.jsonl"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for_host(f"{SCRATCH}/down/status.jsonl")
    emulator = subprocess.Popen([vimu, "emulate", "--count", "1200", "--seed", "42", "--link", "can:vcan0",
                                 "--report-json", f"{SCRATCH}/down-emulator.json"], stderr=subprocess.PIPE, text=True,
                                preexec_fn=on_one_cpu())
    streaming = wait_for_samples(f"{SCRATCH}/down/status.jsonl", 200)
    sh("ip link set vcan0 down")
    time.sleep(1)
    sh("ip link set vcan0 up")
    emulator.wait(timeout=60)
    time.sleep(1)
    host.send_signal(signal.SIGTERM)
    host.wait(timeout=240)
    report = json.load(open(f"{SCRATCH}/down-emulator.json"))
    status = json.loads(open(f"{SCRATCH}/down/status.jsonl").read().splitlines()[-1])
    gap = status["lost"] + status["incomplete"]
    rows = [line for line in open(f"{SCRATCH}/down/imu0.csv") if not line.startswith("#")]
    check(streaming and emulator.returncode == 0 and host.returncode == 0 and report["interface_down"] > 0 and report["reopened"] >= 1 and
          status["samples"] + gap >= 1150 and gap > 0 and len(rows) == status["samples"],
          f"vcan0 down for 1 s{'' if streaming else ' (the host had no 200 samples before)'}: emulator dropped {report['frames_dropped']} frames and reopened {report['reopened']} time(s); "
          f"host got {status['samples']} samples, counted {gap} lost or incomplete, reconnects {status['reconnects']}")

    result = sh(f"{socketcan_check} vcan0 vcan1")
    for line in result.stdout.splitlines():
        print("     " + line, flush=True)
    check(result.returncode == 0, "socketcan_check (filters, timestamps, MTU, down/up, ENOBUFS)")

    print(f"VIMU-REALKERNEL-RESULT passed={passed} failed={failed}", flush=True)


if __name__ == "__main__":
    try:
        main()
    except Exception as error:  # the harness must always get a result line
        print(f"FAIL guest checks crashed: {error!r}", flush=True)
        print(f"VIMU-REALKERNEL-RESULT passed={passed} failed={failed + 1}", flush=True)
