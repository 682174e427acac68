#!/usr/bin/python3
"""Shear-plane profiles of the membrane (the paper's Fig. 6) and how wrinkled it is, from a run's surfaces:

    tools/plot_profiles.py RUN [RUN...] --kt 5,10,20 [-o profiles.png] [--roughness roughness.png]

For each run (a row) and each kt asked for (a column, the nearest surface written), the section of the
membrane by the plane y = y_c through its centre, in the shear plane (x, z), in units of a. --roughness
plots, against kt, the root mean square change of the dihedral angle between neighbouring triangles since the
first surface (the reference shape): a smooth deformation changes these angles by a few tenths of a degree,
wrinkles (folds of a few mesh spacings, which a membrane without bending resistance makes where it is
compressed) by much more. It is the diagnostics' roughness column where the run has one (the coupler's,
membrane/roughness.hpp), else computed here from the surfaces, for runs written before the column. The surfaces are vtk/membrane_<step>.vtp (VTK XML, zlib-compressed appended data), read with numpy
alone; their times come from vtk/membrane.pvd. Debian's python3 with numpy and matplotlib.
"""
import argparse
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))
import capsim  # noqa: E402 (the readers of the run folder)


def fail(message):
    sys.exit(f"plot_profiles: {message}")


def read_vtp(path):
    """The points (N x 3) and triangles (T x 3) of a surface capsim wrote (the capsim package's reader)."""
    try:
        return capsim.read_surface(path)
    except (OSError, ValueError) as e:
        fail(str(e))


def surfaces(run):
    """(kt, path) of every surface of a run, in time order (the capsim package's reader of vtk/membrane.pvd)."""
    try:
        return capsim.surfaces(run)
    except FileNotFoundError as e:
        fail(str(e))


def section(points, triangles, y):
    """The segments (S x 2 x 2, in x and z) where the plane at y cuts the triangles."""
    d = points[triangles, 1] - y  # T x 3
    segments = []
    for t in np.nonzero((d.min(axis=1) < 0) & (d.max(axis=1) > 0))[0]:
        ends = []
        for a, b in ((0, 1), (1, 2), (2, 0)):
            if (d[t, a] < 0) != (d[t, b] < 0):
                s = d[t, a] / (d[t, a] - d[t, b])
                p = points[triangles[t, a]] + s * (points[triangles[t, b]] - points[triangles[t, a]])
                ends.append((p[0], p[2]))
        if len(ends) == 2:
            segments.append(ends)
    return np.array(segments)


def hinges(triangles):
    """For every edge shared by two triangles: the two outer nodes and the edge's nodes (i, j, k, l)."""
    opposite = {}
    for t in triangles:
        for e in range(3):
            opposite[(t[e], t[(e + 1) % 3])] = t[(e + 2) % 3]
    out = [(k, j, i, opposite[(i, j)]) for (j, i), k in opposite.items() if j < i and (i, j) in opposite]
    return np.array(out)


def dihedrals(points, h):
    """The dihedral angle of each hinge (Blondel & Karplus, as membrane/spring_network.cpp)."""
    xi, xj, xk, xl = (points[h[:, c]] for c in range(4))
    F, G, H = xi - xj, xj - xk, xl - xk
    A, B = np.cross(F, G), np.cross(H, G)
    g = np.linalg.norm(G, axis=1)
    return np.arctan2(np.einsum("ij,ij->i", np.cross(B, A), G) / g, np.einsum("ij,ij->i", A, B))


def roughness(run):
    """The membrane's wrinkling against time, (kt, rms in degrees): the diagnostics' roughness column at every
    row, else roughness_from_surfaces."""
    data, _ = capsim.load_diagnostics(run)
    if "roughness" in data:
        return [float(k) for k in data["kt"]], [float(r) for r in data["roughness"]]
    return roughness_from_surfaces(run)


