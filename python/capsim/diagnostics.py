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


def capsule_names(data, attrs):
    """The capsules of diagnostics read by load_diagnostics, in the case's order: the attribute capsule_names,
    or the one capsule of a run whose columns have no suffix."""
    names = attrs.get("capsule_names", "")
    names = [name for name in str(names).split(",") if name]
    return names if len(names) > 1 else names[:1] or ["capsule1"]


def capsule_columns(data, attrs, name):
    """One capsule's columns under the plain names (D, theta, ...), with the run's own (step, kt, max_mach,
    mass_drift): a run of several capsules names them <column>@<capsule> (docs/running.md). A run of one
    capsule gives its columns as they are. Raises KeyError naming the capsules there are."""
    names = capsule_names(data, attrs)
    if len(names) == 1:
        if name != names[0]:
            raise KeyError(f"no capsule {name!r}: the run has {names[0]!r}")
        return dict(data)
    if name not in names:
        raise KeyError(f"no capsule {name!r}: the run has {', '.join(names)}")
    suffix = "@" + name
    columns = {key: value for key, value in data.items() if "@" not in key}
    columns.update({key[: -len(suffix)]: value for key, value in data.items() if key.endswith(suffix)})
    return columns
