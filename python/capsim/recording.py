"""The exchange recording's root attributes (exchange.h5; protocol/RECORDING.md, layout): format and
format_version, coupler_version and coupler_commit, case_name and case_text, steps, node_count, schedule."""
import os

import h5py

from ._hdf5 import attribute_value

FORMAT = "capsim-exchange"


class RecordingError(Exception):
    pass


def recording_attributes(path):
    """The root attributes of a recording: `path` is the file or a run folder that holds exchange.h5. Raises
    RecordingError naming the file when it is not a capsim exchange recording."""
    if os.path.isdir(path):
        path = os.path.join(path, "exchange.h5")
    with h5py.File(path, "r", swmr=True) as f:
        attrs = {key: attribute_value(value) for key, value in f.attrs.items()}
    if attrs.get("format") != FORMAT:
        raise RecordingError(f"{path}: not a capsim exchange recording (format {attrs.get('format')!r}, "
                             f"expected {FORMAT!r})")
    return attrs
