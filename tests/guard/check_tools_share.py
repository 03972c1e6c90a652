#!/usr/bin/env python3
"""The command-line program stays a thin shell: tools/ holds at most 15 % of the C++ lines of
the non-test folders (protocol, firmware, drivers, host, boards, tools); library code lives in
the libraries. Prints the count; exits 1 above the limit.

Usage: check_tools_share.py REPO [LIMIT_PERCENT=15] | --self-test"""
import os
import sys

FOLDERS = ("protocol", "firmware", "drivers", "host", "boards", "tools")


def lines_under(root):
    total = 0
    for folder, _, files in os.walk(root):
        for name in files:
            if name.endswith((".cpp", ".hpp")):
                with open(os.path.join(folder, name), encoding="utf-8", errors="replace") as f:
                    total += sum(1 for _ in f)
    return total


def share(repo):
    counts = {folder: lines_under(os.path.join(repo, folder)) for folder in FOLDERS}
    return counts["tools"], sum(counts.values())


def self_test():
    import tempfile
    with tempfile.TemporaryDirectory() as repo:
        for folder, lines in (("host", 80), ("tools", 20)):
            os.makedirs(os.path.join(repo, folder))
            with open(os.path.join(repo, folder, "a.cpp"), "w") as f:
                f.write("x\n" * lines)
        tools, total = share(repo)
        assert (tools, total) == (20, 100), (tools, total)
    print("check_tools_share self-test: counted 20 of 100 lines")
    return 0


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    repo = sys.argv[1]
    limit = float(sys.argv[2]) if len(sys.argv) > 2 else 15.0
    tools, total = share(repo)
    percent = 100.0 * tools / total
    print(f"tools/: {tools} of {total} C++ lines ({percent:.1f} %; at most {limit:g} %)")
    return 0 if percent <= limit else 1


if __name__ == "__main__":
    sys.exit(main())
