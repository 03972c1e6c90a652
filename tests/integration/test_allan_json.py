#!/usr/bin/env python3
"""`vimu allan --json` against docs/allan-result.schema.json (python3-jsonschema), and the
JSON's own truth: `parameters` is the reported model (the same terms and numbers as
`model.terms`), a textbook fit the report set aside appears only as `rejected_textbook_fit`
with nothing in it identified, every fitted number has a status and a unit, and the white
noise a script reads from `parameters.white_noise` covers the white noise the record was made
with (numpy), on channels whose drift is a Gauss-Markov process (where the textbook fit is
rejected) and on plain ones. The real ADIS16405 record in ../shared/data is checked when present.

Usage: test_allan_json.py VIMU_BINARY SOURCE_DIR"""
import copy
import json
import math
import os
import subprocess
import sys
import tempfile

import jsonschema
import numpy as np
from scipy.signal import lfilter

from vimu_check import check, finish

RATE_HZ = 100.0
SIGMA = (0.01, 0.01, 0.01, 0.02, 0.02, 0.02)  # per-sample white sigma of each channel
MARKOV = (True, False, True, False, True, False)  # channels given a Gauss-Markov drift
MARKOV_TIME_S = 20.0


def write_record(path, samples, seed):
    rng = np.random.default_rng(seed)
    phi = math.exp(-1 / (RATE_HZ * MARKOV_TIME_S))
    columns = []
    for axis in range(6):
        values = rng.normal(0, SIGMA[axis], samples)
        if MARKOV[axis]:
            drive = rng.normal(0, SIGMA[axis] * math.sqrt(1 - phi * phi), samples)
            values += lfilter([1.0], [1.0, -phi], drive)
        if axis == 5:
            values += 9.81
        columns.append(values)
    stamps = 1_400_000_000_000_000_000 + np.arange(samples, dtype=np.int64) * int(1e9 / RATE_HZ)
    with open(path, "w") as f:
        f.write("#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
                "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n")
        for k in range(samples):
            f.write("%d,%s\n" % (stamps[k], ",".join("%.9g" % c[k] for c in columns)))


def allan_json(vimu, args, out):
    result = subprocess.run([vimu, "allan"] + args + ["--json", out], capture_output=True, text=True)
    if result.returncode != 0:
        check(False, "vimu allan %s: exit %d: %s" % (" ".join(args), result.returncode, result.stderr.strip()))
        return None
    with open(out) as f:
        return json.load(f)


def walk(node, path, visit):
    visit(node, path)
    if isinstance(node, dict):
        for key, value in node.items():
            walk(value, path + [key], visit)
    elif isinstance(node, list):
        for index, value in enumerate(node):
            walk(value, path + [str(index)], visit)


def identified_in_rejected(document):
    """Paths of identified numbers inside a rejected textbook fit or a model the report rejects."""
    found = []

    def visit(node, path):
        if isinstance(node, dict) and node.get("identified") is True:
            if "rejected_textbook_fit" in path or node.get("status") == "rejected":
                found.append("/".join(path))
    walk(document, [], visit)
    for channel in document["channels"]:
        if channel.get("model", {}).get("status") == "rejected":
            walk(channel["parameters"], [channel["name"], "parameters"],
                 lambda node, path: found.append("/".join(path)) if isinstance(node, dict) and node.get("identified") is True else None)
    return found


def numbers_without_status(document):
    """Paths of fitted numbers (objects with an estimate) that lack a status or a unit."""
    found = []

    def visit(node, path):
        if isinstance(node, dict) and ("estimate" in node or "value" in node and "note" in node):
            if not node.get("status") or not node.get("unit"):
                found.append("/".join(path))
    walk(document, [], visit)
    return found


def reported_matches_model(channel):
    """`parameters` holds the model's terms under Q N B K R names, repeats numbered."""
    expected, seen = {}, {}
    for term in channel["model"]["terms"]:
        name = term["term"]
        seen[name] = seen.get(name, 0) + 1
        key = name + ("_%d" % seen[name] if name in ("gauss_markov", "sinusoid", "oscillation") else "")
        values = term["parameters"]
        expected[key] = next(iter(values.values())) if len(values) == 1 else values
    return expected == channel["parameters"]


