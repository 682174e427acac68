"""A run folder's summary, as the coupler computes it (coupler/include/capsim/coupler/run_summary.hpp): the
motion mode and its evidence, the steady D and theta (the means over the motion classifier's window), the
largest changes, the mesh's drift and, for a finished run, the time split. The coupler writes it as
summary.json when a run ends; for a run without one (still running, killed, stopped), `capsim-coupler
--summary RUN` computes the same from the run's diagnostics.h5. Tools read the summary here and never
parse the text files or define "steady" again."""
import json
import os
import subprocess


class SummaryError(Exception):
    pass


def coupler_program(build=None):
    build = build or os.environ.get("CAPSIM_BUILD_DIR") or os.path.join(
        os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "build")
    return os.path.join(build, "bin", "capsim-coupler")


def finished(run):
    """Whether the run got to its end: its summary.json has the time split of all its steps."""
    path = os.path.join(run, "summary.json")
    if not os.path.isfile(path):
        return False
    with open(path) as f:
        return json.load(f).get("timing") is not None


def read_summary(run, build=None):
    """The summary of the run folder `run`: its summary.json, else the coupler's --summary of its
    diagnostics.h5 (timing then null). Raises SummaryError with the coupler's message when neither can be
    had."""
    path = os.path.join(run, "summary.json")
    if os.path.isfile(path):
        with open(path) as f:
            return json.load(f)
    done = subprocess.run([coupler_program(build), "--summary", run], capture_output=True, text=True)
    if done.returncode != 0:
        raise SummaryError(f"{run}: no summary.json, and {done.stderr.strip() or done.stdout.strip()}")
    return json.loads(done.stdout)
