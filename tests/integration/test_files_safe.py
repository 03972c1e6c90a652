#!/usr/bin/env python3
"""The user's files are safe: an output that is one of the command's inputs (the same file by
device and inode, however spelt: ./, a symbolic link, a log folder's own file) is refused with
the input untouched; a host log folder holding an earlier session is refused, and --force
replaces that session whole (no file of it left beside the new one); past a file-size limit
(ulimit -f) every command says which file and exits 1 instead of dying by SIGXFSZ, its
line-based files (and a COBS stream) cut back to a whole record; a report,
DBC or YAML output (decode, dbc, allan, emulate's report) that cannot be written whole leaves the file it would replace as it was (no
partial file, no temporary left), and a device such as /dev/null is written, not replaced. The
witnesses are the files' bytes before and after and the exit codes.

Usage: test_files_safe.py VIMU"""
import hashlib
import os
import resource
import shutil
import subprocess
import sys
import tempfile

from vimu_check import check, finish

WORK = tempfile.mkdtemp(prefix="vimu-files-safe-")


def run(args, limit_kib=None):
    def limit():
        if limit_kib is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit_kib * 1024, limit_kib * 1024))
    return subprocess.run(args, capture_output=True, text=True, cwd=WORK, preexec_fn=limit)


def digest(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest() if os.path.exists(path) else None


def outputs_over_inputs(vimu, log):
    os.symlink(log, os.path.join(WORK, "link.log"))
    cases = [
        ("decode --summary-json = input", [vimu, "decode", log, "-q", "--summary-json", log], log),
        ("decode --summary-json = ./input", [vimu, "decode", log, "-q", "--summary-json", "./" + os.path.basename(log)], log),
        ("decode --summary-json = a link to the input", [vimu, "decode", log, "-q", "--summary-json", "link.log"], log),
        ("allan --json = input", [vimu, "allan", log, "--json", log], log),
        ("allan --plot = input", [vimu, "allan", log, "--plot", log], log),
    ]
    feed = os.path.join(WORK, "feed.csv")
    with open(feed, "w") as f:
        f.write("#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],"
                "a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n")
        for k in range(400):
            f.write(f"{k * 5000000},0,0,0,0,0,9.81\n")
    cases += [("emulate --truth = the motion feed", [vimu, "emulate", "--fast", "--motion", "feed:" + feed, "--truth", feed,
                                                     "--link", "candump:" + os.path.join(WORK, "e.log")], feed),
              ("emulate candump log = the motion feed", [vimu, "emulate", "--fast", "--motion", "feed:" + feed, "--link", "candump:" + feed], feed)]
    ds, out = os.path.join(WORK, "int_ds"), os.path.join(WORK, "int_out")
    run([vimu, "synth", "--course", "--duration", "2", "--camera-rate", "0", "--output", ds])
    run([vimu, "integrate", ds, "--output", out])
    cases.append(("integrate --groundtruth = its own groundtruth.tum output",
                  [vimu, "integrate", "--imu", os.path.join(ds, "mav0", "imu0", "data.csv"), "--groundtruth",
                   os.path.join(out, "groundtruth.tum"), "--output", out], os.path.join(out, "groundtruth.tum")))
    profile = os.path.join(WORK, "profile.yaml")
    with open(profile, "w") as f:
        f.write("vimu_profile: 1\nname: p\nrate_hz: 100\ngyro:\n  output_lsb: 0\n  all:\n    white_noise_density: 0.002\n"
                "accel:\n  output_lsb: 0\n  all:\n    white_noise_density: 0.02\n")
    cases.append(("calibrate --json = its --profile-file", [vimu, "calibrate", "--duration", "20", "--profile-file", profile,
                                                            "--json", profile], profile))
    for name, args, protected in cases:
        before = digest(protected)
        result = run(args)
        check(result.returncode == 1 and "would destroy the input" in result.stderr and digest(protected) == before,
              f"{name}: refused, the input untouched -> {result.stderr.strip()[-100:]}")


def host_sessions(vimu, log, node3_log):
    folder = os.path.join(WORK, "hh")
    os.makedirs(folder)
    recording = os.path.join(folder, "frames.log")
    shutil.copy(log, recording)
    before = digest(recording)
    result = run([vimu, "host", "--link", "candump:" + recording, "--log-dir", folder])
    check(result.returncode == 1 and "session file frames.log" in result.stderr and digest(recording) == before,
          f"host replaying hh/frames.log into hh: refused, the recording intact -> {result.stderr.strip()[-90:]}")
    result = run([vimu, "host", "--link", "candump:" + recording, "--log-dir", folder, "--force"])
    check(result.returncode == 1 and digest(recording) == before, "... and so with --force")
    session = os.path.join(WORK, "session")
    first = run([vimu, "host", "--link", "candump:" + log, "--log-dir", session])
    files = sorted(os.listdir(session))
    digests = {name: digest(os.path.join(session, name)) for name in files}
    second = run([vimu, "host", "--link", "candump:" + node3_log, "--log-dir", session])
    check(first.returncode == 0 and second.returncode == 1 and "holds an earlier session" in second.stderr
          and {name: digest(os.path.join(session, name)) for name in sorted(os.listdir(session))} == digests,
          f"a second host run into the same --log-dir: refused, the first session untouched -> {second.stderr.strip()[-90:]}")
    third = run([vimu, "host", "--link", "candump:" + node3_log, "--log-dir", session, "--force"])
    now = sorted(os.listdir(session))
    check(third.returncode == 0 and "imu3.csv" in now and "imu0.csv" not in now,
          f"--force replaces the session whole (now {now})")


def dataset_folders(vimu):
    ds = os.path.join(WORK, "ds")
    first = run([vimu, "synth", "--course", "--duration", "1", "--camera-rate", "0", "--output", ds])
    stray = os.path.join(ds, "mav0", "stray.txt")
    open(stray, "w").close()
    truth = os.path.join(ds, "mav0", "state_groundtruth_estimate0", "data.csv")
    before = digest(truth)
    second = run([vimu, "synth", "--course", "--duration", "2", "--camera-rate", "0", "--output", ds])
    check(first.returncode == 0 and second.returncode == 1 and "is not empty" in second.stderr and digest(truth) == before,
          f"synth into a folder with an earlier dataset: refused, the dataset untouched -> {second.stderr.strip()[-90:]}")
    forced = run([vimu, "synth", "--course", "--duration", "2", "--camera-rate", "0", "--output", ds, "--force"])
    check(forced.returncode == 0 and not os.path.exists(stray) and digest(truth) != before,
          "synth --force replaces the dataset whole (no file of the earlier one left)")
    result = run([vimu, "synth", truth, "--output", ds, "--force"])
    check(result.returncode == 1 and "is inside --output" in result.stderr and os.path.exists(truth),
          f"synth --force with its trajectory inside --output: refused -> {result.stderr.strip()[-80:]}")
    other = os.path.join(WORK, "notes")
    os.makedirs(other)
    open(os.path.join(other, "mine.txt"), "w").close()
    result = run([vimu, "synth", "--course", "--duration", "1", "--camera-rate", "0", "--output", other, "--force"])
    check(result.returncode == 1 and os.path.exists(os.path.join(other, "mine.txt")),
          f"synth --force into a folder that holds no dataset: refused, untouched -> {result.stderr.strip()[-80:]}")


def size_limit(vimu, log):
    for name, args in (("emulate", ["emulate", "--fast", "--count", "100000", "--link", "candump:e.log"]),
                       ("pattern", ["pattern", "-n", "100000", "-o", "p.log"]),
                       ("decode", ["decode", log, "--format", "csv"]),
                       ("synth", ["synth", "--course", "--duration", "20", "--output", "ds_limited"]),
                       ("host", ["host", "--link", "candump:" + log, "--log-dir", "limited"]),
                       ("calibrate", ["calibrate", "--duration", "600", "--out-dir", "cal"])):
        out = os.path.join(WORK, f"{name}.stdout")
        with open(out, "w") as stdout:
            result = subprocess.run([vimu] + args, stdout=stdout, stderr=subprocess.PIPE, text=True, cwd=WORK,
                                    preexec_fn=lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (100 * 1024, 100 * 1024)))
        named = "cannot write" in result.stderr.lower() or "write failed" in result.stderr
        check(result.returncode == 1 and named,
              f"{name} past ulimit -f 100: exit {result.returncode} with the file named -> {result.stderr.strip()[-90:]}")
        # Every line-based file it wrote ends with a whole line (a reader never meets a torn row).
        texts = written_text_files(WORK, out, args)
        torn = [path for path in texts if not open(path, "rb").read().endswith(b"\n")]
        check(texts and not torn, f"{name} past ulimit -f 100: {len(texts)} text files, cut back to a whole line (torn: {torn})")
    with open(os.path.join(WORK, "serial.stdout"), "wb") as stdout:
        result = subprocess.run([vimu, "pattern", "-n", "100000", "--encoding", "serial"], stdout=stdout, stderr=subprocess.PIPE,
                                cwd=WORK, preexec_fn=lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (100 * 1024, 100 * 1024)))
    packets = open(os.path.join(WORK, "serial.stdout"), "rb").read()
    check(result.returncode == 1 and 90 * 1024 < len(packets) and packets.endswith(b"\0"),
          f"pattern --encoding serial past ulimit -f 100: {len(packets)} bytes, cut after a whole COBS packet "
          f"(ends in 0: {packets.endswith(bytes(1))})")


