#!/usr/bin/env python3
"""The firmware on a Cortex-M4 under qemu, against the x86 build.

- tools/mcu.sh's UART stream decodes (vimu decode --serial) to the same samples, bit for bit
  (sensor time, every axis, temperature, status), as `vimu emulate --fast` on x86 for the same
  settings: course and static motion, every built-in profile; byte-identical to the x86
  native_sim board with the compiler's __int128 and with the portable one.
- The image: sizes within the linker script's regions (arm-none-eabi-size), the stack bound
  from the call graph (stack_bound.py) within the stack region and above the measured high
  water; no float or heap symbol (the link check), and that check refuses a file using double.
- Live: the image paced by SysTick on a pty, `vimu host --link serial:` receiving it for 30 s
  (6000 samples), nothing lost.
- A reader that falls behind (one read per 0.3 s): every byte the image sent still reaches it
  at the end (a pty that closes discards what its reader has not read).
Prints the budget against the issue's goals (flash 32 KiB, RAM 8 KiB, stack 1 KiB) without
failing on them: the goals are tracked in docs/firmware.md.

Usage: test_mcu.py VIMU NATIVE_SIM NATIVE_SIM_PORTABLE PROJECT_ROOT [--quick]
Exit 77 (skipped) when arm-none-eabi-g++ or qemu-system-arm is missing."""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "integration"))
from vimu_check import check, finish  # noqa: E402


def run(command, **kwargs):
    if "stdout" in kwargs:
        return subprocess.run(command, stderr=subprocess.PIPE, **kwargs)
    return subprocess.run(command, capture_output=True, **kwargs)


def decode_csv(vimu, args, data):
    result = run([vimu, "decode", "--format", "csv", *args, "-"], input=data)
    return result.stdout if result.returncode == 0 else b"decode failed: " + result.stderr


def compare_with_x86(vimu, sim, sim_portable, mcu, work, profile, motion, seed, count):
    settings = [f"profile={profile}", f"motion={motion}", f"seed={seed}", f"count={count}"]
    image = run([mcu, "--count", str(count), "--seed", str(seed), "--motion", motion, "--profile", profile])
    native = run([sim, *settings]).stdout
    portable = run([sim_portable, *settings]).stdout
    log = os.path.join(work, f"emulate-{profile}-{motion}.log")
    emulate = run([vimu, "emulate", "--fast", "--count", str(count), "--seed", str(seed), "--motion", motion,
                   "--profile", profile, "--link", f"candump-fd:{log}"])
    reference = decode_csv(vimu, [], open(log, "rb").read()) if emulate.returncode == 0 else b"emulate failed"
    from_mcu = decode_csv(vimu, ["--serial"], image.stdout)
    rows = from_mcu.count(b"\n") - 1
    check(image.returncode == 0 and rows == count and from_mcu == reference,
          f"{profile} {motion} seed {seed}: {rows} samples from the Cortex-M4 decode to the x86 emulator's, bit for bit")
    check(image.stdout == native == portable,
          f"{profile} {motion}: UART bytes = x86 native_sim (__int128) = x86 native_sim (portable): "
          f"{len(image.stdout)} / {len(native)} / {len(portable)} bytes")


def region_lengths(linker_script):
    text = open(linker_script).read()
    lengths = {}
    for name, value, unit in re.findall(r"(\w+) \([a-z]+\)\s*: ORIGIN = \w+, LENGTH = (\d+)([KM]?)", text):
        lengths[name] = int(value) * {"": 1, "K": 1024, "M": 1 << 20}[unit]
    stack = re.search(r"STACK_SIZE = (\d+)(K?);", text)
    lengths["STACK"] = int(stack.group(1)) * (1024 if stack.group(2) else 1)
    return lengths


