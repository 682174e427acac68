#!/usr/bin/python3
"""tools/plot_runs.py on two synthetic run folders that differ only in tau and the grids: the labels tell
them apart, --label replaces them (one per run), --wrap-theta folds theta into (-90, 90] degrees, and the
amplitude in the legend is half the range, (max - min) / 2.

    test_plot_runs.py SOURCE_DIR
"""
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

sys.path.insert(0, os.path.join(sys.argv[1], "tools"))
import plot_runs  # noqa: E402

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAILED:", what)


def make_run(folder, tau, two_grids):
    os.makedirs(folder)
    kt = np.linspace(0.0, 10.0, 101)
    with h5py.File(os.path.join(folder, "diagnostics.h5"), "w") as f:
        f["kt"] = kt
        f["D"] = 0.1 + 0.01 * np.sin(kt)
        f["theta"] = -0.5 * kt  # tumbling: falls without end
        f.attrs.update({"law": "neo-hookean", "G": 0.05, "shape": "sphere", "radius": 8.0, "node_count": 2562.0,
                        "tau": tau, "membrane_solver": "capsim-membrane abc123", "fluid_solver": "capsim-fluid abc"})
    with open(os.path.join(folder, "derived.txt"), "w") as f:
        f.write("  grids    = coarse ...\n" if two_grids else "  grid     = 80 x 80 x 80 nodes, one block\n")


with tempfile.TemporaryDirectory() as top:
    a, b = os.path.join(top, "a"), os.path.join(top, "b")
    make_run(a, 1.0, True)
    make_run(b, 0.8, False)
    runs = [(folder, plot_runs.load_run(folder)[1]) for folder in (a, b)]
    names = plot_runs.labels(runs)
    check(names == ["NH, G = 0.05, tau = 1, 2 grids", "NH, G = 0.05, tau = 0.8, 1 grid"], f"labels {names}")
    single = plot_runs.labels(runs[:1])[0]
    check(all(t in single for t in ("a/dx = 8", "2562 nodes", "tau = 1", "2 grids", "capsim-membrane",
                                    "capsim-fluid")), f"one run's label {single}")
    wrapped = plot_runs.wrap_degrees(np.array([-1030.0, -90.0, 90.0, 91.0, 45.0]))
    check(np.allclose(wrapped, [50.0, 90.0, 90.0, -89.0, 45.0]), f"wrapped {wrapped}")
    kt = np.linspace(0, 10, 11)
    check(plot_runs.amplitude(kt, np.array([0, 0, 0, 0, 0, -10, 20, 0, 0, 0, 30.0])) == 20.0,
          "amplitude is not (max - min) / 2 over the second half")
    out = os.path.join(top, "plot.png")
    tool = os.path.join(sys.argv[1], "tools", "plot_runs.py")
    done = subprocess.run([sys.executable, tool, "-o", out, "--wrap-theta", "--label", "first", "--label",
                           "second", a, b], capture_output=True, text=True)
    check(done.returncode == 0 and os.path.getsize(out) > 1000, f"plot with --label and --wrap-theta: {done}")
    done = subprocess.run([sys.executable, tool, "-o", out, "--label", "only one", a, b], capture_output=True,
                          text=True)
    check(done.returncode != 0 and "1 --label for 2 runs" in done.stderr, f"a --label short: {done}")
print(f"plot_runs: {len(failures)} failures")
sys.exit(1 if failures else 0)
