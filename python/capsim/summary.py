"""A run folder's summary, as the coupler computes it (coupler/include/capsim/coupler/run_summary.hpp): the
motion mode and its evidence, the steady D and theta (the means over the motion classifier's window), the
largest changes, the mesh's drift, the verdict on steadiness (the elastic energy's trend and the mesh's drift)
and, for a finished run, the time split. The coupler writes it as
summary.json when a run ends; for a run without one (still running, killed, stopped), `capsim-coupler
--summary RUN` computes the same from the run's diagnostics.h5. Tools read the summary here and never
parse the text files or define "steady" again."""
import json
import os
import shutil
import subprocess

# The checkout when the package is used in place (<checkout>/python/capsim/summary.py), else None.
_CHECKOUT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
if not os.path.isfile(os.path.join(_CHECKOUT, "python", "pyproject.toml")):
    _CHECKOUT = None


class SummaryError(Exception):
    pass


def coupler_program(build=None):
    """The capsim-coupler that computes a summary: the one in `build`/bin, else in $CAPSIM_BUILD_DIR/bin, else
    the checkout's build/bin when the package is used from a checkout, else capsim-coupler on PATH."""
    build = build or os.environ.get("CAPSIM_BUILD_DIR")
    if build:
        return os.path.join(build, "bin", "capsim-coupler")
    if _CHECKOUT is not None:
        in_checkout = os.path.join(_CHECKOUT, "build", "bin", "capsim-coupler")
        if os.path.isfile(in_checkout):
            return in_checkout
    return shutil.which("capsim-coupler") or "capsim-coupler"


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
    program = coupler_program(build)
    try:
        done = subprocess.run([program, "--summary", run], capture_output=True, text=True)
    except OSError as e:
        raise SummaryError(f"{run}: no summary.json, and {program} cannot be started: {e}") from e
    if done.returncode != 0:
        raise SummaryError(f"{run}: no summary.json, and {done.stderr.strip() or done.stdout.strip()}")
    return json.loads(done.stdout)


def steadiness_of(summary):
    """A summary's verdict on steadiness, as the coupler judged it (coupler/steadiness.hpp): {"steady": "yes",
    "no" or "not judged", "energy_rate_per_kt": the elastic energy's relative change per unit kt,
    "roughness_rate_per_kt": the roughness's, each NaN where not judged}; "-" for a summary written before the
    verdict existed (and a roughness rate of NaN for one written before the roughness). `summary` is a run's of
    one capsule, or one capsule's object under "capsules"."""
    verdict = summary.get("steadiness")
    if verdict is None:
        return {"steady": "-", "energy_rate_per_kt": float("nan"), "roughness_rate_per_kt": float("nan")}
    steady = "yes" if verdict["steady"] else ("no" if verdict["judged"] else "not judged")

    def rate(trend):
        return trend["rate_per_kt"] if trend is not None and trend["judged"] else float("nan")

    return {"steady": steady, "energy_rate_per_kt": rate(verdict["energy"]),
            "roughness_rate_per_kt": rate(verdict.get("roughness"))}