def roughness_from_surfaces(run):
    """For every surface of the run: (kt, and the rms over the hinges of the change of the dihedral angle since
    the first surface, in degrees), computed here, apart from the coupler's."""
    series = surfaces(run)
    reference, triangles = read_vtp(series[0][1])
    h = hinges(triangles)
    phi0 = dihedrals(reference, h)
    kts, rms = [], []
    for kt, path in series:
        points, _ = read_vtp(path)
        change = np.angle(np.exp(1j * (dihedrals(points, h) - phi0)))  # wrapped to (-pi, pi]
        kts.append(kt)
        rms.append(float(np.degrees(np.sqrt(np.mean(change ** 2)))))
    return kts, rms


def label(run):
    case = os.path.join(run, "case.toml")
    text = open(case).read() if os.path.exists(case) else ""
    g = re.search(r"^G\s*=\s*([0-9.eE+-]+)", text, re.M)
    b = re.search(r"^bending\s*=\s*([0-9.eE+-]+)", text, re.M)
    solver = re.search(r'^solver\s*=\s*"([^"]+)"', text, re.M)
    radius = re.search(r"^radius\s*=\s*([0-9.eE+-]+)", text, re.M)
    tau = re.search(r"^tau\s*=\s*([0-9.eE+-]+)", text, re.M)
    parts = [f"G = {g.group(1)}" if g else os.path.basename(run.rstrip("/"))]
    if radius:
        parts.append(f"a/dx_f = {radius.group(1)}")
    if tau:
        parts.append(f"tau_f = {tau.group(1)}")
    if solver:
        parts.append(solver.group(1))
    parts.append(f"bending {b.group(1)}" if b else ("no bending" if solver else "finite elements"))
    return ", ".join(parts)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("runs", nargs="+")
    p.add_argument("--kt", default="", help="comma-separated times of the profiles")
    p.add_argument("-o", "--output", default="profiles.png")
    p.add_argument("--roughness", help="also plot the dihedral-angle change against kt to this file")
    args = p.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = [r.rstrip("/") for r in args.runs]
    times = [float(t) for t in args.kt.split(",") if t] or [surfaces(runs[0])[-1][0]]
    fig, axes = plt.subplots(len(runs), len(times), figsize=(2.6 * len(times), 2.6 * len(runs)), squeeze=False)
    for r, run in enumerate(runs):
        series = surfaces(run)
        first_points, triangles = read_vtp(series[0][1])
        radius = np.cbrt(np.prod(np.ptp(first_points, axis=0)) / 8.0)  # of the reference shape's box
        for c, kt in enumerate(times):
            when, path = min(series, key=lambda s: abs(s[0] - kt))
            points, triangles = read_vtp(path)
            mid = points.mean(axis=0)
            segments = (section(points, triangles, mid[1]) - mid[[0, 2]]) / radius
            ax = axes[r][c]
            for s in segments:
                ax.plot(s[:, 0], s[:, 1], "k-", lw=0.8)
            ax.set_aspect("equal")
            ax.set_xlim(-1.8, 1.8)
            ax.set_ylim(-1.8, 1.8)
            ax.set_title(f"kt = {when:.3g}", fontsize=9)
            ax.tick_params(labelsize=7)
            if c == 0:
                ax.set_ylabel(label(run).replace(", a/dx_f", "\na/dx_f") + "\nz / a", fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("x / a", fontsize=8)
    fig.tight_layout()
    fig.savefig(args.output, dpi=130)
    print(f"plot_profiles: {args.output}")

    if args.roughness:
        fig, ax = plt.subplots(figsize=(6, 3.5))
        for run in runs:
            kts, rms = roughness(run)
            ax.plot(kts, rms, label=label(run))
            print(f"{run}: rms dihedral change {rms[-1]:.2f} deg at kt {kts[-1]:.3g}, largest {max(rms):.2f}")
        ax.set_xlabel("kt")
        ax.set_ylabel("rms dihedral-angle change (deg)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(args.roughness, dpi=130)
        print(f"plot_profiles: {args.roughness}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
