#!/usr/bin/python3
"""A stand-in for ./capsim run in the sweep tests (CAPSIM_SWEEP_RUNNER): instead of a run it writes the
two files a finished run leaves for a sweep, motion.txt and timing.txt, with a mode set by the case's G:
tumbling below 0.0221 (the paper's transition for the 3:2 NH capsule lies near there), swinging above, and
intermittent inside FAKE_INTERMITTENT=LO:HI when that is set. It counts its calls in FAKE_CALLS (a file)."""
import os
import sys
import tomllib

case = sys.argv[1]
with open(case, "rb") as f:
    G = tomllib.load(f)["capsule"]["G"]
mode = "tumbling" if G < 0.0221 else "swinging"
band = os.environ.get("FAKE_INTERMITTENT")
if band:
    lo, hi = (float(x) for x in band.split(":"))
    if lo <= G <= hi:
        mode = "intermittent"
folder = os.path.join(os.environ["CAPSIM_RUNS_DIR"], os.path.splitext(os.path.basename(case))[0] + "-fake")
os.makedirs(folder, exist_ok=True)
with open(os.path.join(folder, "motion.txt"), "w") as f:
    f.write(f"mode: {mode}\nD: mean 0.1, amplitude 0.01\ntheta: mean 10 deg, amplitude 5 deg\nflips: 0\n"
            "period (kt): 5\nnote: stand-in\n")
with open(os.path.join(folder, "timing.txt"), "w") as f:
    f.write("time per step: 1.0 ms = ..., over 10 steps\n")
with open(os.environ["FAKE_CALLS"], "a") as f:
    f.write(f"{G}\n")
