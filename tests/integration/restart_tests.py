#!/usr/bin/python3
"""Checkpoint and restart of the three real processes (docs/running.md), started by the real launcher:

    restart_tests.py SOURCE_DIR BUILD_DIR TEST_NAME

A run stopped after a checkpoint (killed, or stopped by a signal, which checkpoints first) and restarted with
./capsim run --restart gives the same diagnostics, bit for bit, as the same case run without a stop; a
checkpoint of another case or another build is refused naming both; a checkpoint that was never completed is
never read.
"""
import os
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

import h5py
import numpy as np

from harness import (BUILD, SOURCE, STOP_WITHIN, TWO_GRIDS, check, finished_run, launcher_env, make_case, pids,
                     run, run_folder, running, start, started, wait_for, main)

# The tiny case for kt 3 (2880 steps, a few seconds), a checkpoint every kt 0.5, the fluid's files every
# kt 0.25: long enough to stop it after its first checkpoint, short enough to run twice.
LONG = "[flow]\nkt_end = 3\n[output]\ncheckpoint_every_kt = 0.5\nfluid_every_kt = 0.25\nflush_every = 40\n"


SOCKETS = shutil.ignore_patterns("*.sock")  # a killed coupler's ipc sockets: not files to copy


def restart(folder, timeout=120):
    p = subprocess.run([os.path.join(SOURCE, "capsim"), "run", "--restart", folder],
                       env=launcher_env(os.path.dirname(folder)), capture_output=True, text=True,
                       timeout=timeout)
    return p.returncode, p.stdout, p.stderr


def checkpoints(folder):
    root = os.path.join(folder, "checkpoint")
    return sorted(os.listdir(root)) if os.path.isdir(root) else []


def complete(folder):
    return [c for c in checkpoints(folder) if not c.endswith(".partial")]


def pvd_entries(path):
    return [(d.get("timestep"), d.get("part"), d.get("file")) for d in ET.parse(path).getroot().iter("DataSet")]


def compare_runs(reference, restarted):
    """The restarted run's outputs equal the uninterrupted run's: every diagnostics column bit for bit, the
    CSV, the .pvd series and the last surface file."""
    with h5py.File(os.path.join(reference, "diagnostics.h5"), "r") as a, \
            h5py.File(os.path.join(restarted, "diagnostics.h5"), "r") as b:
        check(list(a) == list(b), f"columns differ: {list(a)} / {list(b)}")
        for name in a:
            x, y = a[name][()], b[name][()]
            check(x.shape == y.shape, f"{name}: {x.shape[0]} rows uninterrupted, {y.shape[0]} restarted")
            same = np.array_equal(x.view(np.uint64), y.view(np.uint64))  # every bit, NaN included
            check(same, f"{name} differs from row {int(np.argmax(x != y))}: {x[x != y][:3]} / {y[x != y][:3]}")
        rows = len(a["step"])
    for name in ("diagnostics.csv",):
        check(open(os.path.join(reference, name)).read() == open(os.path.join(restarted, name)).read(),
              f"{name} differs")
    for series in ("membrane.pvd", "fluid.pvd"):
        ea = pvd_entries(os.path.join(reference, "vtk", series))
        eb = pvd_entries(os.path.join(restarted, "vtk", series))
        check(ea == eb, f"vtk/{series} differs:\n{ea}\n{eb}")
    last = pvd_entries(os.path.join(reference, "vtk", "membrane.pvd"))[-1][2]
    check(open(os.path.join(reference, "vtk", last), "rb").read() ==
          open(os.path.join(restarted, "vtk", last), "rb").read(), f"vtk/{last} differs")
    return rows


def stopped_run(runs, case, stop):
    """Starts `case`, waits for its first complete checkpoint and stops it with `stop`(launcher, pids);
    returns the run folder once every process has ended."""
    os.makedirs(runs)
    p = start(case, runs)
    wait_for(lambda: started(runs), 30, "the participants to start")
    folder = run_folder(runs)
    wait_for(lambda: complete(folder), 60, "the first checkpoint")
    procs = pids(folder)
    stop(p, procs)
    wait_for(lambda: not any(running(pid) for pid in procs.values()), STOP_WITHIN, "every process to stop")
    out, err = p.communicate(timeout=STOP_WITHIN)
    check(p.returncode != 0, f"the stopped run exited 0 (it finished before the stop?)\n{out}\n{err}")
    return folder, p.returncode, out + err


