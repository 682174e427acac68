#!/usr/bin/python3
"""The tank-treading period of a run's membrane, beside the period of its swinging (docs/validation.md, oblate capsules):

    tools/tank_treading.py RUN [--since KT]

A tank-treading membrane turns around the capsule's centre while the shape stays (or swings about its mean
inclination). The period of that turn is measured on the nodes near the shear plane (|y - y_c| < 0.15 a at
the first surface used): each node's angle around the centroid in the (x, z) plane, unwrapped over the
surfaces from --since on (default: the start of the motion classifier's window, from the run's summary), a straight line fitted to it; the
period is 2 pi over the median rate, in units of kt. An oblate capsule that swings returns to the same shape
after half a turn of its membrane (its shape has that symmetry), so its swinging period is half the
tank-treading period (Skotheim & Secomb 2007; Walter, Rehage & Leonhard 2001): the ratio is printed.

The surfaces are vtk/membrane_<step>.vtp (read by tools/plot_profiles.py); they must be close enough in time
that a node turns by less than a quarter turn between two of them (checked).
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))
from capsim import SummaryError, load_diagnostics, read_summary  # noqa: E402 (the readers of the run folder)
from plot_profiles import read_vtp, surfaces  # noqa: E402 (the one reader of capsim's surfaces)


def fail(message):
    sys.exit(f"tank_treading: {message}")


def tank_treading_period(times, positions, radius, band=0.15):
    """The period (in the units of `times`) of the membrane's turn, from node positions at those times
    (a list of N x 3 arrays, the same nodes in the same order), and the spread of the nodes' periods (the
    half-width of their middle half, relative). Raises ValueError when fewer than 3 surfaces are given or a
    node turns by more than a quarter turn between two of them (the unwrapping would be ambiguous)."""
    if len(times) < 3:
        raise ValueError(f"{len(times)} surfaces: at least 3 are needed")
    first = positions[0]
    centre = first.mean(axis=0)
    equator = np.abs(first[:, 1] - centre[1]) < band * radius
    if not equator.any():
        raise ValueError("no node near the shear plane")
    angles = []
    for p in positions:
        c = p.mean(axis=0)
        d = p[equator] - c
        angles.append(np.arctan2(d[:, 2], d[:, 0]))
    angles = np.array(angles)  # surfaces x nodes
    steps = np.diff(angles, axis=0)
    steps = (steps + np.pi) % (2 * np.pi) - np.pi  # the shortest way round
    if np.abs(steps).max() > np.pi / 2:
        raise ValueError(f"a node turns by {np.degrees(np.abs(steps).max()):.0f} degrees between two surfaces: "
                         "write surfaces more often (output.surface_every_kt)")
    unwrapped = angles[0] + np.vstack([np.zeros(angles.shape[1]), np.cumsum(steps, axis=0)])
    t = np.asarray(times, dtype=float)
    rates = np.polyfit(t, unwrapped, 1)[0]  # one slope per node
    periods = 2 * np.pi / np.abs(rates)
    q1, median, q3 = np.percentile(periods, [25, 50, 75])
    return median, (q3 - q1) / 2 / median, int(equator.sum())


def motion_window(run):
    """The start of the motion classifier's window and its period, if it names one (the run's summary)."""
    try:
        motion = read_summary(run)["motion"]
    except SummaryError:
        return None, None
    return motion["window_kt"][0], motion["period_kt"]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("run")
    p.add_argument("--since", type=float, default=None, help="kt from which on (default: the motion classifier's window)")
    args = p.parse_args()
    if not os.path.isdir(args.run):
        fail(f"{args.run} is not a folder")
    start, swing = motion_window(args.run)
    since = args.since if args.since is not None else (start if start is not None else 0.0)
    if not os.path.exists(os.path.join(args.run, "diagnostics.h5")):
        fail(f"{args.run} is not a run folder: it has no diagnostics.h5")
    radius = float(load_diagnostics(args.run)[1]["radius"])
    chosen = [(kt, path) for kt, path in surfaces(args.run) if kt >= since]
    try:
        period, spread, nodes = tank_treading_period([kt for kt, _ in chosen],
                                                     [read_vtp(path)[0] for _, path in chosen], radius)
    except ValueError as e:
        fail(f"{args.run}: {e}")
    print(f"tank-treading period: kt {period:.3f} (median of {nodes} nodes near the shear plane, "
          f"+-{100 * spread:.1f}%; {len(chosen)} surfaces from kt {chosen[0][0]:g} to {chosen[-1][0]:g})")
    if swing:  # the summary gives 0 when the classifier names no period (an undetermined run)
        print(f"swinging period (the run's summary): kt {swing:.3f}, {swing / period:.3f} of the tank-treading period "
              "(half for an oblate capsule)")


if __name__ == "__main__":
    main()
