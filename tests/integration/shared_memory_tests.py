#!/usr/bin/python3
"""Integration tests of the shared-memory data path and its doorbell (PROTOCOL.md §2.4, §2.5): the real
executables on the tiny case on two grids, with the step arrays through shared segments and inside the
messages, and with a participant that does not offer the segment; and the fluid working ahead between its
requests or not. CTest runs one test per invocation:

    shared_memory_tests.py SOURCE_DIR BUILD_DIR TEST_NAME
"""
import glob
import os
import shutil
import sys

import h5py
import numpy as np

from harness import *  # noqa: F401,F403 (the shared helpers of every integration test)

SHARED_LINE = "capsim-coupler: the step arrays of the membrane and the fluid go through shared memory"
DOORBELL_LINE = ("capsim-coupler: the steps of the membrane and the fluid go whole through their segments, "
                 "each reader woken by a futex doorbell")


def two_grid_run(runs, extra, name):
    folder, out = finished_run(runs, TWO_GRIDS + extra, name)
    h5, _, _ = diagnostics(folder)
    with h5py.File(os.path.join(folder, "exchange.h5"), "r") as f:
        recorded = {role: dict(f[f"handshake/{role}/setup/attributes"].attrs) for role in ("membrane", "fluid")}
        velocities = f["steps/fluid/reply/arrays/velocities"][()]
    leftovers = glob.glob(os.path.join(folder, "tmp", "ipc", "*.shm"))
    check(not leftovers, f"{name}: the segments outlive the run: {leftovers}")
    for role, attributes in recorded.items():
        transport = [key for key in attributes if key.startswith("shared_memory")]
        check(not transport, f"{name}: exchange.h5 records the {role}'s segment ({transport}): a replay "
              "would look for a file of this run")
    return folder, out, h5, velocities


def test_shared_memory_identical(runs):
    """The same case with the steps whole through shared segments and their doorbells (the default over
    ipc), with only the step arrays there (`doorbell = false`), and with the arrays inside the messages: the
    coupler says which path it uses, and every diagnostic column and every recorded velocity is identical bit
    for bit (the data path moves bytes; it must not change one)."""
    folder, out, h5_rung, u_rung = two_grid_run(runs, "", "rung")
    check(SHARED_LINE in out and DOORBELL_LINE in out,
          "the run does not say that it uses shared memory and its doorbell:\n" + out)
    shutil.rmtree(folder)
    folder, out, h5_shared, u_shared = two_grid_run(runs, "[transport]\ndoorbell = false\n", "shared")
    check(SHARED_LINE in out and "doorbell" not in out,
          "a run with doorbell = false does not say that it shares memory alone:\n" + out)
    shutil.rmtree(folder)
    folder, out, h5_inline, u_inline = two_grid_run(runs, "[transport]\nshared_memory = false\n", "inline")
    check("shared memory" not in out and "doorbell" not in out,
          "a run with shared_memory = false says it uses it:\n" + out)
    for other, h5_other, u_other in (("doorbell = false", h5_shared, u_shared),
                                     ("shared_memory = false", h5_inline, u_inline)):
        check(h5_rung.keys() == h5_other.keys(), f"the run with {other} has other columns")
        differing = [name for name in h5_rung
                     if not np.array_equal(h5_rung[name], h5_other[name], equal_nan=True)]
        check(not differing, f"these diagnostic columns differ with {other}: {differing}")
        check(np.array_equal(u_rung, u_other), f"the recorded velocities differ with {other}")
    print(f"{len(h5_rung)} columns of {len(h5_rung['step'])} rows and {u_rung.size} recorded velocity "
          "values identical on the three data paths")


def test_fluid_works_ahead_identical(runs):
    """The fluid works ahead between requests (the coarse step and the interface pass of every even fine
    step, while the membrane computes: numerics.fluid_works_ahead = true, the default) or not: every
    diagnostic column and every recorded velocity is the same to the bit, with the tiny case's fluid outputs
    between steps, and timing.txt says how much was done ahead only when it was."""
    folder, _, h5_ahead, u_ahead = two_grid_run(runs, "", "ahead")
    with open(os.path.join(folder, "timing.txt")) as f:
        timing_ahead = f.read()
    vti = glob.glob(os.path.join(folder, "vtk", "*.vti"))
    shutil.rmtree(folder)
    folder, _, h5_plain, u_plain = two_grid_run(runs, "fluid_works_ahead = false\n", "plain")
    with open(os.path.join(folder, "timing.txt")) as f:
        timing_plain = f.read()
    check(vti, "the run wrote no fluid output between its steps")
    check("ahead of its request" in timing_ahead and "ahead of its request" not in timing_plain,
          f"timing.txt does not say what was done ahead:\n{timing_ahead}\n{timing_plain}")
    differing = [name for name in h5_ahead if not np.array_equal(h5_ahead[name], h5_plain[name], equal_nan=True)]
    check(not differing, f"these diagnostic columns differ with and without the work ahead: {differing}")
    check(np.array_equal(u_ahead, u_plain), "the recorded velocities differ with and without the work ahead")


def test_shared_memory_not_offered(runs):
    """A membrane written from PROTOCOL.md alone (fake_participant.py) does not offer the segment: its arrays
    travel inside the messages while the fluid's use shared memory, and the run completes."""
    folder, out = finished_run(runs, TWO_GRIDS + f'[membrane]\ncommand = "/usr/bin/python3 {FAKE}"\n')
    check("capsim-coupler: the step arrays of the fluid go through shared memory" in out,
          "the run does not say that only the fluid shares memory:\n" + out)
    check("capsim-coupler: the steps of the fluid go whole through their segments" in out,
          "the run does not say that only the fluid rings a doorbell:\n" + out)
    check_complete_run(folder)


if __name__ == "__main__":
    sys.exit(main(globals()))
