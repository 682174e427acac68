#!/usr/bin/python3
"""tools/tank_treading.py against a membrane whose turn is known: nodes of a sphere turning about the y axis
with an angular speed that varies along the turn (as on a swinging ellipsoid, where a node slows on the long
axis), sampled at the spacing of a run's surfaces. The period must come out within 1% (the fit of a line to
an angle that wobbles by +-0.3 rad over 2.5 turns), and too sparse a sampling must be refused.

    test_tank_treading.py SOURCE_DIR
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(sys.argv[1], "tools"))
from tank_treading import tank_treading_period  # noqa: E402

rng = np.random.default_rng(7)
radius, period = 8.0, 22.0
omega = 2 * np.pi / period
u = rng.normal(size=(2000, 3))
sphere = radius * u / np.linalg.norm(u, axis=1)[:, None] + np.array([40.0, 40.0, 40.0])


def at(t):
    """The nodes at time t: each turned clockwise about y by omega t plus a wobble at twice the frequency."""
    d = sphere - sphere.mean(axis=0)
    phase0 = np.arctan2(d[:, 2], d[:, 0])
    turn = -(omega * t + 0.3 * np.sin(2 * (omega * t + phase0)) - 0.3 * np.sin(2 * phase0))
    c, s = np.cos(turn), np.sin(turn)
    out = d.copy()
    out[:, 0] = c * d[:, 0] - s * d[:, 2]
    out[:, 2] = s * d[:, 0] + c * d[:, 2]
    return out + np.array([40.0, 41.0, 39.0])  # the capsule drifts a little: the centroid moves with it


times = np.arange(30.0, 60.0 + 1e-9, 1.0)
measured, spread, nodes = tank_treading_period(list(times), [at(t) for t in times], radius)
error = abs(measured - period) / period
print(f"period {measured:.4f} against {period} ({100 * error:.2f}%), spread {100 * spread:.2f}%, {nodes} nodes")
if not (error < 0.01 and nodes > 100):
    sys.exit(f"FAILED: period {measured} against {period}, {nodes} nodes")
try:
    sparse = np.arange(30.0, 60.0, 7.0)  # a node turns by 115 degrees between surfaces
    tank_treading_period(list(sparse), [at(t) for t in sparse], radius)
    sys.exit("FAILED: surfaces kt 7 apart were not refused")
except ValueError as e:
    print(f"refused as it should be: {e}")
