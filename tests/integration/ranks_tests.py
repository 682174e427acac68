#!/usr/bin/python3
"""The fluid on several MPI ranks, the launcher's and the coupler's side ([fluid] ranks; docs/running.md, "The
fluid on several ranks"): the words mpirun is started with, what reaches each rank, a fluid of one process
refused, a whole run on two ranks, a rank killed, and the Slurm batch script of ./capsim run --slurm. Real
processes started by ./capsim run, as CTest calls them:

    ranks_tests.py SOURCE_DIR BUILD_DIR TEST_NAME

Every case is the tiny one-grid case (24^3 nodes, 162 membrane nodes) with one OpenMP thread per rank.
"""
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np

from harness import *  # noqa: F401,F403 (the shared helpers of every integration test)

FAKE_MPIRUN = os.path.join(HERE, "fake_mpirun.py")
TWO_RANKS = "[numerics]\nfluid_threads = 1\n[fluid]\nranks = 2\n"
MPIRUN_OPTIONS = ["-np", "2", "--oversubscribe", "--bind-to", "none", "--tag-output"]


def ranks_env(runs, **extra):
    env = launcher_env(runs)
    env.update(extra)
    return env


def test_ranks_launch_words(runs):
    """fluid.ranks = 2: the launcher starts the fluid under mpirun with the words of docs/running.md, which
    fluid.command shows as run, and OMP_WAIT_POLICY and OMP_NUM_THREADS reach the ranks. A fluid of one
    process behind it (a stand-in mpirun that runs capsim-fluid once) is refused by the coupler, naming both
    counts and the likely reason, and the launcher names the fluid. With ranks = 1 no mpirun is run."""
    record = os.path.join(runs, "mpirun.json")
    # CAPSIM_MPIRUN is split at blanks into a program and options of its own.
    env = ranks_env(runs, CAPSIM_MPIRUN=f"/usr/bin/python3 {FAKE_MPIRUN}", FAKE_MPIRUN_RECORD=record,
                    OMP_NUM_THREADS="1")
    case = make_case(runs, TWO_RANKS)
    p = start(case, runs, env=env)
    code, out, err = finished(p, 60, "the run with a one-process fluid")
    check(code == 2, f"exit {code}, expected 2 (a refused fluid)\n{out}\n{err}")
    check("fluid failed: fluid rank mismatch: the case asks for fluid.ranks = 2, the fluid reports no ranks "
          "(one process) in its ready: a fluid built without MPI, or started without mpirun" in err,
          f"the launcher does not name the fluid and the coupler's reason:\n{err}")
    folder = run_folder(runs)
    got = json.load(open(record))
    check(got["argv"][:6] == MPIRUN_OPTIONS, f"mpirun's first words are {got['argv'][:6]}")
    words = got["argv"]
    check((os.geteuid() == 0) == ("--allow-run-as-root" in words), f"--allow-run-as-root and root: {words}")
    check(["-x", "OMP_WAIT_POLICY"] == words[words.index("-x"):words.index("-x") + 2] and
          ["-x", "OMP_NUM_THREADS"] == words[words.index("-x") + 2:words.index("-x") + 4],
          f"the OpenMP settings are not passed on with -x: {words}")
    fluid = words[words.index("-x") + 4:]
    check(fluid[:3] == [os.path.join(BUILD, "bin", "capsim-fluid"), "--receive-timeout", "30"] and
          fluid[3] == "--endpoint", f"the rank's command is {fluid}")
    check(got["env"].get("OMP_WAIT_POLICY") == "PASSIVE" and got["env"].get("OMP_NUM_THREADS") == "1",
          f"mpirun's environment: {got['env']}")
    command = open(os.path.join(folder, "fluid.command")).read()
    check(command.startswith(f"/usr/bin/python3 {FAKE_MPIRUN} " + " ".join(MPIRUN_OPTIONS) + " ") and
          "capsim-fluid --receive-timeout 30 --endpoint ipc://" in command,
          f"fluid.command does not show what ran: {command}")
    check(launch_fields(folder, "fluid")[4] == "2", f"launch/fluid: {launch_fields(folder, 'fluid')}")
    check(launch_fields(folder, "membrane")[4] == "1", "launch/membrane does not say 1 rank")
    # One rank: the fluid as ever.
    one = os.path.join(runs, "one")
    os.mkdir(one)
    one_folder, _ = finished_run(one)
    command = open(os.path.join(one_folder, "fluid.command")).read()
    check(command.startswith(os.path.join(BUILD, "bin", "capsim-fluid") + " "), f"one rank ran {command}")
    check(not os.path.exists(os.path.join(one_folder, "fluid.ranks")), "a fluid.ranks file for one rank")
    summary = json.load(open(os.path.join(one_folder, "summary.json")))
    check(summary["fluid"] == {"ranks": 1, "rank_grid": [1, 1, 1]}, f"summary.json's fluid: {summary['fluid']}")
    print(f"mpirun {' '.join(words[:words.index('-x') + 4])} ...; refused: one process")


