#!/usr/bin/python3
"""The volume budget of finished runs (docs/validation.md), from their diagnostics.h5 (Debian's h5py and numpy):

    tools/volume_budget.py RUN_FOLDER [RUN_FOLDER...] [--from KT] [--keys capsule.C,numerics.kernel,...]

Per run, one Markdown row: the swept keys (read from the run's case.toml), the volume change V/V0 - 1 at
the end, and three rates in 1/kt, fitted by least squares over kt >= KT (default 1, after the start):
  - leak: d(V/V0)/d(kt), what the capsule loses or gains;
  - flux: the part the node velocities carry, d(volume_flux)/d(kt) (the flux of the interpolated velocity
    through the membrane, coupler/volume_budget.hpp);
  - integration: the rest, d(V/V0 - 1 - volume_flux - volume_correction)/d(kt), what the time integrator
    adds (Euler's O(dt^2) per step);
and the volume restored by keep_volume over the run (volume_correction at the end).

Beside them, the two laws of docs/validation.md ("Volume of stiff membranes"), from the pressure jump
Pi = Delta p a / E the membrane holds up (the diagnostics' pressure_jump, mean over the fit):
  - compression: the liquid inside is compressed by the jump, V/V0 loses Delta p / (rho c_s^2) once,
    3 Pi nu k / G in lattice units; compared with the intercept at kt = 0 of the fit of V/V0 - 1;
  - static leak: the interpolated velocity crosses a membrane that holds up Delta p at w = KAPPA Delta p
    (measured at rest, tests/unit/fluid/test_pressurized_membrane.cpp), so the flux is
    -KAPPA (A/V) Pi nu / G per kt, with A/V = 3/a for a sphere (other shapes: not predicted).
"""
import argparse
import sys
import tomllib

import h5py
import numpy as np

KAPPA = 8.3e-4  # leak speed per unit pressure jump, lattice units (static membrane, tau = 1)


def case_value(case, dotted):
    node = case
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return "-"
        node = node[part]
    return str(node)


def budget(folder, start):
    with h5py.File(f"{folder}/diagnostics.h5", "r", swmr=True) as f:
        kt = f["kt"][()]
        change = f["volume_change"][()]
        flux = f["volume_flux"][()]
        correction = f["volume_correction"][()]
        pressure = f["pressure_jump"][()] if "pressure_jump" in f else np.full_like(kt, np.nan)
        attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
    rows = kt >= start
    if rows.sum() < 3:
        raise SystemExit(f"{folder}: fewer than 3 rows after kt = {start}")

    def rate(y):
        return float(np.polyfit(kt[rows], y[rows], 1)[0])

    nu, G, k, a = (float(attrs[key]) for key in ("nu", "G", "shear_rate", "radius"))
    pi = float(np.nanmean(pressure[rows]))  # nan in the row after the last step
    sphere = attrs.get("shape") == "sphere"
    return {
        "pressure": pi,
        "intercept": float(np.polyfit(kt[rows], change[rows], 1)[1]),
        "compression": -3.0 * pi * nu * k / G,
        "predicted_flux": -KAPPA * (3.0 / a) * pi * nu / G if sphere else float("nan"),
        "end_kt": float(kt[-1]),
        "end_change": float(change[-1]),
        "leak": rate(change),
        "flux": rate(flux),
        "integration": rate(change - flux - correction),
        "correction": float(correction[-1]),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--from", dest="start", type=float, default=1.0)
    parser.add_argument("--keys", default="capsule.law,capsule.C,capsule.G,capsule.mesh_level,numerics.kernel,"
                        "numerics.tau,numerics.integrator,numerics.refinement,capsule.keep_volume")
    args = parser.parse_args()
    keys = [k for k in args.keys.split(",") if k]
    print("| " + " | ".join(keys) + " | kt | V/V0 - 1 | leak /kt | flux /kt | integration /kt | restored | "
          "Pi | flux by the law | intercept | compression by the law |")
    print("|" + " --- |" * (len(keys) + 10))
    for folder in args.runs:
        with open(f"{folder}/case.toml", "rb") as f:
            case = tomllib.load(f)
        b = budget(folder, args.start)
        values = [case_value(case, k) for k in keys]
        print("| " + " | ".join(values) + f" | {b['end_kt']:.1f} | {b['end_change']:.2e} | {b['leak']:.2e} | "
              f"{b['flux']:.2e} | {b['integration']:.2e} | {b['correction']:.2e} | {b['pressure']:.2f} | "
              f"{b['predicted_flux']:.2e} | {b['intercept']:.2e} | {b['compression']:.2e} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