def written_text_files(work, stdout_path, args):
    """The line-based files a size-limited run left: its standard output and each .log, .csv or
    .tum under the output it was given."""
    paths = [stdout_path]
    for arg in args:
        if os.path.isabs(arg):  # an input
            continue
        target = os.path.join(work, arg)
        if arg.endswith(".log") and os.path.isfile(target) and "candump:" not in arg:
            paths.append(target)
        elif os.path.isdir(target) and arg not in (".",):
            paths += [os.path.join(root, f) for root, _, files in os.walk(target) for f in files
                      if f.endswith((".log", ".csv", ".tum"))]
        elif arg.startswith("candump:") and os.path.isfile(os.path.join(work, arg[8:])) and not os.path.isabs(arg[8:]):
            paths.append(os.path.join(work, arg[8:]))
    return [path for path in paths if os.path.getsize(path) > 0]


def whole_or_nothing(vimu, log):
    big = os.path.join(WORK, "big.log")
    run([vimu, "emulate", "--fast", "--count", "2000", "--node", "0", "--link", "candump:" + big])
    for name, args, output in (("dbc -o", ["dbc", "-o", "kept.dbc"], "kept.dbc"),
                               ("decode --summary-json", ["decode", "-q", big, "--summary-json", "kept.json"], "kept.json"),
                               ("allan --json", ["allan", big, "--json", "kept-allan.json"],
                                "kept-allan.json"),
                               ("emulate --report-json", ["emulate", "--fast", "--count", "10", "--link", "candump:/dev/null",
                                                          "--report-json", "kept-report.json"], "kept-report.json")):
        path = os.path.join(WORK, output)
        with open(path, "w") as f:
            f.write("the user's own file\n")
        before = digest(path)
        limited = run([vimu] + args, limit_kib=1)
        leftovers = [f for f in os.listdir(WORK) if ".vimu-tmp-" in f]
        check(limited.returncode == 1 and "cannot write" in limited.stderr and digest(path) == before and not leftovers,
              f"{name} past ulimit -f 1: exit {limited.returncode}, the file it would replace unchanged "
              f"({digest(path) == before}), temporaries left {leftovers}: {limited.stderr.strip()[-70:]}")
        done = run([vimu] + args)
        check(done.returncode == 0 and digest(path) != before and os.path.getsize(path) > 1024,
              f"{name}: replaced whole when it can be written ({os.path.getsize(path)} bytes)")
    null = run([vimu, "dbc", "-o", "/dev/null"])
    check(null.returncode == 0 and os.path.exists("/dev/null") and not os.path.isfile("/dev/null"),
          "dbc -o /dev/null: written, the device left a device")


def main():
    vimu = os.path.abspath(sys.argv[1])
    try:
        log, node3_log = os.path.join(WORK, "static.log"), os.path.join(WORK, "node3.log")
        run([vimu, "emulate", "--fast", "--count", "4000", "--link", "candump:" + log])
        run([vimu, "emulate", "--fast", "--count", "4000", "--node", "3", "--link", "candump:" + node3_log])
        outputs_over_inputs(vimu, log)
        host_sessions(vimu, log, node3_log)
        dataset_folders(vimu)
        size_limit(vimu, log)
        whole_or_nothing(vimu, log)
    finally:
        shutil.rmtree(WORK, ignore_errors=True)
    return finish()


if __name__ == "__main__":
    sys.exit(main())