def test_ranks_real_mpirun(runs):
    """The launcher's words under Open MPI's own mpirun: each rank runs the case's command, every line of
    fluid.log names its rank, OMP_* reach the ranks, RUN/fluid.ranks lists the ranks' pids; a fluid command
    that exits at once is named as the fluid that exited before the run finished."""
    script = os.path.join(runs, "rank.sh")
    with open(script, "w") as f:
        f.write('#!/bin/sh\necho "rank $OMPI_COMM_WORLD_RANK of $OMPI_COMM_WORLD_SIZE: '
                'OMP_WAIT_POLICY=$OMP_WAIT_POLICY OMP_NUM_THREADS=$OMP_NUM_THREADS argv $*"\nsleep 0.5\n')
    os.chmod(script, 0o755)
    case = make_case(runs, TWO_RANKS + f'command = "{script}"\n')
    p = start(case, runs, env=ranks_env(runs, OMP_NUM_THREADS="1"))
    code, out, err = finished(p, 60, "the run of a fluid that exits")
    check(code != 0 and "fluid exited before the run finished" in err, f"exit {code}:\n{err}")
    folder = run_folder(runs)
    log = read_log(folder, "fluid").splitlines()
    for rank in (0, 1):
        line = f"[1,{rank}]<stdout>:rank {rank} of 2: OMP_WAIT_POLICY=PASSIVE OMP_NUM_THREADS=1 argv --endpoint ipc://"
        check(any(l.startswith(line) for l in log), f"no tagged line of rank {rank} in fluid.log:\n{log}")
    ranks = open(os.path.join(folder, "fluid.ranks")).read().split()
    check(len(ranks) == 4 and ranks[0] == "0" and ranks[2] == "1", f"fluid.ranks: {ranks}")
    command = open(os.path.join(folder, "fluid.command")).read()
    check(command.startswith("mpirun " + " ".join(MPIRUN_OPTIONS) + " "), f"fluid.command: {command}")
    print("fluid.log:", *log[:2], sep="\n  ")


def test_ranks_slurm(runs):
    """./capsim run CASE --slurm writes RUNS/<case>.slurm, a batch script with one task per fluid rank of the
    fluid's threads each, says where, and runs nothing; the script itself runs the case (one rank here: it
    runs on this machine without Slurm). A case the coupler refuses writes nothing."""
    env = launcher_env(runs)
    two = make_case(runs, "[numerics]\nfluid_threads = 3\n[fluid]\nranks = 2\n", name="two-ranks")
    p = subprocess.run([os.path.join(SOURCE, "capsim"), "run", two, "--slurm"], env=env, text=True,
                       capture_output=True, timeout=60)
    script = os.path.join(os.path.realpath(runs), "two-ranks.slurm")
    check(p.returncode == 0 and f"wrote the Slurm batch script {script}" in p.stderr, f"{p.returncode}: {p.stderr}")
    check(sorted(os.listdir(runs)) == ["two-ranks.slurm", "two-ranks.toml"], f"ran something: {os.listdir(runs)}")
    text = open(script).read()
    for line in ("#SBATCH --ntasks=2\n", "#SBATCH --cpus-per-task=3\n", "#SBATCH --job-name=capsim-two-ranks\n",
                 f"#SBATCH --output={os.path.realpath(runs)}/two-ranks-slurm-%j.log\n",
                 "export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-3}\n",
                 f"exec {os.path.join(SOURCE, 'capsim')} run {os.path.realpath(two)}\n"):
        check(line in text, f"the script lacks {line!r}:\n{text}")
    check(subprocess.run(["bash", "-n", script]).returncode == 0, "the script is not valid bash")
    bad = make_case(runs, "[fluid]\nranks = 2\nrank_grid = [1, 1, 1]\n", name="bad")
    p = subprocess.run([os.path.join(SOURCE, "capsim"), "run", bad, "--slurm"], env=env, text=True,
                       capture_output=True, timeout=60)
    check(p.returncode != 0 and "'fluid.rank_grid' = [1, 1, 1] splits the lattice over 1 ranks" in p.stderr and
          not os.path.exists(os.path.join(runs, "bad.slurm")), f"{p.returncode}: {p.stderr}")
    # One rank: the script runs the case here as a job would (a runs folder of its own).
    one = make_case(runs, "[numerics]\nfluid_threads = 1\n", name="one-rank")
    subprocess.run([os.path.join(SOURCE, "capsim"), "run", one, "--slurm"], env=env, check=True,
                   capture_output=True, timeout=60)
    job = subprocess.run(["bash", os.path.join(runs, "one-rank.slurm")], env=dict(os.environ), text=True,
                         capture_output=True, timeout=120, start_new_session=True)
    check(job.returncode == 0 and "run finished" in job.stderr, f"the job's script: {job.returncode}\n{job.stderr}")
    folders = [d for d in os.listdir(runs) if d.startswith("one-rank-") and os.path.isdir(os.path.join(runs, d))]
    check(len(folders) == 1, f"the job's run folder: {os.listdir(runs)}")
    print(text.splitlines()[1])


