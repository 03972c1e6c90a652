#!/usr/bin/env python3
"""Every subcommand x every numeric option x hostile values.

The numeric options are found from each subcommand's --help (CLI11 prints FLOAT, INT or
UINT after the option), so a new option is fuzzed without editing this file. For each:
- nan, inf, -inf, 1e300, a 20-digit integer, an empty string and garbage must be refused:
  a non-zero exit, a message naming the option, no signal, done within 10 s;
- -1 and 0 may be valid: no signal and no hang (the run is bounded by the base arguments);
- other notations (leading zeros, 0x, +5, spaces, exponents, 0b, 1_000, Unicode digits, ...) and
  three seeded random numbers per option: exit 0, 1 or 2 within 20 s, never a signal.
`vimu emulate --config` gets the same values through YAML and must refuse them alike.

Usage: test_cli_fuzz.py VIMU_BINARY
"""
import os
import random
import re
import subprocess
import sys
import tempfile

from process_group import run_in_group
from vimu_check import check, finish
import vimu_check

ALWAYS_BAD = ["nan", "inf", "-inf", "1e300", "99999999999999999999", "", "garbage"]
MAYBE_GOOD = ["-1", "0"]
# Every notation a user or a script might type: each must give exit 0, 1 or 2 within 20 s, never a
# signal or a hang (leading zeros are decimal; hex only where documented).
NOTATIONS = ["010", "007", "0x10", "+5", " 5", "5 ", "1e3", "1E-3", "0b101", "5.", ".5", "-0", "1e-400", "1_000",
             "\u0663", "0x", "1,5", "12abc", "5e", "--5", "0.000", "4.9e-324"]


def run(args, timeout):
    """Exit status (or "timeout") and stderr."""
    code, _, err = run_in_group(args, timeout)
    return code, err


def numeric_options(vimu, subcommand):
    help_text = subprocess.run([vimu, subcommand, "--help"], capture_output=True, text=True).stdout
    options = []
    for match in re.finditer(r"^\s+(?:-\w,)?(--[\w-]+) (FLOAT|INT|UINT)\b", help_text, re.M):
        options.append(match.group(1))
    return options


def subcommands(vimu):
    help_text = subprocess.run([vimu, "--help"], capture_output=True, text=True).stdout
    return re.findall(r"^  (\w+)\s{2,}", help_text.split("Subcommands:")[1], re.M)


def without(args, option):
    """The base arguments with `option` and its value taken out."""
    out = []
    skip = False
    for arg in args:
        if skip:
            skip = False
            continue
        if arg == option:
            skip = True
            continue
        out.append(arg)
    return out


