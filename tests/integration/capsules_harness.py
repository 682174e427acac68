"""What the integration tests of several capsules share (capsules_tests.py, contact_tests.py): case files of
one grid at a = 4 written from TOML text (harness.merge_toml knows no arrays of tables), a pair of
capsules, a run to its end, and the readers of its diagnostics, summary and recording."""
import json
import os
import sys

import h5py
import numpy as np

from harness import BUILD, SOURCE, finished_case

COUPLER = os.path.join(BUILD, "bin", "capsim-coupler")

# What every case here shares: one grid (no fine block to stay in), a = 4 spacings, and no output the
# tests do not read.
ONE_GRID = """
[numerics]
radius = 4
refinement = "none"
"""
# The same in double precision, for the tests whose bounds are double's round-off (a symmetry of the lattice
# to 1e-15): single-precision storage rounds every state to a float, and two states equal to 1e-15 round
# apart at 6e-8 of their deviations (a mirrored pair's D 1.2e-11 apart).
ONE_GRID_DOUBLE = ONE_GRID + 'precision = "double"\n'
NO_FILES = {"surface_every_kt": 0, "fluid_every_kt": 0, "checkpoint_every_kt": 0}


def table(name, keys):
    return f"\n[{name}]\n" + "".join(f"{k} = {v}\n" for k, v in keys.items())


def capsules_case(folder, name, flow, capsules, output=None, extra="", grid=ONE_GRID):
    """Writes FOLDER/NAME.toml: `capsules` (the [capsule] and [[capsules]] tables, as TOML text), the [flow]
    keys `flow` and [output] keys `output` (dicts, the output's over NO_FILES), the [numerics] `grid` and
    `extra` tables; returns its path. (harness.merge_toml knows no arrays of tables, so the text is written as
    it is.)"""
    os.makedirs(folder, exist_ok=True)
    text = capsules + table("flow", flow) + grid + table("output", dict(NO_FILES, **(output or {}))) + extra
    path = os.path.join(folder, name + ".toml")
    with open(path, "w") as f:
        f.write(text)
    return path


def run_to_end(case, runs, timeout=180):
    """Runs the case file `case` with `runs` as the runs folder (one run in it); returns the run folder."""
    return finished_case(case, runs, timeout)[0]


def summary(folder):
    with open(os.path.join(folder, "summary.json")) as f:
        return json.load(f)


def h5_datasets(folder):
    with h5py.File(os.path.join(folder, "diagnostics.h5"), "r") as f:
        return {name: f[name][()] for name in f}, dict(f.attrs)


def recorded(folder, role, name):
    """The recorded steps and one request array of `role` from exchange.h5 (protocol/RECORDING.md)."""
    with h5py.File(os.path.join(folder, "exchange.h5"), "r") as f:
        return f[f"steps/{role}/step"][:, 0], f[f"steps/{role}/request/arrays/{name}"][()]


def closest_approach(positions, first):
    """The smallest distance between a node of the first capsule (nodes [0, first)) and one of the second
    (the rest) over recorded positions (steps, nodes, 3), unwrapped (the membrane's)."""
    a, b = positions[:, :first, :], positions[:, first:, :]
    return np.sqrt(((a[:, :, None, :] - b[:, None, :, :]) ** 2).sum(-1)).min()


def load_columns(folder):
    """Each capsule's columns under the plain names (capsim.capsule_columns) and the attributes."""
    sys.path.insert(0, os.path.join(SOURCE, "python"))
    import capsim
    data, attrs = capsim.load_diagnostics(folder)
    names = capsim.capsule_names(data, attrs)
    return {name: capsim.capsule_columns(data, attrs, name) for name in names}, attrs


def capsule_pair(shared, first, second):
    """[capsule] with the TOML lines `shared` (what both capsules share), then two [[capsules]] entries with
    the lines `first` and `second`."""
    return f"[capsule]\n{shared}\n\n[[capsules]]\n{first}\n\n[[capsules]]\n{second}\n"


def entry(name, centre):
    """A [[capsules]] entry's lines: its name and its centre in units of a."""
    return f'name = "{name}"\ncentre = {centre}'

RECORD_ALL = "\n[record]\nfirst = 100000\n"
