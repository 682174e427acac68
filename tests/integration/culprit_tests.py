#!/usr/bin/python3
"""Integration tests of who the launcher names when a run fails (docs/running.md): the process that failed,
with the lines of its log that say why, not the coupler that reported it; and nothing left running, not even
the children of a participant's wrapper script. CTest runs one test per invocation:

    culprit_tests.py SOURCE_DIR BUILD_DIR TEST_NAME
"""
import os
import signal
import subprocess
import sys
import time

from harness import *  # noqa: F401,F403 (the shared helpers of every integration test)

QUICK = "[transport]\nreceive_timeout = 3\n"  # a silent peer is given up on after 3 s, not 30


def left_running(pattern):
    return subprocess.run(["pgrep", "-f", pattern], capture_output=True, text=True).stdout.split()


def test_never_connected(runs):
    """A membrane command that never connects (a wrapper shell whose child just sleeps): the coupler gives
    up after its receive timeout and the launcher names the membrane, with the coupler's reason, and kills
    the wrapper's child with it (the participant's process group)."""
    sleeper = "sleep 97.25"  # a command line no other process has
    code, out, err = run(make_case(runs, QUICK + f"[membrane]\ncommand = \"sh -c '{sleeper}'\"\n"), runs)
    check(code != 0, f"exit {code}:\n{err}")
    check("membrane failed: membrane sent nothing for its hello in 3 s (it never connected)" in err,
          f"the launcher does not name the membrane:\n{err}")
    check("membrane.log, is empty" in err, f"the launcher does not say that the membrane's log is empty:\n{err}")
    time.sleep(0.2)
    check(not left_running(sleeper), f"the wrapper's child is still running: {left_running(sleeper)}")


def test_fluid_out_of_memory(runs):
    """A fluid that cannot allocate its lattice (a 200^3 box, 1.2 GB of single-precision populations alone,
    under a 1 GB address-space limit) answers its setup with an error; the launcher names the fluid and shows
    the end of its log, which says why."""
    fluid = os.path.join(BUILD, "bin", "capsim-fluid")
    limited = f"[fluid]\ncommand = '''sh -c 'ulimit -v 1000000; exec \"$0\" \"$@\"' {fluid}'''\n"
    code, out, err = run(make_case(runs, "[flow]\nbox = 50\n" + limited), runs)
    check(code != 0, f"exit {code}:\n{err}")
    check("fluid failed: fluid reported an error (setup_failed) at setup (step 0): out of memory" in err,
          f"the launcher does not name the fluid's allocation failure:\n{err}")
    check("fluid.log:\n" in err and "  | fluid: setup (step 0) failed: out of memory" in err,
          f"the launcher does not show the fluid's log:\n{err}")


def test_coupler_stopped(runs):
    """The coupler frozen (SIGSTOP) mid-run: the participants give up on it after their receive timeout
    (exit status 3, their coupler failed) and the launcher names the coupler, not them."""
    p, folder, procs = start_long_run(runs, QUICK, 20)
    os.kill(procs["coupler"], signal.SIGSTOP)
    out, err = p.communicate(timeout=30)
    check(p.returncode != 0, "./capsim run exited 0 with a frozen coupler")
    check("the coupler stopped answering: the " in err and "gave up on it" in err,
          f"the launcher does not name the coupler:\n{err}")
    wait_for(lambda: not any(running(pid) for pid in procs.values()), STOP_WITHIN, "every process to stop")


if __name__ == "__main__":
    sys.exit(main(globals()))
