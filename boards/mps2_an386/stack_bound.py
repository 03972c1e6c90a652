#!/usr/bin/env python3
"""Worst-case stack of the Cortex-M image, from the compiler's call graph.

GCC's -fcallgraph-info=su (set for the MCU build in cmake/VimuEmbedded.cmake) writes one .ci
file per object: each function's frame size and its direct calls. With link-time optimization
the code is generated at the link, and the .ci files are the link's (<ELF>.ltrans*.ci): then
only those are read (any per-object file in the build folder is from an older build). A call to
a name the call graphs do not describe but the ELF puts at the address of one they do (GCC's
identical-code folding makes one function an alias of another) takes that function's frame.
Library functions (libc, libgcc) have none; their frames and calls are read from the linked
ELF's disassembly (the entry's push / sub sp). Indirect calls (the settings table) are bounded
by the largest frame path among the functions whose address the image holds (a word of .text
or .rodata equal to a function's Thumb address: the tables and literal pools an indirect
call's target comes from). The bound is the deepest path from the reset handler plus the
deepest path of each exception handler that can interrupt it (SysTick, the fault handlers)
with its 32-byte exception frame. A recursion or a dynamic frame fails.

Usage: stack_bound.py BUILD_DIR ELF [--limit BYTES]
Prints the bound and the deepest path; exits 1 if it exceeds --limit or cannot be bounded."""
import glob
import os
import re
import subprocess
import sys

EXCEPTION_FRAME = 32  # r0-r3, r12, lr, pc, xpsr (no FPU context: soft float)
ROOT = "vimu_reset_handler"
HANDLERS = ["vimu_systick_handler", "vimu_hard_fault_handler"]


def call_graph_files(build, elf):
    linked = sorted(glob.glob(glob.escape(elf) + ".ltrans*.ci"))
    return linked or glob.glob(os.path.join(build, "**", "*.ci"), recursive=True)


def parse_call_graphs(build, elf):
    frames, calls = {}, {}
    node_re = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
    edge_re = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
    for path in call_graph_files(build, elf):
        text = open(path).read()
        for title, label in node_re.findall(text):
            size = re.search(r"\\n(\d+) bytes \((static|dynamic|dynamic,bounded)\)", label)
            if size is None:
                continue
            if size.group(2) != "static":
                raise SystemExit(f"stack_bound: {title}: a {size.group(2)} frame cannot be bounded")
            name = title.split(":")[-1]
            frames[name] = max(frames.get(name, 0), int(size.group(1)))
        for source, target in edge_re.findall(text):
            source_name = source.split(":")[-1]
            target_name = "__indirect_call" if target == "__indirect_call" else target.split(":")[-1]
            calls.setdefault(source_name, set()).add(target_name)
    return frames, calls


def register_count(register_list):
    """Registers in a push list such as "r4-r7, lr"."""
    number = {"sb": 9, "sl": 10, "fp": 11, "ip": 12, "sp": 13, "lr": 14, "pc": 15}
    index = lambda name: number[name] if name in number else int(name[1:])  # noqa: E731
    count = 0
    for part in register_list.split(","):
        first, _, last = part.strip().partition("-")
        count += index(last) - index(first) + 1 if last else 1
    return count


def disassembly(elf):
    return subprocess.run(["arm-none-eabi-objdump", "-d", "--no-show-raw-insn", elf], check=True, capture_output=True,
                          text=True).stdout


def parse_library(text, frames, calls):
    """Frames and calls of the functions the call graphs do not describe (libc, libgcc), from the
    image's disassembly."""
    for block in re.split(r"\n(?=[0-9a-f]{8} <)", text):
        head = re.match(r"[0-9a-f]{8} <([^>]+)>:", block)
        if head is None or head.group(1) in frames:
            continue
        name, size = head.group(1), 0
        for line in block.splitlines()[1:8]:  # the prologue
            push = re.search(r"\bpush(?:\.w)?\s+\{([^}]*)\}", line) or re.search(r"\bstmdb(?:\.w)?\s+sp!,\s*\{([^}]*)\}", line)
            if push:
                size += 4 * register_count(push.group(1))
            sub = re.search(r"\bsub(?:\.w)?\s+sp,\s*(?:sp,\s*)?#(\d+)", line)
            if sub:
                size += int(sub.group(1))
        frames[name] = size
        for target in re.findall(r"\bb(?:l|\.w|)\s+[0-9a-f]+ <([^>+]+)>", block):
            if target != name:
                calls.setdefault(name, set()).add(target)