def check_restart(runs, extra, stop, expect_status):
    case = make_case(runs, LONG + extra)
    code, out, err = run(case, os.path.join(runs, "whole"))
    check(code == 0, f"the uninterrupted run failed: {code}\n{out}\n{err}")
    reference = run_folder(os.path.join(runs, "whole"))
    folder, status, stop_log = stopped_run(os.path.join(runs, "stopped"), case, stop)
    check(status == expect_status, f"the stopped run exited {status}, expected {expect_status}\n{stop_log}")
    with h5py.File(os.path.join(folder, "diagnostics.h5"), "r", swmr=True) as f:  # a killed writer's file
        rows_at_stop = len(f["step"])
    newest = complete(folder)[-1]
    code, out, err = restart(folder)
    check(code == 0, f"./capsim run --restart failed: {code}\n{out}\n{err}")
    log = open(os.path.join(folder, "coupler.log")).read()
    check(f"restart from {os.path.join(folder, 'checkpoint', newest)}" in log,
          f"the coupler does not say which checkpoint it restarts from:\n{log[-1500:]}")
    rows = compare_runs(reference, folder)
    print(f"stopped with {rows_at_stop} rows, restarted from {newest}: {rows} rows, bit for bit the same")
    return folder, stop_log


def test_restart_killed(runs):
    """Euler over ipc; the coupler killed with SIGKILL after a checkpoint (its participants then stop): the
    restart drops what the killed run wrote after its newest checkpoint and writes it again."""
    def kill(_, procs):
        time.sleep(0.3)  # past the checkpoint: rows and surfaces after it, which the restart must drop
        os.kill(procs["coupler"], signal.SIGKILL)
    _, stop_log = check_restart(runs, '[numerics]\nintegrator = "euler"\n', kill, 137)
    check("coupler exited with status 137" in stop_log, f"the launcher does not name the coupler:\n{stop_log}")


def test_restart_stopped(runs):
    """Adams-Bashforth 2 over tcp (its history is part of the state); SIGTERM to the launcher, as a scheduler
    stops a job: the coupler finishes its step, checkpoints all three processes and stops, status 143."""
    def terminate(p, _):
        time.sleep(0.3)
        os.kill(p.pid, signal.SIGTERM)
    folder, _ = check_restart(runs, '[numerics]\nintegrator = "adams-bashforth-2"\n'
                           '[transport]\nkind = "tcp"\nport = 0\n', terminate, 143)
    log = open(os.path.join(folder, "coupler.log")).read()
    check("interrupted by signal 15" in log, "the coupler does not say it was stopped by SIGTERM")


def test_restart_participant_signal(runs):
    """Only the fluid gets SIGTERM: it says so in its next reply, the coupler checkpoints and stops the run,
    and the launcher names the fluid; the restart continues bit for bit. On two grids: the fluid's state is
    both blocks and the interface's history."""
    def terminate_fluid(_, procs):
        time.sleep(0.3)
        os.kill(procs["fluid"], signal.SIGTERM)
    folder, stop_log = check_restart(runs, TWO_GRIDS, terminate_fluid, 143)
    check("fluid exited with status 143" in stop_log, f"the launcher does not name the fluid:\n{stop_log}")
    log = open(os.path.join(folder, "coupler.log")).read()
    check("the fluid got signal 15" in log, f"the coupler does not say the fluid got the signal:\n{log[-1500:]}")
    check("fluid-fine.pvd" in os.listdir(os.path.join(folder, "vtk")), "not a two-grid run")