def check_document(validator, document, label):
    errors = list(validator.iter_errors(document))
    for error in errors[:3]:
        print("     %s: %s" % ("/".join(str(p) for p in error.absolute_path), error.message[:160]))
    check(not errors, "%s: valid under docs/allan-result.schema.json" % label)
    bad = identified_in_rejected(document)
    check(not bad, "%s: nothing identified inside a rejected fit (%s)" % (label, ", ".join(bad[:3]) or "none"))
    bare = numbers_without_status(document)
    check(not bare, "%s: every fitted number has a status and a unit (%s)" % (label, ", ".join(bare[:3]) or "all"))
    fitted = [c for c in document["channels"] if "parameters" in c]
    check(all(reported_matches_model(c) for c in fitted), "%s: parameters is the reported model on all %d channels" % (label, len(fitted)))


def check_schema_can_fail(validator, document):
    """The schema itself rejects the faults it is there for."""
    channel = next(c for c in document["channels"] if "rejected_textbook_fit" in c)
    faults = {"a rejected textbook term marked identified": lambda c: c["rejected_textbook_fit"]["parameters"]["white_noise"].update(
                  identified=True, status="identified"),
              "a bare number for discrete_white_sigma": lambda c: c.update(discrete_white_sigma=0.01),
              "a parameter without a unit": lambda c: c["parameters"]["white_noise"].pop("unit"),
              "a bound with an estimate": lambda c: c["parameters"]["white_noise"].update(status="bound", identified=False),
              "the textbook keys beside an extended model": lambda c: c.update(random_walk_method="block likelihood")}
    for what, fault in faults.items():
        broken = copy.deepcopy(document)
        fault(next(c for c in broken["channels"] if c["name"] == channel["name"]))
        check(not validator.is_valid(broken), "the schema refuses %s" % what)


def check_white_noise(document):
    for axis, channel in enumerate(document["channels"]):
        white = channel["parameters"]["white_noise"]
        truth = SIGMA[axis] / math.sqrt(RATE_HZ)
        # The 95 % interval widened twofold about the estimate (~3.9 sigma): six channels
        # each miss a bare 95 % interval one time in twenty.
        # A model the report rejects keeps its numbers (status rejected): this check is of the
        # number, the verdict's own test is the white-noise Monte Carlo.
        shown = white["status"] in ("identified", "rejected")
        low = white["estimate"] - 2 * (white["estimate"] - white["low"]) if shown else 0
        high = white["estimate"] + 2 * (white["high"] - white["estimate"]) if shown else 0
        check(shown and low <= truth <= high, "%s (%s, %s %s): parameters.white_noise, its 95 %% interval [%.4g, %.4g] "
              "widened twofold, covers the white noise %.4g" % (
            channel["name"], "Gauss-Markov drift" if MARKOV[axis] else "white", channel["model"]["kind"],
            channel["model"]["status"], white["low"] or 0, white["high"] or 0, truth))
    extended = [c["name"] for c in document["channels"] if "rejected_textbook_fit" in c]
    check(len(extended) >= 2, "Gauss-Markov channels: the textbook fit set aside as rejected_textbook_fit (%s)" % extended)


def main():
    vimu, source = sys.argv[1], sys.argv[2]
    with open(os.path.join(source, "docs", "allan-result.schema.json")) as f:
        schema = json.load(f)
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    with tempfile.TemporaryDirectory() as tmp:
        record = os.path.join(tmp, "imu0.csv")
        write_record(record, 200_000, seed=5)
        document = allan_json(vimu, [record], os.path.join(tmp, "markov.json"))
        if document:
            check_document(validator, document, "white + Gauss-Markov record")
            check_white_noise(document)
            check_schema_can_fail(validator, document)
        clock = os.path.join(tmp, "clock.txt")
        with open(clock, "w") as f:
            for k, v in enumerate(np.random.default_rng(2).normal(0, 1e-9, 20_000)):
                f.write("%d %.6e\n" % (k, v))
        document = allan_json(vimu, [clock, "--format", "columns", "--rate", "1", "--columns", "1", "--unit", "1"],
                              os.path.join(tmp, "clock.json"))
        if document:
            check_document(validator, document, "a one-column record of unit 1")
            check("error" in document["vio"], "a one-column record: vio says why it has no VIO values")
        real = os.path.join(source, "..", "shared", "data", "adis16405_static_unit2", "imu0.csv.gz")
        if not os.path.exists(real):
            print("skip the real ADIS16405 record: %s is absent" % real)
        else:
            document = allan_json(vimu, [real], os.path.join(tmp, "unit2.json"))
            if document:
                check_document(validator, document, "ADIS16405 unit 2")
                check(any("rejected_textbook_fit" in c for c in document["channels"]),
                      "ADIS16405 unit 2: a textbook fit set aside is named so")
    sys.exit(finish())


if __name__ == "__main__":
    main()
