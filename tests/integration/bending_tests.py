#!/usr/bin/python3
"""Bending against wrinkling in the coupled run (docs/validation.md, "Wrinkles without bending, and none with
it"): the 3:2 oblate capsule at G = 0.0125 (cases/oblate/oblate-3to2-nh.toml, a/dx_f = 8 on two grids, 2562
nodes), with the finite elements, without and with membrane.bending, its wrinkling measured by the rms
change of the dihedral angles between neighbouring triangles (the diagnostics' roughness, read by
tools/plot_profiles.py, roughness). CTest runs one test per invocation:

    bending_tests.py SOURCE_DIR BUILD_DIR TEST_NAME
"""
import os
import sys

from harness import *  # noqa: F401,F403 (the shared helpers of every integration test)

CASE = os.path.join(SOURCE, "cases", "oblate", "oblate-3to2-nh.toml")


def wrinkling(runs, bending, kt_end=20):
    """The largest rms dihedral change (degrees) over the run of the case at G = 0.0125 with `bending`."""
    sys.path.insert(0, os.path.join(SOURCE, "tools"))
    from plot_profiles import roughness
    name = f"bending-{bending}"
    folder_runs = os.path.join(runs, name)
    os.makedirs(folder_runs)
    extra = f"[capsule]\nG = 0.0125\n[flow]\nkt_end = {kt_end}\n[membrane]\nbending = {bending}\n"
    folder, _ = finished_run(folder_runs, extra, name, CASE, 900)
    kts, rms = roughness(folder)
    print(f"bending {bending}: rms dihedral change {rms[-1]:.2f} deg at kt {kts[-1]:.3g}, largest {max(rms):.2f}")
    return max(rms)


def test_wrinkles_need_bending(runs):
    """Without bending the tumbling capsule's membrane wrinkles where it is compressed, at each flip: the rms
    dihedral change (the diagnostics' roughness, every row) peaks at 2.9 and 4.7 degrees at the flips of kt
    10.4 and 17.4 (measured; 2.6 and 4.5 in the surfaces every kt), and the test asks for more than 3.5 by kt
    20; with bending = 0.01 (kappa / (G_s a^2)) it grows smoothly to 1.06 degrees by kt 20 (measured), and
    the test asks for less than 2. The two runs are each other's proof that the
    measure can tell."""
    without, with_bending = wrinkling(runs, 0.0), wrinkling(runs, 0.01)
    check(without > 3.5, f"no wrinkles without bending: {without:.2f} deg")
    check(with_bending < 2.0, f"wrinkles with bending: {with_bending:.2f} deg")


if __name__ == "__main__":
    sys.exit(main(globals()))
