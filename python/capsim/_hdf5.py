"""What the readers share: HDF5 attributes as Python values."""


def attribute_value(value):
    """Text attributes as str (h5py gives bytes for fixed-length strings), other values as h5py reads them."""
    return value.decode() if isinstance(value, bytes) else value