def function_addresses(elf):
    symbols = subprocess.run(["arm-none-eabi-nm", elf], check=True, capture_output=True, text=True).stdout
    names_at = {}
    for line in symbols.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[1] in "tTwW":
            names_at.setdefault(int(parts[0], 16) & ~1, []).append(parts[2])
    return names_at


def address_taken(elf, code, names_at):
    """Functions whose Thumb address (bit 0 set) is a 4-byte-aligned word of .text or .rodata.
    An address can also be built in registers (movw/movt): then this set could miss a target, so
    an image with a movt is refused (-Os loads addresses from literal pools: the image has none)."""
    if re.search(r"\smovt(?:\.w)?\s", code):
        raise SystemExit("stack_bound: the image builds addresses with movt: indirect call targets cannot be bounded")
    dump = subprocess.run(["arm-none-eabi-objdump", "-s", "-j", ".text", "-j", ".rodata", elf], check=True,
                          capture_output=True, text=True).stdout
    taken = set()
    for line in dump.splitlines():
        row = re.match(r" ([0-9a-f]{4,8}) ((?:[0-9a-f]{8} ?){1,4})", line)
        if row is None or int(row.group(1), 16) % 4 != 0:
            continue
        for word in row.group(2).split():
            value = int.from_bytes(bytes.fromhex(word), "little")
            if value & 1 and (value & ~1) in names_at:
                taken.update(names_at[value & ~1])
    return taken


def resolve_aliases(names_at, frames, calls):
    """Names called but not described that share an address with a described function."""
    for names in names_at.values():
        described = [n for n in names if n in frames]
        for name in names:
            if name not in frames and described:
                frames[name] = frames[described[0]]
                calls.setdefault(name, set()).update(calls.get(described[0], set()))


def deepest(name, frames, calls, targets, memo, active):
    if name in memo:
        return memo[name]
    if name in active:
        raise SystemExit(f"stack_bound: recursion through {name} (active: {sorted(active)}): no static bound")
    active.add(name)
    if name == "__indirect_call":
        candidates = [n for n in sorted(targets) if n in frames and n not in active]
        best = max(((deepest(n, frames, calls, targets, memo, active)) for n in candidates), default=(0, []))
        result = (best[0], [name] + best[1])
    else:
        if name not in frames:
            raise SystemExit(f"stack_bound: {name} is called but neither the call graphs nor the ELF describe it")
        below = max((deepest(c, frames, calls, targets, memo, active) for c in calls.get(name, ())), default=(0, []))
        result = (frames[name] + below[0], [name] + below[1])
    active.discard(name)
    memo[name] = result
    return result


def main():
    args = sys.argv[1:]
    limit = None
    if "--limit" in args:
        i = args.index("--limit")
        limit = int(args[i + 1])
        del args[i:i + 2]
    build, elf = args
    frames, calls = parse_call_graphs(build, elf)
    code = disassembly(elf)
    parse_library(code, frames, calls)
    names_at = function_addresses(elf)
    resolve_aliases(names_at, frames, calls)
    targets = address_taken(elf, code, names_at)
    memo = {}
    total, path = deepest(ROOT, frames, calls, targets, memo, set())
    print(f"stack_bound: {ROOT}: {total} bytes: " + " > ".join(f"{n} ({frames.get(n, 0)})" for n in path))
    for handler in HANDLERS:
        size, handler_path = deepest(handler, frames, calls, targets, memo, set())
        print(f"stack_bound: {handler}: {size} + {EXCEPTION_FRAME} bytes: " + " > ".join(handler_path))
        total += size + EXCEPTION_FRAME
    print(f"stack_bound: worst case {total} bytes" + (f" (limit {limit})" if limit is not None else ""))
    return 1 if limit is not None and total > limit else 0


if __name__ == "__main__":
    sys.exit(main())
