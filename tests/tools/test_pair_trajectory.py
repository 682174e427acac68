#!/usr/bin/python3
"""tools/pair_trajectory.py against a run whose offsets are known: a diagnostics.h5 of two capsules whose
centroids follow dx1 = -8 a + 2 a kt / 5 along x (each reaching past x = 96, the periodic face of a 16 a box,
unwrapped as the coupler writes them) and dx2 = a (0.5 + 0.3 exp(-(dx1 / 2a)^2)) along z, compared with a reference read at
points of that same curve: every difference must be below 1e-4 (the interpolation's error on rows 0.002 kt
apart), the peak at dx1 = 0, and a reference shifted by 0.05 must give 0.05; the same run against a time
series of the first capsule's half of dx2 shifted by 0.01 must give 0.01.

    test_pair_trajectory.py SOURCE_DIR
"""
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

tool = os.path.join(sys.argv[1], "tools", "pair_trajectory.py")
a = 6.0
kt = np.arange(0.0, 40.0 + 1e-9, 0.002)
dx1 = -8 * a + 2 * a * kt / 5
dx2 = a * (0.5 + 0.3 * np.exp(-(dx1 / (2 * a)) ** 2))


def curve(x):
    return 0.25 + 0.15 * np.exp(-x ** 2)


failures = 0
with tempfile.TemporaryDirectory() as folder:
    run = os.path.join(folder, "run")
    os.makedirs(run)
    with h5py.File(os.path.join(run, "diagnostics.h5"), "w") as f:
        f.attrs["capsule_names"] = "upper,lower"
        f.attrs["radius"] = a
        f["kt"] = kt
        # Each capsule moves half the offset, about the box's centre; x runs past the box (unwrapped).
        f["centroid_x@upper"], f["centroid_x@lower"] = 80 + dx1 / 2, 80 - dx1 / 2
        f["centroid_z@upper"], f["centroid_z@lower"] = 48 + dx2 / 2, 48 - dx2 / 2
    for shift, expected in ((0.0, 0.0), (0.05, 0.05)):
        reference = os.path.join(folder, "reference.csv")
        points = np.linspace(-3.5, 3.5, 15)
        with open(reference, "w") as f:
            f.write("# a comment line, as the committed references have\ndx1_over_2a,dx2_over_2a\n")
            f.writelines(f"{x},{curve(x) - shift}\n" for x in points)
        done = subprocess.run([sys.executable, tool, run, "--reference", reference], capture_output=True, text=True)
        out = done.stdout
        worst = [line for line in out.splitlines() if "largest |run - reference|" in line]
        if done.returncode != 0 or not worst:
            print(f"FAILED: the tool did not compare (exit {done.returncode}):\n{out}\n{done.stderr}")
            failures += 1
            continue
        got = float(worst[0].split("largest |run - reference|")[1].split(";")[0])
        if abs(got - expected) > 1e-4:
            print(f"FAILED: largest difference {got} against {expected} for a reference shifted by {shift}")
            failures += 1
        if shift == 0.0 and "peak 0.4000 at dx1/2a -0.000" not in out and "peak 0.4000 at dx1/2a 0.000" not in out:
            print(f"FAILED: the peak is not 0.4 at dx1 = 0:\n{out}")
            failures += 1
    print(out)
    # The time series kind: the first capsule's half of dx2 against kt, dx1 / 2a = -4 + kt / 5 here.
    times = np.linspace(1.0, 39.0, 12)
    with open(reference, "w") as f:
        f.write("kt,z_over_2a\n")
        f.writelines(f"{t},{curve(-4 + t / 5) / 2 - 0.01}\n" for t in times)
    done = subprocess.run([sys.executable, tool, run, "--reference", reference], capture_output=True, text=True)
    worst = [line for line in done.stdout.splitlines() if "largest |run - reference|" in line]
    got = float(worst[0].split("largest |run - reference|")[1].split(";")[0]) if worst else float("nan")
    if done.returncode != 0 or not abs(got - 0.01) < 1e-4:
        print(f"FAILED: the time series gave {got} against 0.01:\n{done.stdout}\n{done.stderr}")
        failures += 1
    # Two references: the trajectory shifted by 0.05 and the time series; each run is compared with each
    # reference of one kind, and a mix of kinds is refused naming both files.
    shifted = os.path.join(folder, "shifted.csv")
    with open(shifted, "w") as f:
        f.write("dx1_over_2a,dx2_over_2a\n")
        f.writelines(f"{x},{curve(x) - 0.05}\n" for x in np.linspace(-3.5, 3.5, 15))
    exact = os.path.join(folder, "exact.csv")
    with open(exact, "w") as f:
        f.write("dx1_over_2a,dx2_over_2a\n")
        f.writelines(f"{x},{curve(x)}\n" for x in np.linspace(-3.5, 3.5, 15))
    done = subprocess.run([sys.executable, tool, run, "--reference", shifted, "--reference", exact],
                          capture_output=True, text=True)
    got = [float(line.split("largest |run - reference|")[1].split(";")[0])
           for line in done.stdout.splitlines() if "largest |run - reference|" in line]
    if done.returncode != 0 or len(got) != 2 or abs(got[0] - 0.05) > 1e-4 or abs(got[1]) > 1e-4:
        print(f"FAILED: two references gave {got} against [0.05, 0]:\n{done.stdout}\n{done.stderr}")
        failures += 1
    done = subprocess.run([sys.executable, tool, run, "--reference", shifted, "--reference", reference],
                          capture_output=True, text=True)
    if done.returncode == 0 or "shifted.csv: trajectory" not in done.stderr or "reference.csv: time" not in done.stderr:
        print(f"FAILED: a trajectory and a time series together were not refused with both: {done.stderr!r}")
        failures += 1
    # A run without the named capsules is refused with their names.
    done = subprocess.run([sys.executable, tool, run, "--pair", "left,right"], capture_output=True, text=True)
    if done.returncode == 0 or "upper, lower" not in done.stderr:
        print(f"FAILED: --pair left,right was not refused with the run's names: {done.stderr!r}")
        failures += 1
print("pair_trajectory: " + ("failures" if failures else "offsets and differences as constructed"))
sys.exit(1 if failures else 0)
