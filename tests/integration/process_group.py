"""A command run in its own process group, killed whole on a timeout: a run that never ends
may have started children (vimu demo starts emulators) that would outlive a plain kill."""
import os
import signal
import subprocess


def run_in_group(args, timeout, stdin=None):
    """(exit status or "timeout", stdout text, stderr text)."""
    process = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               stdin=subprocess.PIPE if stdin is not None else subprocess.DEVNULL, start_new_session=True)
    try:
        out, err = process.communicate(input=stdin, timeout=timeout)
        return process.returncode, out.decode(errors="replace"), err.decode(errors="replace")
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.communicate()
        return "timeout", "", ""
