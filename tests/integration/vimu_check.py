"""What every integration test script shares: check() prints a verdict line ("ok   ..." or
"FAIL ...") and records the failures; finish() prints the count and gives the exit code."""
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)
    return ok


def finish():
    if failures:
        print(f"{len(failures)} failed")
        return 1
    print("all passed")
    return 0
