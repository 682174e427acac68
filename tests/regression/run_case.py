#!/usr/bin/python3
"""A physics regression: runs a case with the real executables and checks figures of the run against
bands (tools/analyze_run.py computes them):

    run_case.py SOURCE_DIR BUILD_DIR CASE FIGURE=LOW:HIGH ...
    run_case.py SOURCE_DIR BUILD_DIR CASE --against REFERENCE_CASE FIGURE=LOW:HIGH ...

With --against both cases run, one after the other, and each band bounds a difference between them:
FIGURE_rel is (case - reference) / reference, FIGURE_diff is case - reference. Each band is stated, with
its reason, where the test is registered (tests/regression/CMakeLists.txt). The figures of every run and
its wall time are printed, so that the test's log is also the validation record.
"""
import os
import shutil
import subprocess
import sys
import tempfile
import time

SOURCE, BUILD, CASE = sys.argv[1], sys.argv[2], sys.argv[3]
sys.path.insert(0, os.path.join(SOURCE, "tools"))
import analyze_run  # noqa: E402

SHOWN = ("steady_D", "steady_theta_deg", "steady_D_relative_amplitude", "initial_slope", "max_volume_change",
         "max_area_change")


def run(case, runs, name):
    """Runs `case` in folder `name` under `runs`; returns (figures, folder, seconds) or None on failure."""
    folder_parent = os.path.join(runs, name)
    os.mkdir(folder_parent)
    env = dict(os.environ, CAPSIM_BUILD_DIR=BUILD, CAPSIM_NO_BUILD="1", CAPSIM_RUNS_DIR=folder_parent)
    path = case if os.path.isabs(case) else os.path.join(SOURCE, case)
    start = time.monotonic()
    done = subprocess.run([os.path.join(SOURCE, "capsim"), "run", path], env=env, capture_output=True,
                          text=True)
    seconds = time.monotonic() - start
    if done.returncode != 0:
        print(done.stdout[-3000:], done.stderr[-3000:])
        print(f"FAILED: ./capsim run {case} exited {done.returncode}; run kept in {folder_parent}")
        return None
    folder = os.path.join(folder_parent, os.listdir(folder_parent)[0])
    figures = analyze_run.figures(folder)
    print(f"{case}: {seconds:.0f} s; " + ", ".join(f"{k} = {figures[k]:.6g}" for k in SHOWN))
    return figures, folder, seconds


def main():
    args = sys.argv[4:]
    reference_case = None
    if args and args[0] == "--against":
        reference_case, args = args[1], args[2:]
    # In the system's temporary folder, not the build folder: the run's ipc socket paths must stay under
    # the 107 characters a Unix socket allows.
    runs = tempfile.mkdtemp(prefix="capsim-regression-")
    result = run(CASE, runs, "case")
    reference = run(reference_case, runs, "reference") if reference_case and result else None
    if result is None or (reference_case and reference is None):
        return 1
    figures, folder, _ = result
    failed = []
    for band in args:
        name, limits = band.split("=")
        low, high = (float(x) for x in limits.split(":"))
        if reference_case:
            base, kind = name.rsplit("_", 1)
            value = figures[base] - reference[0][base]
            if kind == "rel":
                value /= reference[0][base]
            elif kind != "diff":
                sys.exit(f"band {name}: with --against a figure ends in _rel or _diff")
        else:
            value = figures[name]
        ok = low <= value <= high
        print(f"{'ok  ' if ok else 'FAIL'} {name} = {value:.6g} in [{low:g}, {high:g}]")
        if not ok:
            failed.append(name)
    if failed:
        print(f"FAILED: {', '.join(failed)}; runs kept in {runs}")
        return 1
    shutil.rmtree(runs, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
