#!/usr/bin/python3
"""Integration tests of the fluid's storage precision (docs/fluid.md): the real executables on the tiny
case on two grids, left to the fluid (capsim-fluid stores single) and in double precision, and a fluid that
cannot store single refused when a case asks for it. CTest runs one test per invocation:

    precision_tests.py SOURCE_DIR BUILD_DIR TEST_NAME
"""
import os
import re
import shutil
import sys

import h5py
import numpy as np

from harness import *  # noqa: F401,F403 (the shared helpers of every integration test)


def two_grid_run(runs, extra, name):
    folder, out = finished_run(runs, TWO_GRIDS + extra, name)
    h5, _, attrs = diagnostics(folder)
    with h5py.File(os.path.join(folder, "exchange.h5"), "r") as f:
        fluid_setup = dict(f["handshake/fluid/setup/attributes"].attrs)
        ready = dict(f["handshake/fluid/ready/attributes"].attrs)
    return folder, out, h5, attrs, fluid_setup, ready


def memory_mib(out):
    """The fluid's memory in MiB from the coupler's derived numbers ("memory   = 12 MiB for the fluid (...)")."""
    found = re.search(r"memory\s+= ([0-9.]+) MiB for the fluid", out)
    check(found is not None, "no memory line:\n" + out)
    return float(found.group(1))


def test_single_precision(runs):
    """The same case left to the fluid (no numerics.precision) and in double precision: capsim-fluid's
    setup carries no precision and its ready says single, the double run's setup asks for double and its
    ready confirms it, each run says what it stored, the memory line gives no more for single than for
    double (what the fluid allocates; on a case this small the 2 MiB rounding of every allocation hides the
    smaller populations, and test_fluid checks the figure against the blocks' own allocation), and the
    capsule deforms the same to float's rounding: D within 1e-6 of its largest value at every row (a float
    resolves the deviations of the populations to 6e-8 of themselves; measured 3e-9 in D over this short
    run)."""
    folder, out, h5_s, attrs_s, setup_s, ready_s = two_grid_run(runs, "", "fluid")
    check("precision" not in setup_s, "a setup that leaves the precision to the fluid carries precision = "
          f"{setup_s.get('precision')}")
    check(ready_s.get("precision") == "single", f"capsim-fluid's ready says precision = {ready_s.get('precision')}")
    check(attrs_s.get("precision") == "single", f"diagnostics.h5 says precision = {attrs_s.get('precision')}")
    check("its populations in single precision (the fluid's choice)" in out, "no precision line:\n" + out)
    memory_s = memory_mib(out)
    shutil.rmtree(folder)

    folder, out, h5_d, attrs_d, setup_d, ready_d = two_grid_run(runs, '[numerics]\nprecision = "double"\n',
                                                                "double")
    check(setup_d.get("precision") == "double" and ready_d.get("precision") == "double",
          f"setup {setup_d.get('precision')}, ready {ready_d.get('precision')}")
    check(attrs_d.get("precision") == "double", f"diagnostics.h5 says precision = {attrs_d.get('precision')}")
    memory_d = memory_mib(out)
    check(0 < memory_s <= memory_d, f"the fluid's memory: {memory_s} MiB in single, {memory_d} MiB in double")
    check(len(h5_s["D"]) == len(h5_d["D"]), "the two runs have different rows")
    difference = np.abs(h5_s["D"] - h5_d["D"]).max() / np.abs(h5_d["D"]).max()
    check(0 < difference < 1e-6, f"D of single and double differ by {difference} of the largest D")
    print(f"D: single against double, largest difference {difference:.2e} of max D")


def test_precision_refused(runs):
    """A fluid that stores double only (the stand-in fluid) leaves precision out of its ready: a case that
    asks for single is refused, naming both precisions, before the first step; a case that leaves the
    precision to the fluid runs, and says it stored double."""
    refused_with_standin_fluid(runs, '[numerics]\nprecision = "single"\n',
                               "population precision mismatch: the coupler asked for precision = single, the "
                               "fluid reports precision = double")
    standin = os.path.join(BUILD, "bin", "capsim-standin")
    left = os.path.join(runs, "left")
    os.makedirs(left)
    folder, out = finished_run(left, f'[fluid]\ncommand = "{standin} fluid --flow shear"\n', name="left")
    _, _, attrs = diagnostics(folder)
    check(attrs.get("precision") == "double", f"diagnostics.h5 says precision = {attrs.get('precision')}")
    check("its populations in double precision (the fluid's choice)" in out, "no precision line:\n" + out)


if __name__ == "__main__":
    sys.exit(main(globals()))
