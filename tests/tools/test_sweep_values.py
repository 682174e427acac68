#!/usr/bin/python3
"""tools/sweep.py's --set values: split at the commas outside brackets, so that a list value (a refinement
box) is one value of the sweep, and each value read as TOML.

    test_sweep_values.py SOURCE_DIR
"""
import os
import sys

sys.path.insert(0, os.path.join(sys.argv[1], "tools"))
from sweep import parse_set  # noqa: E402

cases = {
    "capsule.G=0.0125,0.025": (("capsule", "G"), [0.0125, 0.025]),
    "numerics.refinement=[2.5, 7.5]": (("numerics", "refinement"), [[2.5, 7.5]]),
    "numerics.refinement=[3, 7],[2.5,7.5], none": (("numerics", "refinement"), [[3, 7], [2.5, 7.5], "none"]),
    "capsule.keep_volume=true,false": (("capsule", "keep_volume"), [True, False]),
}
failures = 0
for text, expected in cases.items():
    got = parse_set(text)
    if got != expected:
        print(f"FAILED: --set {text} gave {got}, expected {expected}")
        failures += 1
print(f"{len(cases) - failures} of {len(cases)} --set values read as expected")
sys.exit(1 if failures else 0)
