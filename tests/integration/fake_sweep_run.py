#!/usr/bin/python3
"""A stand-in for ./capsim run in the sweep tests (CAPSIM_SWEEP_RUNNER): instead of a run it writes the
file a finished run leaves for a sweep, summary.json (tools/run_summary.py), with a mode set by the case's G:
tumbling below 0.0221 (the paper's transition for the 3:2 NH capsule lies near there), swinging above, and
intermittent inside FAKE_INTERMITTENT=LO:HI when that is set. It counts its calls in FAKE_CALLS (a file)."""
import json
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
summary = {"format_version": 1, "case": "fake",
           "motion": {"mode": mode, "window_kt": [0, 10], "rows": 10, "mean_D": 0.1, "amplitude_D": 0.01,
                      "mean_theta_deg": 10.0, "amplitude_theta_deg": 5.0, "flips": 0, "reversals": 4,
                      "period_kt": 5.0, "note": "stand-in"},
           "timing": {"steps": 10, "seconds": 0.01, "ms_per_step": 1.0}}
with open(os.path.join(folder, "summary.json"), "w") as f:
    json.dump(summary, f)
with open(os.environ["FAKE_CALLS"], "a") as f:
    f.write(f"{G}\n")