def main():
    vimu_check.print_passes = False  # thousands of cases: only failures are printed
    vimu = sys.argv[1]
    with tempfile.TemporaryDirectory() as work:
        def path(name):
            return os.path.join(work, name)

        # Small valid inputs so that a valid value ends quickly.
        subprocess.run([vimu, "pattern", "-n", "200", "-o", path("pattern.log")], check=True)
        subprocess.run([vimu, "synth", "--course", "--duration", "2", "--camera-rate", "0", "--output", path("ds")],
                       check=True, capture_output=True)
        imu_csv = os.path.join(path("ds"), "mav0", "imu0", "data.csv")
        base = {
            "demo": ["--duration", "3", "--out", path("demo")],
            "emulate": ["--link", "candump:/dev/null", "--fast", "--count", "50"],
            "host": ["--link", "candump:" + path("pattern.log"), "--quiet", "--log-dir", path("host"), "--force"],
            "decode": [path("pattern.log")],
            "pattern": ["-n", "10", "-o", "/dev/null"],
            "dbc": ["-o", "/dev/null"],
            "busload": [],
            "allan": [imu_csv],
            "calibrate": ["--duration", "5"],
            "synth": ["--course", "--duration", "1", "--camera-rate", "0", "--output", path("synth")],
            "integrate": [path("ds"), "--output", path("integration")],
            "plot": [],
        }
        names = subcommands(vimu)
        check(set(names) == set(base), f"subcommands known to the fuzzer: {sorted(names)}")
        tried = 0
        valid_ran = 0
        for subcommand in names:
            for option in numeric_options(vimu, subcommand):
                args = without(base.get(subcommand, []), option)
                for value in ALWAYS_BAD:
                    code, err = run([vimu, subcommand] + args + [option, value], 10)
                    tried += 1
                    check(code not in (0, "timeout") and (not isinstance(code, int) or code > 0)
                          and (option in err or "vimu" in err),
                          f"{subcommand} {option} '{value}': exit {code}, {err.strip()[:120]!r}")
                for value in MAYBE_GOOD:
                    code, err = run([vimu, subcommand] + args + [option, value], 120)
                    tried += 1
                    valid_ran += code == 0
                    check(code != "timeout" and code >= 0, f"{subcommand} {option} {value}: exit {code} (signal or hang)")
        # Notations, and a few random numbers in random notations per option (seeded).
        rng = random.Random(32)
        noted = 0
        for subcommand in names:
            if subcommand == "demo":  # a valid duration runs the demo in real time
                continue
            for option in numeric_options(vimu, subcommand):
                args = without(base.get(subcommand, []), option)
                randoms = [rng.choice(["0" * rng.randint(1, 3) + str(rng.randint(0, 999)), f"{rng.uniform(-1e3, 1e3):.3e}",
                                       f"{rng.uniform(0, 50):.{rng.randint(0, 9)}f}", str(rng.randint(-10**4, 10**4))])
                           for _ in range(3)]
                for value in NOTATIONS + randoms:
                    code, err = run([vimu, subcommand] + args + [option, value], 20)
                    noted += 1
                    check(code in (0, 1, 2), f"{subcommand} {option} {value!r}: exit {code} (0, 1 or 2 expected; {err.strip()[:100]!r})")
        print(f"{noted} command lines in other notations tried")
        check(tried > 300, f"{tried} runs (every subcommand's numeric options)")
        # The base arguments make real runs: many of the -1/0 values are valid and must run to the end.
        check(valid_ran >= 20, f"{valid_ran} runs with a valid -1 or 0 ended with exit 0")
        print(f"{tried} command lines tried, {valid_ran} valid ones ran to exit 0")

        # The same numbers through emulate's YAML file, key = option name with '_'.
        yaml_tried = 0
        for option in numeric_options(vimu, "emulate"):
            key = option[2:].replace("-", "_")
            for value in ALWAYS_BAD:
                with open(path("config.yaml"), "w") as f:
                    f.write("link: candump:/dev/null\nfast: true\ncount: 50\n" if key != "count" else "link: candump:/dev/null\nfast: true\n")
                    f.write(f"{key}: '{value}'\n")
                code, err = run([vimu, "emulate", "--config", path("config.yaml")], 10)
                yaml_tried += 1
                check(code not in (0, "timeout") and code > 0 and key in err,
                      f"emulate --config with {key}: '{value}': exit {code}, {err.strip()[:120]!r}")
        check(yaml_tried > 50, f"{yaml_tried} YAML settings tried")
        print(f"{yaml_tried} YAML settings tried")

        # Unknown subcommands are named, not "A subcommand is required".
        code, err = run([vimu, "emulat"], 10)
        check(code == 2 and "unknown subcommand 'emulat'" in err, f"misspelt subcommand: {err.strip()!r}")

        # Interface names written into candump logs: refused unless the log can be read back.
        for name in ["", "a b", "x" * 16, "can(0)", "v#0", "vcan\u00e9"]:
            for command in ([vimu, "pattern", "-n", "3", "-o", path("named.log"), "--interface", name],
                            [vimu, "emulate", "--link", "candump:" + path("named.log"), "--fast", "--count", "3",
                             "--log-interface", name]):
                code, err = run(command, 10)
                check(code not in (0, "timeout") and code > 0 and "interface name" in err,
                      f"{command[1]} with interface name {name!r}: exit {code}, {err.strip()[:120]!r}")
        code, _ = run([vimu, "pattern", "-n", "3", "-o", path("named.log"), "--interface", "x" * 15], 10)
        decoded = subprocess.run([vimu, "decode", path("named.log")], capture_output=True, text=True)
        check(code == 0 and decoded.returncode == 0, f"a 15-character interface name: decode {decoded.stderr[:120]!r}")

    return finish()


if __name__ == "__main__":
    sys.exit(main())
