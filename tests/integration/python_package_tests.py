#!/usr/bin/python3
"""The Python package python/ (capsim): installed with pip into a temporary folder, imported in a fresh
python3 that does not see the checkout, it reads a run folder of the tiny case (its diagnostics, summary,
recording attributes and surfaces) as h5py and the files themselves give them (docs/installing.md)."""
import json
import os
import shutil
import subprocess
import sys
import textwrap

import h5py
import numpy as np

from harness import *  # noqa: F401,F403 (the shared helpers of every integration test)

# Run in the fresh interpreter: what the installed package reads of RUN, as JSON.
READER = textwrap.dedent("""
    import json, sys
    import capsim
    run = sys.argv[1]
    data, attrs = capsim.load_diagnostics(run)
    summary = capsim.read_summary(run)
    print(json.dumps({
        "file": capsim.__file__, "version": capsim.__version__,
        "columns": list(data), "kt": data["kt"].tolist(), "D": data["D"].tolist(),
        "law": attrs["law"], "steps": float(attrs["steps"]),
        "summary": summary, "finished": capsim.finished(run),
        "recording": {k: (v if isinstance(v, str) else float(v))
                      for k, v in capsim.recording_attributes(run).items()},
        "surfaces": capsim.surfaces(run),
    }))
""")


def test_python_package(runs):
    folder, _ = finished_run(runs)
    pip = subprocess.run(["/usr/bin/python3", "-m", "pip", "--version"], capture_output=True, text=True)
    check(pip.returncode == 0, f"no pip for /usr/bin/python3 (Debian's python3-pip): {pip.stderr}")
    # pip builds in the source folder: a copy keeps the checkout clean.
    source = os.path.join(runs, "python-source")
    shutil.copytree(os.path.join(SOURCE, "python"), source)
    target = os.path.join(runs, "site")
    done = subprocess.run(["/usr/bin/python3", "-m", "pip", "install", "--quiet", "--no-deps",
                           "--no-build-isolation", "--no-index", "--target", target, source],
                          capture_output=True, text=True)
    check(done.returncode == 0, f"pip install ./python: {done.returncode}\n{done.stdout}\n{done.stderr}")
    check(os.path.isfile(os.path.join(target, "capsim", "__init__.py")), f"nothing installed in {target}")
    # A fresh interpreter in an empty folder, with the target first on its path and no capsim-coupler to find
    # but the build's (the run has its summary.json, so none is run).
    env = dict(os.environ, PYTHONPATH=target, CAPSIM_BUILD_DIR=BUILD)
    empty = os.path.join(runs, "empty")
    os.mkdir(empty)
    done = subprocess.run(["/usr/bin/python3", "-c", READER, folder], capture_output=True, text=True, env=env,
                          cwd=empty)
    check(done.returncode == 0, f"the installed package: {done.returncode}\n{done.stderr}")
    got = json.loads(done.stdout)
    check(got["file"].startswith(target), f"capsim was imported from {got['file']}, not from {target}")
    with h5py.File(os.path.join(folder, "diagnostics.h5"), "r") as f:
        check(got["columns"] == list(f["/"]), f"columns {got['columns']} against {list(f['/'])}")
        check(np.array_equal(got["kt"], f["kt"][()]) and np.array_equal(got["D"], f["D"][()]),
              "kt or D differ from diagnostics.h5")
        check(got["law"] == "neo-hookean" and got["steps"] == float(f.attrs["steps"]),
              f"attributes law {got['law']}, steps {got['steps']}")
    with open(os.path.join(folder, "summary.json")) as f:
        check(got["summary"] == json.load(f), "the summary differs from summary.json")
    check(got["finished"], "a finished run read as unfinished")
    with h5py.File(os.path.join(folder, "exchange.h5"), "r") as f:
        check(got["recording"]["format"] == "capsim-exchange" and
              got["recording"]["node_count"] == float(f.attrs["node_count"]) and
              got["recording"]["case_text"] == f.attrs["case_text"],
              f"recording attributes {sorted(got['recording'])}")
    surfaces = got["surfaces"]
    check(len(surfaces) >= 2 and all(os.path.isfile(path) for _, path in surfaces) and
          [t for t, _ in surfaces] == sorted(t for t, _ in surfaces),
          f"surfaces {surfaces}")
    # A folder that is not a recording is refused, naming the file.
    done = subprocess.run(["/usr/bin/python3", "-c",
                           "import capsim, sys; capsim.recording_attributes(sys.argv[1] + '/diagnostics.h5')",
                           folder], capture_output=True, text=True, env=env, cwd=empty)
    check(done.returncode != 0 and "RecordingError" in done.stderr and "diagnostics.h5" in done.stderr,
          f"diagnostics.h5 as a recording: {done.returncode} {done.stderr[-500:]}")


if __name__ == "__main__":
    sys.exit(main(globals()))