def check_image(root, build, elf):
    sizes = run(["arm-none-eabi-size", "-A", elf], text=True).stdout
    section = {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\.\S+)\s+(\d+)", sizes, re.M)}
    flash = section.get(".text", 0) + section.get(".ARM.exidx", 0) + section.get(".init_array", 0) + section.get(".data", 0)
    ram = section.get(".data", 0) + section.get(".bss", 0) + section.get(".stack", 0)
    regions = region_lengths(os.path.join(root, "boards", "mps2_an386", "mps2_an386.ld"))
    check(flash <= regions["FLASH"] and ram <= regions["RAM"],
          f"image: flash {flash} B of {regions['FLASH']}, RAM {ram} B of {regions['RAM']} (stack {regions['STACK']})")
    bound = run([sys.executable, os.path.join(root, "boards", "mps2_an386", "stack_bound.py"), build, elf,
                 "--limit", str(regions["STACK"])], text=True)
    worst = re.search(r"worst case (\d+) bytes", bound.stdout)
    worst_bytes = int(worst.group(1)) if worst else None
    check(bound.returncode == 0 and worst_bytes is not None,
          f"stack bound from the call graph: {worst_bytes} B within the {regions['STACK']} B stack {bound.stderr.strip()}")
    print(f"     goals: flash <= 32768 B: {flash} ({'met' if flash <= 32768 else 'NOT met'}); "
          f"RAM <= 8192 B: {ram} ({'met' if ram <= 8192 else 'NOT met'}); "
          f"stack <= 1024 B: {worst_bytes} ({'met' if worst_bytes is not None and worst_bytes <= 1024 else 'NOT met'})")
    return worst_bytes


def check_float_guard(root, work):
    """The link check refuses an object that uses double (built as the image is: soft float)."""
    obj = os.path.join(work, "uses_double.o")
    compiled = run(["arm-none-eabi-g++", "-std=c++20", "-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=soft", "-Os", "-c",
                    os.path.join(root, "tests", "guard", "uses_double.cpp"), "-o", obj])
    guard = run(["cmake", "-DNM=arm-none-eabi-nm", f"-DELF={obj}", "-P",
                 os.path.join(root, "boards", "mps2_an386", "check_image.cmake")], text=True)
    check(compiled.returncode == 0 and guard.returncode != 0 and "__aeabi_d" in guard.stderr,
          "the ARM float guard refuses a file using double: " + (guard.stderr.strip().splitlines() or ["(no message)"])[-1][:160])


