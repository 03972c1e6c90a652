#!/usr/bin/env python3
"""Hostile inputs and outputs, one check each, and every output written under hostile file
names and parsed back by independent parsers (json, PyYAML, csv).

Inputs: odd candump lines (error frames as candump -e writes them, RTR), directories and
devices as inputs, endless lines, NUL bytes, torn last lines that still parse, gaps and jumps
in an IMU record. Outputs: JSON reports, sensor.yaml, Kalibr/VINS/OpenVINS YAML, candump logs
and plots under names with a quote, a backslash, a colon, a newline and non-ASCII letters.
Every refusal must be a non-zero exit with a message, within 10 s, never a signal.

Usage: test_hostile_io.py VIMU_BINARY
"""
import csv
import io
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

import yaml

from process_group import run_in_group
from vimu_check import check, finish


def run(args, timeout=60, stdin=None):
    return run_in_group(args, timeout, stdin)


def refused(code, err, expect):
    return isinstance(code, int) and code > 0 and expect in err


def measured_numbers(vimu, path):
    """The issue's measured crashes and endless runs, each refused with a message."""
    with open(path("bitrate.yaml"), "w") as f:
        f.write("link: candump-fd:/dev/null\nfast: true\ncount: 10\ndata_bitrate: 0\n")
    emulate = [vimu, "emulate", "--link", "candump-fd:/dev/null", "--fast", "--count", "10"]
    open(path("empty.log"), "w").close()
    cases = [
        (emulate + ["--data-bitrate", "0"], "--data-bitrate"),
        ([vimu, "emulate", "--config", path("bitrate.yaml")], "data_bitrate"),
        (emulate[:-2] + ["--duration", "-1"], "--duration"),
        (emulate[:-2] + ["--count", "-1"], "--count"),
        ([vimu, "calibrate", "--duration", "-1"], "--duration"),
        ([vimu, "demo", "--duration", "nan"], "--duration"),
        ([vimu, "synth", "--course", "--camera-rate", "1e9", "--output", path("s")], "--camera-rate"),
        ([vimu, "host", "--link", "candump:/dev/null", "--sync", "nan"], "--sync"),
        ([vimu, "host", "--link", "candump:" + path("empty.log"), "--quiet", "--log-dir", path("h0"), "--alarm",
          "gyro_n>nan"], "not a finite number"),
        ([vimu, "host", "--link", "candump:/dev/null", "--initial-pose", "0,0,0,nan,0,0,0"], "--initial-pose"),
        ([vimu, "allan", "/dev/null", "--overlap", "99999999999"], "--overlap"),
    ]
    for args, expect in cases:
        code, _, err = run(args, timeout=10)
        check(refused(code, err, expect), f"{' '.join(args[1:])[:70]}: refused naming {expect} (exit {code}: {err.strip()[:80]!r})")


def candump_inputs(vimu, path):
    log = path("pattern.log")
    subprocess.run([vimu, "pattern", "-n", "1000", "-o", log], check=True)
    lines = open(log).read().splitlines()
    # An error frame and remote frames in the middle, as candump -L -e writes them.
    odd = lines[:400] + ["(1.000000) vcan0 20000080#0000000000000000", "(1.000001) vcan0 100#R",
                         "(1.000002) vcan0 105#R8"] + lines[400:]
    with open(path("odd.log"), "w") as f:
        f.write("\n".join(odd) + "\n")
    code, out, err = run([vimu, "decode", "--format", "csv", "--summary-json", path("odd.json"), path("odd.log")])
    rows = out.strip().splitlines()[1:]
    summary = json.load(open(path("odd.json"))) if code == 0 else {}
    lines_seen = summary.get("lines", {})
    check(code == 0 and len(rows) == 1000 and lines_seen.get("error_frames") == 1 and lines_seen.get("remote_frames") == 2,
          f"decode: error frame and RTR lines counted, all 1000 samples decoded (exit {code}, {len(rows)} rows, "
          f"{lines_seen})")
    code, _, err = run([vimu, "host", "--link", "candump:" + path("odd.log"), "--quiet", "--log-dir", path("odd_host"),
                        "--status", path("odd_status.jsonl")])
    imu_rows = sum(1 for line in open(path("odd_host/imu0.csv")) if not line.startswith("#")) if code == 0 else 0
    check(code == 0 and imu_rows == 1000, f"host: an error frame line is not fatal, 1000 samples logged (exit {code}, {imu_rows})")
    code, _, err = run([vimu, "allan", path("odd.log"), "--format", "candump", "--json", path("odd_allan.json")])
    check(code == 0 and "remote (RTR) and 1 error frames counted" in err, f"allan: odd candump lines counted ({err.strip()[-90:]!r})")


