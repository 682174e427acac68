#!/usr/bin/python3
"""D and theta against kt for one or more runs, overlaid, in the style of the paper's Figs. 4, 5, 8 and
10-12 (Debian's python3-h5py, numpy and matplotlib):

    tools/plot_runs.py [-o FILE.png] [--reference CSV] [--title TEXT] RUN_FOLDER ...

Each run is labelled from its diagnostics' attributes (law, G, C, shape, a/dx and the grids). Without -o
the figure goes to RUN_FOLDER/plot.png of the first run. --reference adds curves from a CSV file with
the columns kt and D and, optionally, theta_deg and label (one curve per label), e.g. values read off a
paper's figure. A folder that is not a run, or a run without a single diagnostics row, ends with a
message naming it.
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import analyze_run  # noqa: E402


def label(folder, attrs):
    law = attrs.get("law", "?")
    text = {"neo-hookean": "NH", "skalak": "SK"}.get(law, law)
    if law == "skalak":
        text += f" C = {float(attrs.get('C', 0)):g}"
    text += f", G = {float(attrs.get('G', float('nan'))):g}"
    shape = attrs.get("shape", "sphere")
    if shape != "sphere":
        text += f", {shape}"
    if "radius" in attrs:
        text += f", a/dx = {float(attrs['radius']):g}"
    return text


def load_run(folder):
    if not os.path.isfile(os.path.join(folder, "diagnostics.h5")):
        sys.exit(f"plot: {folder} is not a run folder (no diagnostics.h5)")
    d, attrs = analyze_run.load(folder)
    if len(d.get("kt", [])) == 0:
        sys.exit(f"plot: {folder}/diagnostics.h5 has no diagnostics rows (the run died before its first row)")
    return d, attrs


def read_reference(path):
    curves = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            if "kt" not in row or "D" not in row:
                sys.exit(f"plot: reference {path} needs the columns kt and D (has {', '.join(row)})")
            c = curves.setdefault(row.get("label") or os.path.basename(path), {"kt": [], "D": [], "theta": []})
            c["kt"].append(float(row["kt"]))
            c["D"].append(float(row["D"]))
            c["theta"].append(float(row["theta_deg"]) if row.get("theta_deg") else float("nan"))
    return curves


def main():
    summary = __doc__.split("\n\n")[0].replace("\n", " ").rstrip(":") + "."
    p = argparse.ArgumentParser(prog="./capsim plot", description=summary)
    p.add_argument("runs", nargs="+", metavar="RUN_FOLDER",
                   help="a run folder (with diagnostics.h5); several are overlaid")
    p.add_argument("-o", "--output", metavar="FILE.png",
                   help="the figure (default RUN_FOLDER/plot.png of the first run)")
    p.add_argument("--reference", metavar="CSV",
                   help="curves to add: columns kt and D, optionally theta_deg and label (one curve per label)")
    p.add_argument("--title", default="", metavar="TEXT", help="the figure's title (default none)")
    args = p.parse_args()
    fig, (ax_D, ax_theta) = plt.subplots(2, 1, sharex=True, figsize=(6.4, 6.4))
    for folder in args.runs:
        d, attrs = load_run(folder)
        name = label(folder, attrs)
        ax_D.plot(d["kt"], d["D"], lw=1.2, label=name)
        # theta is undefined for a shape with no deformation (the first row of a sphere): left out.
        defined = d["D"] > 1e-6
        ax_theta.plot(d["kt"][defined], np.degrees(d["theta"][defined]), lw=1.2, label=name)
    if args.reference:
        for name, c in read_reference(args.reference).items():
            ax_D.plot(c["kt"], c["D"], "k--", lw=0.8, label=name)
            if not all(np.isnan(c["theta"])):
                ax_theta.plot(c["kt"], c["theta"], "k--", lw=0.8)
    ax_D.set_ylabel("D")
    ax_theta.set_ylabel(r"$\theta$ (deg)")
    ax_theta.set_xlabel("kt")
    ax_D.legend(fontsize=8)
    for ax in (ax_D, ax_theta):
        ax.grid(alpha=0.3)
    if args.title:
        ax_D.set_title(args.title)
    fig.tight_layout()
    out = args.output or os.path.join(args.runs[0], "plot.png")
    fig.savefig(out, dpi=120)
    print(out)


if __name__ == "__main__":
    main()