def start_paced_image(mcu, count, seed, what):
    """tools/mcu.sh --link pty: the image and its pty's path, or (None, None) with a failed check."""
    image = subprocess.Popen([mcu, "--link", "pty", "--count", str(count), "--motion", "course", "--seed", str(seed)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = image.stdout.readline().split()
    if len(line) != 2 or line[0] != "pty":
        image.kill()
        check(False, f"{what}: tools/mcu.sh --link pty named no pty ({line})")
        return None, None
    return image, line[1]


def live_pty(vimu, mcu, work, seconds):
    count = 200 * seconds
    folder = os.path.join(work, "live")
    image, pty = start_paced_image(mcu, count, 5, "live")
    if image is None:
        return
    started = time.monotonic()
    host = run([vimu, "host", "--link", "serial:" + pty, "--exit-on-hangup", "--log-dir", folder, "-q",
                "--status", os.path.join(folder, "status.jsonl")], text=True, timeout=seconds + 120)
    elapsed = time.monotonic() - started
    image.wait(timeout=30)
    stderr = image.stderr.read()
    last = [json.loads(x) for x in open(os.path.join(folder, "status.jsonl")) if '"node"' in x][-1]
    rows = sum(1 for x in open(os.path.join(folder, "imu0.csv")) if not x.startswith("#"))
    check(host.returncode == 0 and image.returncode == 0 and last["samples"] == count == rows and last["lost"] == 0 and
          last["incomplete"] == 0, f"live: the qemu firmware on a pty, vimu host received {last['samples']} of {count} samples "
          f"in {elapsed:.1f} s, {last['lost']} lost, {last['incomplete']} incomplete ({stderr.strip().splitlines()[-1]})")


def late_reader_pty(vimu, mcu, work):
    count = 400  # 2 s at 200 Hz, more than the pty's 4 KiB queue holds
    image, pty = start_paced_image(mcu, count, 8, "late reader")
    if image is None:
        return
    reader = os.open(pty, os.O_RDONLY | os.O_NOCTTY)
    subprocess.run(["stty", "raw", "-echo"], stdin=reader, check=False)
    # A slow reader (one read per 0.3 s: slower than the stream, so the image waits on the full
    # queue) is asleep when the last byte goes in.
    data = bytearray()
    while True:
        time.sleep(0.3)
        try:
            chunk = os.read(reader, 65536)
        except OSError:
            break
        if not chunk:
            break
        data += chunk
    os.close(reader)
    image.wait(timeout=60)
    reference = run([mcu, "--count", str(count), "--motion", "course", "--seed", "8"]).stdout
    rows = decode_csv(vimu, ["--serial"], bytes(data)).count(b"\n") - 1
    check(image.returncode == 0 and bytes(data) == reference and rows == count,
          f"late reader on the pty: {len(data)} of {len(reference)} bytes ({rows} of {count} samples) after the stream ended")


def main():
    vimu, sim, sim_portable, root = sys.argv[1:5]
    quick = "--quick" in sys.argv
    for tool in ("arm-none-eabi-g++", "arm-none-eabi-size", "qemu-system-arm"):
        if shutil.which(tool) is None:
            print(f"skipped: {tool} is missing (tools/install-deps.sh installs the MCU toolchain)")
            return 77
    mcu = os.path.join(root, "tools", "mcu.sh")
    built = run([mcu, "--count", "1"])  # builds the image (build/mcu-cortex-m4)
    check(built.returncode == 0, "tools/mcu.sh builds and runs the image " + built.stderr.decode().strip().splitlines()[0])
    if built.returncode != 0:
        print(built.stderr.decode())
        return 1
    work = tempfile.mkdtemp(prefix="vimu-mcu-")
    compare_with_x86(vimu, sim, sim_portable, mcu, work, "course", "course", 11, 20000)
    compare_with_x86(vimu, sim, sim_portable, mcu, work, "course", "static", 11, 20000)
    for profile in ("euroc-adis16448", "icm-42688-p", "bmi088"):
        for motion in ("static", "course"):
            compare_with_x86(vimu, sim, sim_portable, mcu, work, profile, motion, 3, 2000)
    # Every error term on (the benchmark workload): vimu emulate has no such switch, so against
    # the x86 board with both arithmetic paths.
    settings = ["profile=course", "motion=course", "seed=7", "count=4000", "errors=all"]
    image = run([mcu, "--count", "4000", "--seed", "7", "--motion", "course", "--errors", "all"])
    native, portable = run([sim, *settings]).stdout, run([sim_portable, *settings]).stdout
    check(image.returncode == 0 and len(native) > 0 and image.stdout == native == portable,
          f"errors=all course: UART bytes = x86 native_sim (__int128) = x86 native_sim (portable): {len(image.stdout)} bytes")
    build = os.path.join(root, "build", "mcu-cortex-m4")
    worst = check_image(root, build, os.path.join(build, "boards", "mps2_an386", "vimu_mcu_mps2_an386.elf"))
    report = run([mcu, "--count", "4000", "--motion", "course"]).stderr.decode()
    measured = re.search(r"stack_bytes=(\d+)", report)
    check(measured is not None and worst is not None and int(measured.group(1)) <= worst,
          f"measured stack high water {measured.group(1) if measured else '?'} B <= the bound {worst} B")
    check_float_guard(root, work)
    bad = run([mcu, "--count", "10", "--profile", "no-such"], text=True, stdout=subprocess.DEVNULL)
    check(bad.returncode == 2 and "profile=no-such" in bad.stderr, "bad settings: exit 2 naming the item: " +
          bad.stderr.strip().splitlines()[-1][:120])
    late_reader_pty(vimu, mcu, work)
    live_pty(vimu, mcu, work, 5 if quick else 30)
    shutil.rmtree(work, ignore_errors=True)
    return finish()


if __name__ == "__main__":
    sys.exit(main())