def host_outputs(vimu, path):
    """--status is written once a second whatever --sync is; the TUM header names the start."""
    import time
    log = open(path("pattern.log")).read().splitlines()
    process = subprocess.Popen([vimu, "host", "--link", "candump:-", "--quiet", "--log-dir", path("slow"), "--sync", "60",
                                "--status", path("slow_status.jsonl"), "--initial-pose", "1,2,3,1,0,0,0"],
                               stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    process.stdin.write("\n".join(log[:300]) + "\n")
    process.stdin.flush()
    time.sleep(3.5)
    lines = sum(1 for line in open(path("slow_status.jsonl")) if line.strip()) if os.path.exists(path("slow_status.jsonl")) else 0
    process.stdin.close()
    process.wait(timeout=30)
    check(lines >= 2, f"--status with --sync 60: {lines} status lines on disk after 3.5 s (once a second, not at the sync cadence)")
    header = open(path("slow/trajectory0.tum")).readline() if os.path.exists(path("slow/trajectory0.tum")) else ""
    check("initial state" in header and "static alignment" not in header,
          f"the TUM header names the given initial pose, not a static alignment: {header.strip()[:100]!r}")


def refused_inputs(vimu, path):
    os.makedirs(path("a_dir"), exist_ok=True)
    synth = [vimu, "synth", "--course", "--duration", "12", "--camera-rate", "0", "--output", path("ds")]
    subprocess.run(synth, check=True, capture_output=True)
    cases = [
        (["host", "--link", "candump:" + path("a_dir"), "--quiet", "--log-dir", path("h1")], "directory"),
        (["emulate", "--fast", "--count", "10", "--link", "candump:/dev/null", "--motion", "feed:" + path("a_dir")], "directory"),
        (["host", "--link", "candump:/dev/zero", "--quiet", "--log-dir", path("h2")], "device"),
        (["emulate", "--fast", "--count", "10", "--link", "candump:/dev/null", "--motion", "feed:/dev/zero"], "device"),
        (["allan", "/dev/zero"], "device"),
        (["decode", "/dev/zero"], "device"),
        (["synth", "/dev/zero", "--output", path("s1")], "device"),
        (["integrate", "--imu", "/dev/zero", "--groundtruth", path("ds/mav0/state_groundtruth_estimate0/data.csv"),
          "--output", path("i1")], "device"),
        (["decode", path("missing.log")], "No such file"),
    ]
    for args, expect in cases:
        code, _, err = run([vimu] + args, timeout=10)
        check(refused(code, err, expect), f"{' '.join(args[:3])}: refused naming '{expect}' (exit {code}: {err.strip()[:90]!r})")
    # An endless line (no newline in 1 MB) and a NUL byte inside a time stamp.
    with open(path("endless.csv"), "w") as f:
        f.write("1" * 1_000_000)
    code, _, err = run([vimu, "allan", path("endless.csv")], timeout=10)
    check(refused(code, err, "line longer than"), f"allan: a 1 MB line is refused ({err.strip()[:90]!r})")
    imu = open(path("ds/mav0/imu0/data.csv")).read().splitlines()
    nul = imu[:100] + [imu[100][:5] + "\0" + imu[100][5:]] + imu[101:]
    with open(path("nul.csv"), "w") as f:
        f.write("\n".join(nul) + "\n")
    code, _, err = run([vimu, "allan", path("nul.csv")], timeout=10)
    check(refused(code, err, "NUL byte") and "nul.csv:101:" in err, f"allan: a NUL byte in a time stamp is refused at its line ({err.strip()[:90]!r})")
    log = open(path("pattern.log")).read().splitlines()
    with open(path("nul.log"), "w") as f:
        f.write("\n".join(log[:10] + [log[10][:3] + "\0" + log[10][3:]] + log[11:]) + "\n")
    code, _, err = run([vimu, "decode", path("nul.log")], timeout=10)
    check(refused(code, err, "NUL byte"), f"decode: a NUL byte is refused ({err.strip()[:90]!r})")
    return imu


def torn_lines(vimu, path, imu):
    # A last line cut short that still parses ("...,9." of "...,9.81"): skipped and reported.
    header = [line for line in imu if line.startswith("#")]
    data = [line for line in imu if not line.startswith("#")]
    torn = data[:1999] + [data[1999][:-4]]
    with open(path("torn.csv"), "w") as f:
        f.write("\n".join(header + torn))  # no newline after the last line
    code, _, err = run([vimu, "allan", path("torn.csv"), "--json", path("torn.json")])
    samples = json.load(open(path("torn.json"))).get("samples") if code == 0 else None
    check(code == 0 and "torn last line skipped" in err and samples == 1999,
          f"allan: torn last line skipped and reported ({samples} samples)")
    code, _, err = run([vimu, "emulate", "--fast", "--link", "candump:" + path("feed.log"), "--motion", "feed:" + path("torn.csv"),
                        "--count", "5000", "--rate", "200"])
    sent = sum(1 for line in open(path("feed.log")) if "#" in line and line.split()[2].startswith("102#")) if code == 0 else 0
    check(code == 0 and "torn last line skipped" in err and sent == 1999, f"emulate feed: torn last line skipped ({sent} samples)")
    code, _, err = run([vimu, "integrate", "--imu", path("torn.csv"), "--groundtruth",
                        path("ds/mav0/state_groundtruth_estimate0/data.csv"), "--output", path("torn_int")])
    report = json.load(open(path("torn_int/report.json"))) if code == 0 else {}
    check(code == 0 and "torn last line skipped" in err and report.get("samples", 0) <= 1999,
          f"integrate: torn last line skipped ({report.get('samples')} samples)")


def gaps(vimu, path, imu):
    data = [line for line in imu if not line.startswith("#")]
    truth = path("ds/mav0/state_groundtruth_estimate0/data.csv")
    for name, shift_ns, expect in [("gap1s", 1_000_000_000, "cannot be integrated across"),
                                   ("jump100s", 100_000_000_000, "cannot be integrated across")]:
        rows = []
        for i, line in enumerate(data):
            fields = line.split(",")
            if i >= 150:
                fields[0] = str(int(fields[0]) + shift_ns)
            rows.append(",".join(fields))
        with open(path(name + ".csv"), "w") as f:
            f.write("\n".join(rows) + "\n")
        code, _, err = run([vimu, "integrate", "--imu", path(name + ".csv"), "--groundtruth", truth, "--output", path(name)])
        check(refused(code, err, expect), f"integrate: a {name} is refused, not hidden ({err.strip()[:110]!r})")


def hostile_names(vimu, path):
    names = ["gt\"quote\\x.txt", "run: 2.txt", "co:lon 'apos'.txt", "new\nline.txt", "nön-ASCII ü 東京.txt"]
    truth = path("ds/mav0/state_groundtruth_estimate0/data.csv")
    for index, name in enumerate(names):
        folder = path(f"names{index}")
        os.makedirs(folder, exist_ok=True)
        trajectory = os.path.join(folder, name)
        with open(truth) as src, open(trajectory, "w") as dst:
            dst.write(src.read())
        report = os.path.join(folder, "report " + name + ".json")
        out = os.path.join(folder, "data set " + name)
        code, _, err = run([vimu, "synth", trajectory, "--output", out, "--report-json", report, "--camera-rate", "10"])
        try:
            parsed = json.load(open(report))
            yaml_imu = yaml.safe_load(open(os.path.join(out, "mav0/imu0/sensor.yaml")))
            yaml_cam = yaml.safe_load(open(os.path.join(out, "mav0/cam0/sensor.yaml")))
            ok = (code == 0 and parsed["source"] == trajectory and os.path.basename(name) in yaml_imu["comment"]
                  and yaml_cam["rate_hz"] == 10 and len(yaml_imu["T_BS"]["data"]) == 16)
        except Exception as error:  # noqa: BLE001 - any parse failure is the failure under test
            ok = False
            err += f" ({error})"
        check(ok, f"synth {name!r}: report JSON and both sensor.yaml parse back with the name ({err.strip()[:80]!r})")

        # A static record (the noise terms are identified there), as a candump log under the name.
        static_log = os.path.join(folder, "static " + name + ".log")
        subprocess.run([vimu, "emulate", "--fast", "--duration", "300", "--link", "candump:" + static_log],
                       check=True, capture_output=True)
        files = {k: os.path.join(folder, f"{k} {name}") for k in ("json", "kalibr", "vins", "openvins")}
        code, _, err = run([vimu, "allan", static_log, "--json", files["json"], "--kalibr", files["kalibr"], "--vins",
                            files["vins"], "--openvins", files["openvins"]])
        try:
            json.load(open(files["json"]))
            kalibr = yaml.safe_load(open(files["kalibr"]))
            # VINS/OpenVINS files start with OpenCV's "%YAML:1.0", which PyYAML does not take.
            vins = yaml.safe_load("".join(open(files["vins"]).read().split("\n", 1)[1:]))
            openvins = yaml.safe_load("".join(open(files["openvins"]).read().split("\n", 1)[1:]))
            ok = code == 0 and "gyroscope_noise_density" in kalibr and "gyr_n" in vins and "imu0" in openvins
        except Exception as error:  # noqa: BLE001
            ok = False
            err += f" ({error})"
        check(ok, f"allan outputs under {name!r} parse back ({err.strip()[:80]!r})")

        integration = os.path.join(folder, "integration " + name)
        code, _, err = run([vimu, "integrate", out, "--output", integration])
        try:
            ok = code == 0 and json.load(open(os.path.join(integration, "report.json")))["samples"] > 0
        except Exception as error:  # noqa: BLE001
            ok = False
            err += f" ({error})"
        check(ok, f"integrate under {name!r}: report.json parses ({err.strip()[:80]!r})")

        log = os.path.join(folder, "frames " + name + ".log")
        emulate_report = os.path.join(folder, "emulate " + name + ".json")
        code, _, err = run([vimu, "emulate", "--fast", "--count", "100", "--link", "candump:" + log, "--report-json",
                            emulate_report])
        try:
            parsed = json.load(open(emulate_report))
            ok = code == 0 and parsed["samples"] == 100 and name in parsed["link"]
        except Exception as error:  # noqa: BLE001
            ok = False
            err += f" ({error})"
        summary = os.path.join(folder, "summary " + name + ".json")
        code2, decoded, _ = run([vimu, "decode", "--format", "csv", "--summary-json", summary, log])
        try:
            ok = ok and code2 == 0 and len(list(csv.reader(io.StringIO(decoded)))) == 101 and "0" in json.load(open(summary))["nodes"]
        except Exception as error:  # noqa: BLE001
            ok = False
            err += f" ({error})"
        check(ok, f"emulate and decode under {name!r}: report, log and summary read back ({err.strip()[:80]!r})")

        host_dir = os.path.join(folder, "host " + name)
        status = os.path.join(folder, "status " + name + ".jsonl")
        code, _, err = run([vimu, "host", "--link", "candump:" + log, "--quiet", "--log-dir", host_dir, "--status", status])
        try:
            statuses = [json.loads(line) for line in open(status) if line.strip()]
            rows = list(csv.reader(line for line in open(os.path.join(host_dir, "imu0.csv")) if not line.startswith("#")))
            ok = code == 0 and statuses and statuses[-1]["samples"] == 100 and len(rows) == 100
        except Exception as error:  # noqa: BLE001
            ok = False
            err += f" ({error})"
        check(ok, f"host under {name!r}: status lines and imu0.csv read back ({err.strip()[:80]!r})")

        png = os.path.join(folder, "plot " + name + ".png")
        code, _, err = run([vimu, "plot", "allan", files["json"], png])
        with open(png, "rb") if os.path.exists(png) else io.BytesIO() as f:
            magic = f.read(8)
        check(code == 0 and magic == b"\x89PNG\r\n\x1a\n", f"plot under {name!r}: a PNG (argument vector, no shell) ({err.strip()[:80]!r})")


def children_of(pid):
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as f:
            return [int(x) for x in f.read().split()]
    except OSError:
        return []


def alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


def killed_demo(vimu, path):
    """A vimu demo killed with SIGKILL (a CI timeout, an OOM kill) takes its emulator and host
    with it, instead of leaving them on the pty until their --duration (60 s here) ends."""
    demo = subprocess.Popen([vimu, "demo", "--out", path("killed-demo"), "--duration", "60"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 30
        children = []
        while time.monotonic() < deadline and len(children) < 2:  # the pty emulator and the host
            time.sleep(0.2)
            children = children_of(demo.pid)
        demo.kill()
        demo.wait()
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and any(alive(c) for c in children):
            time.sleep(0.2)
        left = [c for c in children if alive(c)]
        check(len(children) == 2 and not left,
              f"a SIGKILLed vimu demo leaves none of its {len(children)} children running within 10 s (left: {left})")
    finally:
        try:
            os.killpg(demo.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def main():
    vimu = sys.argv[1]
    with tempfile.TemporaryDirectory() as work:
        def path(name):
            return os.path.join(work, name)

        measured_numbers(vimu, path)
        candump_inputs(vimu, path)
        host_outputs(vimu, path)
        imu = refused_inputs(vimu, path)
        torn_lines(vimu, path, imu)
        gaps(vimu, path, imu)
        hostile_names(vimu, path)
        killed_demo(vimu, path)
    return finish()


if __name__ == "__main__":
    sys.exit(main())
