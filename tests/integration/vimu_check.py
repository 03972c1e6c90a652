"""What every integration test script shares: check() prints a verdict line ("ok   ..." or
"FAIL ...", flushed so that a test's output interleaves rightly with its programs') and records
the failures; finish() prints the count and gives the exit code. A script with thousands of
cases sets print_passes = False: then only failures are printed."""
failures = []
print_passes = True


def check(ok, what):
    if not ok or print_passes:
        print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures.append(what)
    return ok


def finish():
    if failures:
        print(f"{len(failures)} failed", flush=True)
        return 1
    print("all passed", flush=True)
    return 0