def test_restart_refused(runs):
    """A checkpoint of another case, of another build, or with no complete checkpoint at all, is refused
    naming both values; a checkpoint whose writing never finished (a .partial folder, what a process killed
    while writing leaves) is never read, even when it is the newest."""
    case = make_case(runs, LONG)
    folder, _, _ = stopped_run(os.path.join(runs, "stopped"), case,
                               lambda _, procs: os.kill(procs["coupler"], signal.SIGKILL))
    newest = complete(folder)[-1]
    # Torn: a newer checkpoint folder whose files were cut short, as a kill during the write leaves it.
    torn = os.path.join(folder, "checkpoint", "step-000000999999.partial")
    os.makedirs(torn)
    with open(os.path.join(torn, "coupler.h5"), "wb") as f:
        f.write(b"\x89HDF\r\n\x1a\n" + b"\0" * 100)
    saved = os.path.join(runs, "saved")
    shutil.copytree(folder, saved, ignore=SOCKETS)

    # Another build: the coupler's label says which build wrote it.
    coupler_file = os.path.join(folder, "checkpoint", newest, "coupler.h5")
    with h5py.File(coupler_file, "r+") as f:
        f.attrs["build"] = "0.0.1 (0123456789ab)"
    code, out, err = restart(folder)
    log = open(os.path.join(folder, "coupler.log")).read()
    check(code != 0 and "was written by capsim-coupler 0.0.1 (0123456789ab); this is capsim-coupler" in log,
          f"a checkpoint of another build was not refused with both builds:\n{log[-1500:]}")

    # Another case: the case file as run changed since.
    shutil.rmtree(folder)
    shutil.copytree(saved, folder, ignore=SOCKETS)
    with open(os.path.join(folder, "case.toml"), "a") as f:
        f.write("\n# edited\n")
    code, out, err = restart(folder)
    log = open(os.path.join(folder, "coupler.log")).read()
    check(code != 0 and "belongs to another case: its case file has the fingerprint" in log
          and "this case file" in log, f"a checkpoint of another case was not refused:\n{log[-1500:]}")

    # The torn checkpoint is newer, but only the complete one is read; the next checkpoint removes it.
    shutil.rmtree(folder)
    shutil.copytree(saved, folder, ignore=SOCKETS)
    code, out, err = restart(folder)
    check(code == 0, f"the restart failed: {code}\n{out}\n{err}")
    log = open(os.path.join(folder, "coupler.log")).read()
    check(f"restart from {os.path.join(folder, 'checkpoint', newest)}" in log, "the restart did not use "
          f"the newest complete checkpoint {newest}:\n{log[-1500:]}")
    check(not any(c.endswith(".partial") for c in checkpoints(folder)), "the torn checkpoint was not removed")

    # No complete checkpoint at all (in a run that has not finished: the restart above finished this one).
    shutil.rmtree(folder)
    shutil.copytree(saved, folder, ignore=SOCKETS)
    shutil.rmtree(os.path.join(folder, "checkpoint"))
    code, out, err = restart(folder)
    log = open(os.path.join(folder, "coupler.log")).read()
    check(code != 0 and "no complete checkpoint in" in log, f"a run without checkpoints restarted:\n{log[-800:]}")
    print("another build, another case and no checkpoint refused; the torn checkpoint ignored")


def test_restart_finished(runs):
    """A finished run is refused by --restart, with a message saying so, and left as it was: a restart from
    its newest checkpoint would cut its diagnostics back and leave motion.txt, summary.txt and plot.png
    describing the run it no longer is."""
    folder, _ = finished_run(runs, "[output]\ncheckpoint_every_kt = 0.1\n")
    check(complete(folder), "the finished run has no checkpoint to restart from")
    names = ("diagnostics.h5", "diagnostics.csv", "summary.txt", "summary.json", "motion.txt", "timing.txt", "plot.png")
    before = {name: open(os.path.join(folder, name), "rb").read() for name in names}
    code, out, err = restart(folder)
    check(code != 0, f"a finished run was restarted: exit {code}\n{out}\n{err}")
    check(f"'{folder}' is a finished run" in err and "a larger flow.kt_end" in err, f"no reason given:\n{err}")
    for name in names:
        check(open(os.path.join(folder, name), "rb").read() == before[name], f"the restart changed {name}")
    print("the finished run was refused and left as it was")


