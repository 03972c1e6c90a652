#!/usr/bin/env python3
"""Files stay under 500 lines and functions under 80: every C++, Python, shell and CMake file of
the source tree is measured; a C++ function is a definition that opens in column 0 and closes
with a '}' in column 0 (the project's format), a Python function is what `ast` says. Entries in
the allowance file name a file or function that is over its limit today and the most lines it
may have: one that grows past it fails, and so does one back under the limit (its entry must go).

Usage: check_sizes.py SOURCE_DIR [ALLOWANCE_FILE] | check_sizes.py --self-test"""
import ast
import os
import re
import sys
import tempfile

FILE_LIMIT = 500
FUNCTION_LIMIT = 80
FOLDERS = ("firmware", "protocol", "drivers", "host", "boards", "tools", "tests", "cmake", ".ci")
SUFFIXES = (".cpp", ".hpp", ".h", ".py", ".sh", ".cmake", "CMakeLists.txt")
NOT_A_FUNCTION = re.compile(r"(namespace|class|struct|enum|union|extern|#|//|/\*|\*|using|typedef|template\s*<[^>]*>\s*(class|struct)\b)")


def source_files(root):
    for folder in FOLDERS:
        for base, dirs, files in os.walk(os.path.join(root, folder)):
            dirs[:] = sorted(d for d in dirs if d not in ("build", "__pycache__", "node_modules"))
            for name in sorted(files):
                if name.endswith(SUFFIXES):
                    yield os.path.relpath(os.path.join(base, name), root)


def cpp_functions(lines):
    """(name, first line, length) of each definition at namespace level."""
    i = 0
    while i < len(lines):
        line = lines[i]
        if line and not line[0].isspace() and "(" in line and not line.startswith("}") and not NOT_A_FUNCTION.match(line):
            k = i
            while k < min(len(lines), i + 8) and not lines[k].rstrip().endswith(("{", ";", "}")):
                k += 1
            if k < len(lines) and lines[k].rstrip().endswith("{"):
                j = k + 1
                while j < len(lines) and not lines[j].startswith("}"):
                    j += 1
                name = line.split("(")[0].split()[-1] if line.split("(")[0].split() else line[:40]
                yield name, i + 1, j - i + 1
                i = j
        i += 1


def python_functions(text):
    try:
        tree = ast.parse(text)
    except SyntaxError:
        return
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            yield node.name, node.lineno, node.end_lineno - node.lineno + 1


def measure(root):
    """{key: lines} of everything over its limit; key is PATH or PATH:FUNCTION."""
    over = {}
    for path in source_files(root):
        text = open(os.path.join(root, path), encoding="utf-8", errors="replace").read()
        lines = text.split("\n")
        if len(lines) - 1 > FILE_LIMIT:
            over[path] = len(lines) - 1
        functions = python_functions(text) if path.endswith(".py") else \
            cpp_functions(lines) if path.endswith((".cpp", ".hpp", ".h")) else ()
        for name, _, length in functions:
            if length > FUNCTION_LIMIT:
                key = f"{path}:{name}"
                over[key] = max(over.get(key, 0), length)
    return over


def self_test():
    """The measure bites: a 501-line file and an 81-line C++ and Python function are found, a
    79-line function, a one-line body and a class are not."""
    with tempfile.TemporaryDirectory() as root:
        os.makedirs(os.path.join(root, "host"))
        with open(os.path.join(root, "host", "long.cpp"), "w") as f:
            f.write("namespace a {\nint long_one(int x,\n             int y) {\n" + "  x += y;\n" * 78 + "}\n")
            f.write("int short_one() {\n" + "  return 1;\n" * 77 + "}\nint one_line() { return 0; }\n")
            f.write("class C {\n" + "  int m;\n" * 90 + "};\n" + "// filler\n" * 246 + "}  // namespace a\n")
        with open(os.path.join(root, "host", "long.py"), "w") as f:
            f.write("def big():\n" + "    x = 1\n" * 80)
        found = measure(root)
    expected = {"host/long.cpp": 501, "host/long.cpp:long_one": 81, "host/long.py:big": 81}
    print(f"self-test: measured {found}, expected {expected}")
    return 0 if found == expected else 1


def main():
    if sys.argv[1] == "--self-test":
        return self_test()
    root = sys.argv[1]
    allowance = {}
    if len(sys.argv) > 2:
        for line in open(sys.argv[2]):
            if line.strip() and not line.startswith("#"):
                key, lines = line.split()
                allowance[key] = int(lines)
    over = measure(root)
    failures = []
    for key, lines in sorted(over.items()):
        limit = FILE_LIMIT if ":" not in key else FUNCTION_LIMIT
        if key not in allowance:
            failures.append(f"{key}: {lines} lines, over the limit of {limit} (split it)")
        elif lines > allowance[key]:
            failures.append(f"{key}: {lines} lines, grown past its allowance of {allowance[key]} (split it)")
    for key in sorted(set(allowance) - set(over)):
        failures.append(f"{key}: now within its limit; remove its line from the allowance file")
    for failure in failures:
        print("FAIL " + failure)
    print(f"{len(over)} files or functions over their limits, {len(allowance)} allowed; {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