def test_ranks_run(runs):
    """The tiny case with its fluid on two ranks, to its end: the fluid's ranks and rank grid recorded
    (coupler.log, diagnostics.h5, summary.json), every line of fluid.log tagged, the diagnostics those of one
    rank to the bit."""
    grid = "rank_grid = [1, 2, 1]\n"
    folder, out = finished_run(runs, TWO_RANKS + grid, name="two")
    h5, attrs = check_complete_run(folder)
    check(attrs["fluid_ranks"] == 2 and attrs["fluid_rank_grid"] == "1 x 2 x 1",
          f"diagnostics.h5: fluid_ranks {attrs.get('fluid_ranks')}, fluid_rank_grid {attrs.get('fluid_rank_grid')}")
    summary = json.load(open(os.path.join(folder, "summary.json")))
    check(summary["fluid"] == {"ranks": 2, "rank_grid": [1, 2, 1]}, f"summary.json: {summary['fluid']}")
    check("the fluid runs on 2 MPI ranks, rank grid 1 x 2 x 1" in read_log(folder, "coupler"),
          "coupler.log does not name the ranks")
    log = [l for l in read_log(folder, "fluid").splitlines() if l.strip()]
    check(all(l.startswith(("[1,0]", "[1,1]")) for l in log), f"untagged lines in fluid.log: {log}")
    one = os.path.join(runs, "one")
    os.mkdir(one)
    one_folder, _ = finished_run(one, "[numerics]\nfluid_threads = 1\n", name="one")
    h1, _ = check_complete_run(one_folder)
    # capsim's fluid gives one process's velocities to the bit on any ranks (docs/architecture.md, "The fluid
    # on several ranks"): so does every column of the diagnostics.
    for column in h1:
        check(np.array_equal(h5[column], h1[column], equal_nan=True),
              f"{column} on two ranks differs from one rank by {np.nanmax(np.abs(h5[column] - h1[column]))}")
    print(f"two ranks: {len(h5['step'])} rows, final D {h5['D'][-1]:.6f} (one rank {h1['D'][-1]:.6f})")


def mpirun_children(mpirun):
    """The processes mpirun started (its ranks), read from /proc."""
    found = []
    for task in os.listdir(f"/proc/{mpirun}/task"):
        try:
            found += [int(x) for x in open(f"/proc/{mpirun}/task/{task}/children").read().split()]
        except OSError:
            pass
    return found


def test_ranks_kill_rank(runs):
    """kill -9 of fluid rank 1 in the middle of a run: every process (mpirun, both ranks, the coupler, the
    membrane) is gone within 5 s, and the launcher names the fluid's rank and how it ended."""
    kill_rank(runs, 1)


def test_ranks_kill_rank0(runs):
    """The same for rank 0, the one that speaks the protocol: the coupler notices its lost fluid at once."""
    kill_rank(runs, 0)


def kill_rank(runs, which):
    p = start(make_case(runs, "[flow]\nkt_end = 40\n[output]\nflush_every = 10\n" + TWO_RANKS), runs)
    wait_for(lambda: started(runs), 30, "the participants to start")
    folder = run_folder(runs)
    csv_path = os.path.join(folder, "diagnostics.csv")
    wait_for(lambda: os.path.exists(csv_path) and csv_lines(csv_path) > 20, 60, "diagnostic rows")
    procs = pids(folder)
    ranks = mpirun_children(procs["fluid"])
    check(len(ranks) == 2, f"mpirun ({procs['fluid']}) has the children {ranks}, not two ranks")
    rank_of = {}
    for pid in ranks:
        env = open(f"/proc/{pid}/environ", "rb").read().split(b"\0")
        rank_of[pid] = next(int(e.split(b"=")[1]) for e in env if e.startswith(b"OMPI_COMM_WORLD_RANK="))
    victim = next(pid for pid, rank in rank_of.items() if rank == which)
    everything = list(procs.values()) + ranks
    os.kill(victim, signal.SIGKILL)
    killed_at = time.monotonic()
    wait_for(lambda: not any(running(pid) for pid in everything), STOP_WITHIN,
             f"every process to stop after kill -9 of rank {which}")
    stopped = time.monotonic() - killed_at
    code, out, err = finished(p, STOP_WITHIN, "the launcher")
    check(code == 2, f"the launcher exited {code}, expected 2:\n{err}")
    # How it ended comes from mpirun's message, which a loaded machine may delay beyond the launcher's 3 s.
    told = f"fluid failed: its rank {which} exited on signal 9 (Killed) (mpirun's message in" in err
    check(told or f"fluid failed: its rank {which} (pid {victim}) ended while the other ranks ran" in err,
          f"the launcher does not name the fluid's rank {which}:\n{err}")
    h5, rows, _ = diagnostics(folder)
    check(len(h5["step"]) >= 20 and len(h5["step"]) == len(rows), "the diagnostics were not kept")
    print(f"every process gone {stopped:.2f} s after kill -9 of rank {which} (pid {victim}); "
          f"{[l for l in err.splitlines() if f'rank {which}' in l][0]}")


if __name__ == "__main__":
    sys.exit(main(globals()))
