#!/usr/bin/python3
"""Whether a tank-treading membrane stays steady over a long run (docs/validation.md, "Steady, and how it is
judged"): the sphere at G = 0.025 with Peskin's 4-point kernel and with the paper's cosine kernel to kt 8,
judged by the coupler's own verdict (summary.json's steadiness), on two grids at a/dx_f = 8 (long) and in
the tiny box (a fast proxy); the diagnostics' roughness against the same measure from the surfaces; the remedies together (Peskin's kernel, the mesh matched to the lattice) on a
sphere to kt 20 and a swinging capsule to kt 40 (long). CTest runs one test per invocation:

    steadiness_tests.py SOURCE_DIR BUILD_DIR TEST_NAME
"""
import json
import os
import sys

from harness import *  # noqa: F401,F403 (the shared helpers of every integration test)

CASE = os.path.join(SOURCE, "cases", "grid-study", "sphere-nh-G0.025-a8.toml")


# The tiny case (a = 4, box 6 a, one grid) with the edges of the a/dx_f = 8 runs (icosahedron level 3: 0.6
# spacings) and G = 0.025: the same growth with the cosine kernel in about 13 s.
PROXY = '[capsule]\nG = 0.025\nmesh_level = 3\n[output]\nsurface_every_kt = 0\nfluid_every_kt = 0\n'


def verdict(runs, kernel, base=CASE, extra="", kt_end=8, name=None, timeout=900):
    """The summary and run folder of the case `base` with `extra`, run to `kt_end` with `kernel`, in a runs
    folder of its own (`name`, else the kernel's), within `timeout` seconds."""
    name = name or kernel
    folder_runs = os.path.join(runs, name)
    os.makedirs(folder_runs)
    folder, _ = finished_run(folder_runs, extra + f'[flow]\nkt_end = {kt_end}\n[numerics]\nkernel = "{kernel}"\n',
                             name, base, timeout)
    with open(os.path.join(folder, "summary.json")) as f:
        return json.load(f), folder


def test_steady_energy(runs):
    """With Peskin's kernel the elastic energy over kt 6 to 8 changes by less than the rule's 0.5% per kt and
    the mesh does not distort (measured: +0.39% per kt, the largest element area change 0.057 to 0.060); with
    the cosine kernel of the paper's eq. 6 it rises by more than 2% per kt (measured +4.8%, the mesh
    distorting at +11% per kt) while D and theta look steady. The second run is the test's own proof that it
    can fail: the growth it guards against is there, with the other kernel."""
    (peskin, _), (cosine, _) = verdict(runs, "peskin4"), verdict(runs, "cosine4")
    rate = lambda s: s["steadiness"]["energy"]["rate_per_kt"]
    text = f"energy's rate per kt: peskin4 {rate(peskin):+.4f}, cosine4 {rate(cosine):+.4f}"
    print(text)
    check(peskin["steadiness"]["steady"] and abs(rate(peskin)) < 0.005, "Peskin's kernel is not steady: " + text)
    check(not peskin["mesh"]["distorting"], "the mesh distorts with Peskin's kernel")
    check(not cosine["steadiness"]["steady"] and rate(cosine) > 0.02, "the cosine kernel's growth is gone: " + text)
    check(cosine["motion"]["mode"] == "tank-treading, not steady", f"cosine4: {cosine['motion']['mode']}")


def test_steady_energy_proxy(runs):
    """The fast proxy of steady_energy in the tiny box: Peskin's kernel steady (measured +0.19% per kt over kt
    6 to 8, the mesh not distorting), the cosine kernel not (measured +1.94% per kt, the largest element area
    change 0.093 to 0.152). The bounds, 0.5% (the rule's) and 1% per kt, lie a factor of 2.5 and 2 from
    what was measured."""
    peskin, _ = verdict(runs, "peskin4", TINY, PROXY)
    cosine, _ = verdict(runs, "cosine4", TINY, PROXY)
    rate = lambda s: s["steadiness"]["energy"]["rate_per_kt"]
    text = f"energy's rate per kt: peskin4 {rate(peskin):+.4f}, cosine4 {rate(cosine):+.4f}"
    print(text)
    check(peskin["steadiness"]["steady"] and not peskin["mesh"]["distorting"], "Peskin's kernel: " + text)
    check(rate(cosine) > 0.01 and cosine["mesh"]["distorting"], "the cosine kernel's growth is gone: " + text)


def test_roughness_column(runs):
    """The diagnostics' roughness (the coupler's, membrane/roughness.hpp) equals the same measure computed
    apart, in Python from the run's surfaces (tools/plot_profiles.py, roughness_from_surfaces), at every
    surface: the tiny box at G = 0.025 on the 642-node mesh to kt 2. The surfaces hold the positions in
    float64, so the two agree to round-off; the bound, 1e-6 degrees, is far below the roughness itself
    (tenths of a degree) and above the angles' round-off (1e-12 radians)."""
    summary, folder = verdict(runs, "peskin4", TINY, PROXY.replace("surface_every_kt = 0", "surface_every_kt = 0.25"),
                              2, "column")
    sys.path.insert(0, os.path.join(SOURCE, "tools"))
    from plot_profiles import roughness_from_surfaces
    kts, rms = roughness_from_surfaces(folder)
    with h5py.File(os.path.join(folder, "diagnostics.h5"), "r") as f:
        kt, column = f["kt"][()], f["roughness"][()]
    check(len(kts) >= 8, f"{len(kts)} surfaces")
    worst = 0.0
    for when, value in zip(kts, rms):
        row = int(np.argmin(np.abs(kt - when)))
        check(abs(kt[row] - when) < 1e-9, f"no diagnostics row at the surface of kt {when}")
        worst = max(worst, abs(column[row] - value))
    print(f"roughness at kt {kts[-1]:.3g}: {rms[-1]:.4f} deg; largest difference {worst:.2e} deg")
    check(rms[-1] > 0.1, f"the shape did not move its hinges: {rms[-1]} deg")
    check(worst < 1e-6, f"the column and the surfaces differ by {worst} deg")
    check("roughness" in summary["steadiness"] and summary["steadiness"]["roughness"]["judged"],
          "the verdict did not judge the roughness")


