#!/usr/bin/python3
"""The trajectory of two capsules crossing in shear: the offsets of their centroids along the flow (dx1) and
along the shear (dx2), over 2a, from each run's diagnostics.h5, against a published trajectory.

    pair_trajectory.py RUN [RUN ...] [--pair FIRST,SECOND] [--reference CSV ...] [--plot FILE] [--labels A,B,...]

dx = centroid(FIRST) - centroid(SECOND), the capsules named by --pair (default: the run's first two); x is
the flow, z the shear direction (capsim's axes; Lac, Morel & Barthes-Biesel call them x1 and x2). The
coupler writes the centroids unwrapped across the periodic faces (docs/running.md), so dx1 has no jumps. A reference is a CSV after
'#' comment lines, of one of two kinds: columns dx1_over_2a,dx2_over_2a (a trajectory, e.g.
tools/reference/lac2007_fig4b.csv), where each run's dx2 is interpolated at the reference's dx1; or kt,z_over_2a
(the first capsule's offset from the pair's midpoint along the shear, dx2 / 2, against time, e.g.
tools/reference/doddi2008_fig8c_re3.csv), where the run's is interpolated at the reference's kt. The
differences are printed, with the largest, the peak and the last point; --reference given again compares each
run with each reference (all of one kind) and draws them all. Runs of /usr/bin/python3 with
Debian's h5py and numpy.
"""
import argparse
import csv
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))
from capsim import capsule_columns, capsule_names, load_diagnostics  # noqa: E402


def offsets(folder, pair):
    """(kt, dx1 / 2a, dx2 / 2a, names) of the run in `folder`."""
    if not os.path.exists(os.path.join(folder, "diagnostics.h5")):
        sys.exit(f"pair_trajectory: {folder} has no diagnostics.h5")
    data, attrs = load_diagnostics(folder)
    names = capsule_names(data, attrs)
    first, second = pair if pair else (names + [""])[:2]
    if len(names) < 2 or first not in names or second not in names:
        sys.exit(f"pair_trajectory: {folder} has the capsules {', '.join(names)}, not {first} and {second}")
    a, b = capsule_columns(data, attrs, first), capsule_columns(data, attrs, second)
    diameter = 2.0 * float(attrs["radius"])
    dx1 = (a["centroid_x"] - b["centroid_x"]) / diameter
    dx2 = (a["centroid_z"] - b["centroid_z"]) / diameter
    keep = np.isfinite(dx1) & np.isfinite(dx2)
    return a["kt"][keep], dx1[keep], dx2[keep], (first, second)


REFERENCE_KINDS = {("dx1_over_2a", "dx2_over_2a"): "trajectory", ("kt", "z_over_2a"): "time"}


def read_reference(path):
    """(kind, x, y): a trajectory's dx1 / 2a and dx2 / 2a, or a time series' kt and z / 2a."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    for columns, kind in REFERENCE_KINDS.items():
        if rows and all(c in rows[0] for c in columns):
            return kind, np.array([float(r[columns[0]]) for r in rows]), np.array([float(r[columns[1]]) for r in rows])
    sys.exit(f"pair_trajectory: {path} needs the columns " + " or ".join(",".join(c) for c in REFERENCE_KINDS))


def compare(label, x, y, ref_x, ref_y, name):
    """Prints the run's y at the reference's x (`name` the abscissa); returns the largest |difference| where
    the run reaches."""
    if np.any(np.diff(x) <= 0):
        print(f"  {label}: {name} does not grow at every row (the capsules stalled or turned back); "
              f"compared where it does")
        order = np.maximum.accumulate(x)
        keep = np.concatenate(([True], np.diff(order) > 0))
        x, y = x[keep], y[keep]
    print(f"  {name:>8} {'reference':>10} {'run':>8} {'run - ref':>10}")
    worst = 0.0
    for xi, yi in zip(ref_x, ref_y):
        if xi < x[0] or xi > x[-1]:
            print(f"  {xi:8.3f} {yi:10.4f} {'-':>8} {'(outside the run)':>10}")
            continue
        got = float(np.interp(xi, x, y))
        worst = max(worst, abs(got - yi))
        print(f"  {xi:8.3f} {yi:10.4f} {got:8.4f} {got - yi:+10.4f}")
    return worst


def plot(curves, references, kind, path):
    """Writes the runs' curves and the references' points (markers in turn), all of `kind`, to the image
    `path`."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 3.2))
    for label, x, y in curves:
        ax.plot(x, y, label=label)
    for (ref_path, (_, rx, ry)), marker in zip(references, "osD^v"):
        ax.plot(rx, ry, "k" + marker, mfc="none", ms=5, label=os.path.basename(ref_path))
    time_series = kind == "time"
    ax.set_xlabel("kt" if time_series else "dx1 / 2a (flow)")
    ax.set_ylabel("z / 2a of the first capsule (shear)" if time_series else "dx2 / 2a (shear)")
    ax.grid(True)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--pair", help="FIRST,SECOND: the capsules' names (default: the run's first two)")
    parser.add_argument("--reference", action="append", default=[],
                        help="CSV of dx1_over_2a,dx2_over_2a (a trajectory) or of kt,z_over_2a (the first capsule's "
                             "half of dx2 against time); given again, each run is compared with each, all of one kind")
    parser.add_argument("--plot", help="write the trajectories to this image")
    parser.add_argument("--labels", help="the runs' names in the output, comma-separated (default: their folders)")
    args = parser.parse_args()
    labels = args.labels.split(",") if args.labels else [os.path.basename(os.path.normpath(r)) for r in args.runs]
    if len(labels) != len(args.runs):
        sys.exit(f"pair_trajectory: {len(labels)} labels for {len(args.runs)} runs")
    pair = args.pair.split(",") if args.pair else None
    if pair is not None and len(pair) != 2:
        sys.exit("pair_trajectory: --pair takes two names, FIRST,SECOND")
    references = [(path, read_reference(path)) for path in args.reference]
    if len({ref[0] for _, ref in references}) > 1:
        sys.exit("pair_trajectory: the references mix a trajectory (dx1, dx2) and a time series (kt, z): "
                 + ", ".join(f"{path}: {ref[0]}" for path, ref in references))
    kind = references[0][1][0] if references else "trajectory"
    curves = []
    for folder, label in zip(args.runs, labels):
        kt, dx1, dx2, names = offsets(folder, pair)
        peak = int(np.argmax(dx2))
        print(f"{label}: {names[0]} - {names[1]}, kt {kt[0]:.2f} to {kt[-1]:.2f}: dx2/2a from {dx2[0]:.4f} "
              f"(dx1/2a {dx1[0]:.3f}), peak {dx2[peak]:.4f} at dx1/2a {dx1[peak]:.3f} (kt {kt[peak]:.2f}), "
              f"last {dx2[-1]:.4f} at dx1/2a {dx1[-1]:.3f}")
        x, y, name = (dx1, dx2, "dx1/2a") if kind == "trajectory" else (kt, dx2 / 2, "kt")
        for path, (_, rx, ry) in references:
            if len(references) > 1:
                print(f"  against {os.path.basename(path)}:")
            worst = compare(label, x, y, rx, ry, name)
            ref_peak = int(np.argmax(ry))
            print(f"  largest |run - reference| {worst:.4f}; the reference's largest {ry[ref_peak]:.4f} at "
                  f"{name} {rx[ref_peak]:.3f}, its last {ry[-1]:.4f}")
        curves.append((label, x, y))
    if args.plot:
        plot(curves, references, kind, args.plot)


if __name__ == "__main__":
    main()
