#!/usr/bin/python3
"""A physics regression: runs a case with the real executables and checks figures of the run against
bands (tools/analyze_run.py computes them):

    run_case.py SOURCE_DIR BUILD_DIR CASE FIGURE=LOW:HIGH ...

Each band is stated, with its reason, where the test is registered (tests/regression/CMakeLists.txt).
"""
import os
import shutil
import subprocess
import sys
import tempfile

SOURCE, BUILD, CASE = sys.argv[1], sys.argv[2], sys.argv[3]
sys.path.insert(0, os.path.join(SOURCE, "tools"))
import analyze_run  # noqa: E402


def main():
    runs = tempfile.mkdtemp(prefix="capsim-regression-", dir=BUILD)
    env = dict(os.environ, CAPSIM_BUILD_DIR=BUILD, CAPSIM_NO_BUILD="1", CAPSIM_RUNS_DIR=runs)
    case = CASE if os.path.isabs(CASE) else os.path.join(SOURCE, CASE)
    done = subprocess.run([os.path.join(SOURCE, "capsim"), "run", case], env=env, capture_output=True, text=True)
    if done.returncode != 0:
        print(done.stdout[-3000:], done.stderr[-3000:])
        print(f"FAILED: ./capsim run {CASE} exited {done.returncode}; run kept in {runs}")
        return 1
    folder = os.path.join(runs, os.listdir(runs)[0])
    figures = analyze_run.figures(folder)
    failed = []
    for band in sys.argv[4:]:
        name, limits = band.split("=")
        low, high = (float(x) for x in limits.split(":"))
        value = figures[name]
        ok = low <= value <= high
        print(f"{'ok  ' if ok else 'FAIL'} {name} = {value:.6g} in [{low:g}, {high:g}]")
        if not ok:
            failed.append(name)
    if failed:
        print(f"FAILED: {', '.join(failed)}; run kept in {folder}")
        return 1
    shutil.rmtree(runs, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