def test_case_copy_read(runs):
    """The run reads the launcher's copy of the case file (RUN/case.toml), not the original: an edit of the
    original right after the copy (here by a coupler wrapper, before the real coupler starts) changes neither
    the run nor its record."""
    case = make_case(runs, "[flow]\nkt_end = 0.3\n")
    fake_build = os.path.join(runs, "build")
    os.makedirs(os.path.join(fake_build, "bin"))
    for name in os.listdir(os.path.join(BUILD, "bin")):
        if name != "capsim-coupler":
            os.symlink(os.path.join(BUILD, "bin", name), os.path.join(fake_build, "bin", name))
    wrapper = os.path.join(fake_build, "bin", "capsim-coupler")
    with open(wrapper, "w") as f:  # edits the original once the run folder has its copy, then runs the coupler
        f.write("#!/bin/sh\ncase \"$*\" in *--run-dir*) sed -i 's/^kt_end = .*/kt_end = 0.45/' \"$ORIGINAL\" ;; esac\n"
                f"exec {os.path.join(BUILD, 'bin', 'capsim-coupler')} \"$@\"\n")
    os.chmod(wrapper, 0o755)
    run_root = os.path.join(runs, "runs")  # the run folder alone in it, beside the stand-in build
    os.makedirs(run_root)
    env = launcher_env(run_root)
    env.update({"CAPSIM_BUILD_DIR": fake_build, "ORIGINAL": case})
    p = start(case, run_root, env=env)
    out, err = p.communicate(timeout=120)
    check(p.returncode == 0, f"the run failed: {p.returncode}\n{out}\n{err}")
    check("kt_end = 0.45" in open(case).read(), "the wrapper did not edit the original")
    folder = run_folder(run_root)
    copy = open(os.path.join(folder, "case.toml")).read()
    check("kt_end = 0.3" in copy, f"the run folder's copy is not the case as started:\n{copy}")
    with h5py.File(os.path.join(folder, "diagnostics.h5"), "r") as f:
        kt, steps, name = f["kt"][-1], int(f.attrs["steps"]), f.attrs["case"]
    check(abs(kt - 0.3) < 0.01, f"the run ended at kt {kt}, its case.toml says 0.3: it ran the edited original")
    check(name == "tiny", f"the case's name is {name!r}, not the original's stem 'tiny'")
    with h5py.File(os.path.join(folder, "exchange.h5"), "r") as f:
        recorded = f.attrs["case_text"]
    recorded = recorded.decode() if isinstance(recorded, bytes) else recorded
    check(recorded == copy, f"the recording's case text is not RUN/case.toml:\n{recorded}")
    print(f"the run followed its copy: {steps} steps to kt {kt}, the edited original ignored")