def kt_and_energy(folder):
    """The run's kt and elastic energy columns (the energy is NaN on rows that did not compute it)."""
    with h5py.File(os.path.join(folder, "diagnostics.h5"), "r") as f:
        return f["kt"][()], f["energy"][()]


def energy_change(folder, since=4.0):
    """The elastic energy's largest relative departure from its value at kt `since`, over the rows after it."""
    kt, energy = kt_and_energy(folder)
    after = (kt >= since) & np.isfinite(energy)
    return float(np.max(np.abs(energy[after] / energy[after][0] - 1)))


def test_steady_to_kt20_proxy(runs):
    """Peskin's kernel on edges of 1.2 spacings (icosahedron level 2 in the tiny box, G = 0.025) keeps the
    membrane steady to kt 20: its elastic energy within 2% of its value at kt 4 (measured: within 0.40%), its
    mesh not distorting. On edges of 0.6 spacings (level 3) the same kernel distorts by kt 20 (measured: the
    largest element area change 0.071 over kt 5 to 10, 0.097 over kt 15 to 20), as at the paper's resolution:
    the second run is the test's proof that it can fail."""
    coarse, folder = verdict(runs, "peskin4", TINY, PROXY.replace("mesh_level = 3", "mesh_level = 2"), 20,
                             "edges-1.2")
    coarse_change = energy_change(folder)
    fine, _ = verdict(runs, "peskin4", TINY, PROXY, 20, "edges-0.6")
    mesh = fine["mesh"]
    text = (f"edges 1.2: energy within {100 * coarse_change:.2f}% of kt 4's; edges 0.6: largest element area "
            f"change {mesh['early_max_area_change']:.3f} to {mesh['late_max_area_change']:.3f}")
    print(text)
    check(coarse_change < 0.02 and coarse["steadiness"]["steady"], "edges of 1.2 spacings not steady: " + text)
    check(fine["mesh"]["distorting"], "edges of 0.6 spacings no longer distort by kt 20: " + text)


MATCHED = os.path.join(SOURCE, "cases", "convergence")


def test_matched_mesh_to_kt20(runs):
    """The remedies at the paper's resolution (two grids, a/dx_f = 12; Peskin's kernel on the mesh matched to
    the lattice, 1442 nodes with edges of 1.2 spacings): the sphere at G = 0.025 keeps its elastic energy within
    2% of its value at kt 4 to kt 20 (measured: within 0.32%) and its largest element area change grows by
    less than 0.01 between the run's second and last quarters (measured: 0.044 to 0.050), where the paper's
    mesh (edges of 0.71 spacings) with the same kernel rises 5.5% and distorts (docs/validation.md, "The
    distortion's causes"; the proxy steady_to_kt20_proxy shows that failure in the tiny box). 502 s on a quiet
    2-core machine, more than 900 s beside another test suite: the run may take 1700 s."""
    summary, folder = verdict(runs, "peskin4", os.path.join(MATCHED, "sphere-nh-a12.toml"),
                              "[capsule]\nG = 0.025\n", 20, "matched-a12", timeout=1700)
    change, mesh = energy_change(folder), summary["mesh"]
    growth = mesh["late_max_area_change"] - mesh["early_max_area_change"]
    text = (f"energy within {100 * change:.2f}% of kt 4's; largest element area change "
            f"{mesh['early_max_area_change']:.3f} to {mesh['late_max_area_change']:.3f}")
    print(text)
    check(change < 0.02 and growth < 0.01 and summary["steadiness"]["steady"], "not steady to kt 20: " + text)


def test_matched_mesh_swinging(runs):
    """The swinging 3:2 oblate capsule (NH, G = 0.05, a/dx_f = 8 on two grids) with the remedies, to kt 40: the
    elastic energy's maximum and minimum in each swinging period over kt 10 to 40 within 2% of the first
    period's (measured: three periods of 8.22 kt, maxima within 0.05%, minima within 0.66%), where the paper's
    kernel on edges of 0.6 spacings had its maxima rise from 0.068 to 0.132 over the same run
    (docs/validation.md, "Steady, and how it is judged")."""
    summary, folder = verdict(runs, "peskin4", os.path.join(MATCHED, "oblate-3to2-nh-a8.toml"), "", 40,
                              "matched-oblate")
    check(summary["motion"]["mode"] == "swinging", f"mode {summary['motion']['mode']}")
    period = summary["motion"]["period_kt"]
    kt, energy = kt_and_energy(folder)
    extremes = []
    start = 10.0
    while start + period <= 40.0 + 1e-9:
        rows = (kt >= start) & (kt < start + period) & np.isfinite(energy)
        extremes.append((energy[rows].max(), energy[rows].min()))
        start += period
    spread = [max(abs(e[k] / extremes[0][k] - 1) for e in extremes) for k in (0, 1)]
    text = (f"{len(extremes)} periods of {period:.3f} kt: maxima within {100 * spread[0]:.2f}%, minima within "
            f"{100 * spread[1]:.2f}% of the first period's")
    print(text)
    check(len(extremes) >= 3 and max(spread) < 0.02 and not summary["mesh"]["distorting"],
          "the energy's extremes do not repeat: " + text)


if __name__ == "__main__":
    sys.exit(main(globals()))
