#!/usr/bin/python3
"""Integration tests of write failures (docs/running.md): the real executables on a file system that is full
or read-only. Each run must stop with one sentence that names the file and the system's reason, leave no
process behind, print no HDF5 error stack and keep what it wrote before readable. The small file systems
are tmpfs mounts, which need root (or a user namespace that allows mounting): without either the tests are
reported as skipped (exit 77), not passed. CTest runs one test per invocation:

    disk_tests.py SOURCE_DIR BUILD_DIR TEST_NAME
"""
import contextlib
import hashlib
import os
import re
import subprocess
import sys
import tempfile

import h5py
import numpy as np

from harness import *  # noqa: F401,F403 (the shared helpers of every integration test)
from restart_tests import LONG, complete, restart, stopped_run

SKIPPED = 77  # CTest's SKIP_RETURN_CODE for these tests


@contextlib.contextmanager
def small_filesystem(size, read_only=False):
    """A tmpfs of `size` (e.g. "1m"), mounted for the block and unmounted after it."""
    where = tempfile.mkdtemp(prefix="capsim-fs-")
    options = f"size={size}" + (",ro" if read_only else "")
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", where], capture_output=True)
    if mounted.returncode != 0:
        os.rmdir(where)
        print(f"SKIPPED: cannot mount a tmpfs here ({mounted.stderr.decode().strip()}); "
              "the write-failure tests need root")
        sys.exit(SKIPPED)
    try:
        yield where
    finally:
        subprocess.run(["umount", "-l", where], capture_output=True)
        os.rmdir(where)


def check_clean_failure(code, out, err, folder, reason):
    """The run failed with a sentence naming a file of the run folder and `reason`; nothing is left running;
    no HDF5 stack, no crash."""
    text = out + err
    check(code != 0, f"the run exited 0:\n{text[-2000:]}")
    check("HDF5-DIAG" not in text and "#000" not in text, f"an HDF5 error stack reached the terminal:\n{text[-3000:]}")
    check("Segmentation fault" not in text and "core dumped" not in text, f"a process crashed:\n{text[-3000:]}")
    named = [line for line in text.splitlines() if reason in line and folder in line]
    check(named, f"no line names a file of {folder} with '{reason}':\n{text[-3000:]}")
    procs = pids(folder)
    wait_for(lambda: not any(running(pid) for pid in procs.values()), STOP_WITHIN, "every process to stop")
    return named[0]


def check_whole_rows(folder):
    """Rows are whole or absent in both diagnostics files: every column of diagnostics.h5 as long as the
    others, no NaN step (the fill value of a row extended but never written), and no cut line in
    diagnostics.csv (it ends with a line break, every row has every column and each is a number)."""
    with h5py.File(os.path.join(folder, "diagnostics.h5"), "r", swmr=True) as f:
        lengths = {name: len(f[name]) for name in f}
        steps, D = f["step"][()], f["D"][()]
    check(len(set(lengths.values())) == 1, f"diagnostics.h5 has columns of different lengths: {lengths}")
    check(len(steps) > 2 and np.all(np.isfinite(steps)) and np.all(np.isfinite(D))
          and steps[0] == 0 and np.all(np.diff(steps) > 0), f"diagnostics.h5 after the failure: {steps}, {D}")
    text = open(os.path.join(folder, "diagnostics.csv")).read()
    check(text.endswith("\n"), f"diagnostics.csv ends inside a line: ...{text[-80:]!r}")
    lines = [line for line in text.splitlines() if not line.startswith("#")]
    width = len(lines[0].split(","))
    for line in lines[1:]:
        fields = line.split(",")
        check(len(fields) == width and all(re.fullmatch(r"-?(nan|inf|[0-9.e+-]+)", v) for v in fields),
              f"diagnostics.csv has a cut row: {line!r}")
    return len(steps), len(lines) - 1


def test_disk_full(runs):
    """The disk fills during the run (1 MiB: the exchange recording outgrows it after some 70 steps; 1.5 and 2
    MiB later, so that the failed flush falls on other bytes of the files). The coupler stops at the failed
    flush, says which file and why, and the diagnostics keep their flushed rows, whole, in both files."""
    for size in ("1m", "1536k", "2m"):
        with small_filesystem(size) as disk:
            code, out, err = run(make_case(runs), disk, timeout=60)
            folder = run_folder(disk)
            line = check_clean_failure(code, out, err, folder, "No space left on device")
            check("error at step" in line, f"the coupler does not say at which step: {line}")
            h5_rows, csv_rows = check_whole_rows(folder)
            print(f"{size}: stopped with: {line}\n  diagnostics.h5 keeps {h5_rows} whole rows, "
                  f"diagnostics.csv {csv_rows}")


def test_disk_full_at_start(runs):
    """A disk with room for the case file and little else (40 KiB): the launcher or the coupler names the
    file it could not write, and the participants it had started are stopped."""
    with small_filesystem("40k") as disk:
        code, out, err = run(make_case(runs), disk, timeout=60)
        folder = run_folder(disk)
        line = check_clean_failure(code, out, err, folder, "No space left on device")
        print(f"stopped with: {line}")


def test_read_only(runs):
    """A read-only runs folder: the launcher says it cannot make the run folder, and why. A run folder that
    became read-only before a restart: the restart stops naming the file and the reason, and the
    checkpoint and outputs it found are unchanged."""
    with small_filesystem("1m", read_only=True) as disk:
        code, out, err = run(make_case(runs), disk, timeout=30)
        check(code != 0 and "cannot make a run folder in" in err and "Read-only file system" in err,
              f"exit {code}:\n{out}\n{err}")
    with small_filesystem("64m") as disk:
        case = make_case(runs, LONG)
        folder, _, _ = stopped_run(os.path.join(disk, "stopped"), case,
                                   lambda p, _: os.kill(p.pid, signal.SIGTERM))
        check(complete(folder), "the stopped run has no checkpoint")
        kept = {}
        for root, _, files in os.walk(folder):
            for name in files:
                path = os.path.join(root, name)
                if not name.endswith(".sock"):
                    kept[path] = hashlib.sha256(open(path, "rb").read()).hexdigest()
        remount = subprocess.run(["mount", "-o", "remount,ro", disk], capture_output=True)
        check(remount.returncode == 0, f"cannot remount read-only: {remount.stderr.decode()}")
        code, out, err = restart(folder, timeout=60)
        line = check_clean_failure(code, out, err, folder, "Read-only file system")
        changed = [p for p, digest in kept.items()
                   if not os.path.exists(p) or hashlib.sha256(open(p, "rb").read()).hexdigest() != digest]
        check(not changed, f"the failed restart changed {changed}")
        print(f"restart stopped with: {line}")


if __name__ == "__main__":
    sys.exit(main(globals()))