def icosphere_off(path, scale_node=None):
    """A unit icosphere (162 nodes) as an .off mesh; `scale_node` moves one node outward by 2%."""
    t = (1 + 5 ** 0.5) / 2
    nodes = [np.array(v, float) for v in ((-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
                                          (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1))]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
             (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11),
             (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    nodes = [v / np.linalg.norm(v) for v in nodes]
    for _ in range(2):
        middle = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in middle:
                v = nodes[a] + nodes[b]
                nodes.append(v / np.linalg.norm(v))
                middle[key] = len(nodes) - 1
            return middle[key]
        faces = [f for a, b, c in faces for f in ((a, mid(a, b), mid(c, a)), (b, mid(b, c), mid(a, b)),
                                                   (c, mid(c, a), mid(b, c)), (mid(a, b), mid(b, c), mid(c, a)))]
    if scale_node is not None:
        nodes[scale_node] = nodes[scale_node] * 1.02
    with open(path, "w") as f:
        f.write(f"OFF\n{len(nodes)} {len(faces)} 0\n")
        f.writelines(f"{x!r} {y!r} {z!r}\n" for x, y, z in nodes)
        f.writelines(f"3 {a} {b} {c}\n" for a, b, c in faces)


def test_restart_mesh_changed(runs):
    """A mesh_file case keeps its mesh in the run folder (RUN/inputs/<name>) and runs from that copy: a restart
    after the original mesh changed reads the copy and says so; a copy changed since the checkpoint is
    refused, naming the mesh (the checkpoint's fingerprint covers every input)."""
    mesh = os.path.join(runs, "cap.off")
    icosphere_off(mesh)
    case = make_case(runs, LONG + '[capsule]\nshape = "mesh"\nmesh_file = "cap.off"\n')
    for key in ("mesh_base", "mesh_level"):  # a mesh file needs neither
        text = open(case).read()
        open(case, "w").write("".join(l for l in text.splitlines(True) if not l.startswith(key)))
    folder, _, _ = stopped_run(os.path.join(runs, "stopped"), case,
                               lambda _, procs: os.kill(procs["coupler"], signal.SIGKILL))
    kept = os.path.join(folder, "inputs", "cap.off")
    check(os.path.exists(kept) and open(kept).read() == open(mesh).read(), "the run folder has no copy of the mesh")
    saved = os.path.join(runs, "saved")
    shutil.copytree(folder, saved, ignore=SOCKETS)

    icosphere_off(mesh, scale_node=7)  # the original changed after the stop
    code, out, err = restart(folder)
    check(code == 0, f"the restart failed: {code}\n{out}\n{err}")
    log = open(os.path.join(folder, "coupler.log")).read()
    check(f"{mesh} is not as it was when the run started; the restart reads the run's copy {kept}" in log,
          f"the restart does not say it reads the run's copy of the mesh:\n{log[-1500:]}")

    shutil.rmtree(folder)
    shutil.copytree(saved, folder, ignore=SOCKETS)
    icosphere_off(kept, scale_node=7)  # the run's own copy changed: the checkpoint does not fit it
    code, out, err = restart(folder)
    log = open(os.path.join(folder, "coupler.log")).read()
    check(code != 0 and "was made with another capsule.mesh_file: " + kept + " has the fingerprint" in log,
          f"a checkpoint of another mesh was not refused naming it:\n{log[-1500:]}")
    print("the changed original was ignored for the run's copy; a changed copy was refused")


def test_restart_damaged(runs):
    """A checkpoint whose coupler.h5 has a flipped byte, whose fluid.h5 comes from another case with the same
    fluid set-up, or whose step labels were rewritten (folder and both files) is refused, naming what does
    not fit."""
    case = make_case(runs, LONG)
    folder, _, _ = stopped_run(os.path.join(runs, "stopped"), case,
                               lambda _, procs: os.kill(procs["coupler"], signal.SIGKILL))
    newest = complete(folder)[-1]
    saved = os.path.join(runs, "saved")
    shutil.copytree(folder, saved, ignore=SOCKETS)
    # Another case, the same fluid: another law (the fluid's setup does not name it).
    other = make_case(runs, LONG + '[capsule]\nlaw = "skalak"\nC = 1\n', name="other")
    other_folder, _, _ = stopped_run(os.path.join(runs, "other"), other,
                                     lambda _, procs: os.kill(procs["coupler"], signal.SIGKILL))

    def restore_saved():
        shutil.rmtree(folder)
        shutil.copytree(saved, folder, ignore=SOCKETS)

    coupler_file = os.path.join(folder, "checkpoint", newest, "coupler.h5")
    with h5py.File(coupler_file, "r") as f:
        sets = []
        f.visititems(lambda name, o: sets.append((o.size, name)) if isinstance(o, h5py.Dataset) else None)
        size, name = max(sets)
        offset = f[name].id.get_offset()
    with open(coupler_file, "r+b") as f:
        f.seek(offset + 8 * (size // 2) + 2)
        byte = f.read(1)
        f.seek(-1, 1)
        f.write(bytes([byte[0] ^ 0x04]))
    code, out, err = restart(folder)
    log = open(os.path.join(folder, "coupler.log")).read()
    check(code != 0 and f"the dataset '{name}' of the checkpoint '{coupler_file}' has the checksum" in log,
          f"a flipped byte in {name} was not refused naming it:\n{log[-1500:]}")

    restore_saved()
    theirs = complete(other_folder)[-1]
    check(theirs == newest, f"the other case's checkpoint is of another step ({theirs}, {newest})")
    shutil.copy(os.path.join(other_folder, "checkpoint", theirs, "fluid.h5"),
                os.path.join(folder, "checkpoint", newest, "fluid.h5"))
    code, out, err = restart(folder)
    log = open(os.path.join(folder, "coupler.log")).read() + open(os.path.join(folder, "fluid.log")).read()
    check(code != 0 and "was written for the case of fingerprint" in log and "this run's case has" in log,
          f"a fluid.h5 of another case was not refused:\n{log[-1500:]}")

    restore_saved()
    step = int(newest.split("-")[1])
    later = step + 240  # still before the end of the case
    moved = os.path.join(folder, "checkpoint", f"step-{later:012d}")
    os.rename(os.path.join(folder, "checkpoint", newest), moved)
    for name in ("coupler.h5", "fluid.h5"):
        with h5py.File(os.path.join(moved, name), "r+") as f:
            f.attrs["step"] = str(later)
    code, out, err = restart(folder)
    log = open(os.path.join(folder, "coupler.log")).read()
    check(code != 0 and f"holds the state of step {step} (dataset checkpoint_step), but its label and folder "
          f"say step {later}" in log, f"rewritten step labels were not refused:\n{log[-1500:]}")
    print("a flipped byte, another case's fluid.h5 and rewritten steps were refused")


if __name__ == "__main__":
    sys.exit(main(globals()))
