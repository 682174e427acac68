"""A run's diagnostics: diagnostics.h5, one dataset per column (kt, D, theta, ...; docs/running.md), and the
run's numbers as root attributes (G, law, radius, steps, ...)."""
import os

import h5py

from ._hdf5 import attribute_value


def load_diagnostics(run):
    """The diagnostics of the run folder `run`: ({column: numpy array}, {attribute: value}), the columns in the
    file's order. Opened in single-writer/multiple-reader mode, so that a running or killed run can be read."""
    with h5py.File(os.path.join(run, "diagnostics.h5"), "r", swmr=True) as f:
        data = {name: f[name][()] for name in f["/"]}
        attrs = {key: attribute_value(value) for key, value in f.attrs.items()}
    return data, attrs
