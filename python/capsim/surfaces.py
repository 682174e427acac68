"""The membrane's surfaces of a run: vtk/membrane.pvd, the series of vtk/membrane_<step>.vtp files with the
time of each (docs/running.md)."""
import os
import xml.etree.ElementTree as ET


def surfaces(run):
    """(time, path) of every membrane surface of the run folder `run`, in time order. Raises
    FileNotFoundError when the run has no vtk/membrane.pvd."""
    pvd = os.path.join(run, "vtk", "membrane.pvd")
    if not os.path.exists(pvd):
        raise FileNotFoundError(f"{run} has no vtk/membrane.pvd")
    found = [(float(d.get("timestep")), os.path.join(run, "vtk", d.get("file")))
             for d in ET.parse(pvd).getroot().iter("DataSet")]
    return sorted(found)
