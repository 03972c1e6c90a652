#!/usr/bin/env python3
"""Error-term names live in one table: every profile key of the axis-term table in
protocol/include/vimu/protocol/error_terms.hpp may appear as a string literal ("key", "key[",
"key.") in no other non-test C++ file; code names a term by its row (profile_key(AxisTerm::X)).
Prints each stray literal with file:line; exits 1 if there is one.

Usage: check_term_names.py REPO | --self-test"""
import os
import re
import sys

FOLDERS = ("protocol", "firmware", "drivers", "host", "boards", "tools")
TABLE = os.path.join("protocol", "include", "vimu", "protocol", "error_terms.hpp")
ROW = re.compile(r'\{AxisTerm::\w+,\s*"([a-z_]+)"')


def table_names(repo):
    with open(os.path.join(repo, TABLE), encoding="utf-8") as f:
        return ROW.findall(f.read())


def strays(repo):
    names = table_names(repo)
    if not names:
        return names, [f"{TABLE}: no rows found"]
    literal = re.compile(r'"(' + "|".join(map(re.escape, names)) + r')["\[.]')
    found = []
    for folder in FOLDERS:
        for directory, _, files in os.walk(os.path.join(repo, folder)):
            for name in sorted(files):
                path = os.path.join(directory, name)
                if not name.endswith((".cpp", ".hpp")) or os.path.relpath(path, repo) == TABLE:
                    continue
                with open(path, encoding="utf-8", errors="replace") as f:
                    for number, line in enumerate(f, 1):
                        for match in literal.finditer(line):
                            found.append(f"{os.path.relpath(path, repo)}:{number}: \"{match.group(1)}\" (use the table's row)")
    return names, found


def self_test():
    import tempfile
    with tempfile.TemporaryDirectory() as repo:
        os.makedirs(os.path.join(repo, os.path.dirname(TABLE)))
        with open(os.path.join(repo, TABLE), "w") as f:
            f.write('{AxisTerm::WhiteNoise, "white_noise_density", ...},\n{AxisTerm::Sinusoids, "sinusoids", ...},\n')
        os.makedirs(os.path.join(repo, "host"))
        with open(os.path.join(repo, "host", "a.cpp"), "w") as f:
            f.write('key("white_noise_density");\nfmt::format("sinusoids[{}]", k);\nconst char* fine = "sinusoid";\n')
        names, found = strays(repo)
        assert names == ["white_noise_density", "sinusoids"], names
        assert len(found) == 2 and found[0].startswith("host/a.cpp:1:") and found[1].startswith("host/a.cpp:2:"), found
    print("check_term_names self-test: 2 stray literals found in a planted file, 1 near name passed")
    return 0


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    names, found = strays(sys.argv[1])
    for line in found:
        print(line)
    print(f"{len(names)} term names in {TABLE}; {len(found)} stray literals elsewhere")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
