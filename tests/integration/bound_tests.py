#!/usr/bin/python3
"""Bounds a hostile or careless case must not break (docs/running.md, "Hostile input"), through the real
launcher: the memory of the recording's last steps, the 5 s stop bound when a participant command exits at
once or never connects, and a stop signal at any moment of a run. CTest runs one test per invocation:

    bound_tests.py SOURCE_DIR BUILD_DIR TEST_NAME
"""
import glob
import os
import random
import re
import signal
import socket
import subprocess
import sys
import time

from harness import *  # noqa: F401,F403 (the shared helpers of every integration test)

QUICK = "[transport]\nreceive_timeout = 3\n"


def coupler_check(case):
    p = subprocess.run([os.path.join(BUILD, "bin", "capsim-coupler"), "--check", case], capture_output=True,
                       text=True, timeout=60)
    return p.returncode, p.stdout + p.stderr


def stop_time(p, procs, timeout):
    """Seconds until every process of `procs` and the launcher `p` have ended (Failure after `timeout`)."""
    sent = time.monotonic()
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        raise Failure(f"the launcher did not exit within {timeout} s")
    wait_for(lambda: not any(running(pid) for pid in procs.values()), 2, "every process to stop")
    return time.monotonic() - sent, out, err


def check_no_leftovers(folder):
    tmp = glob.glob(os.path.join(folder, "**", "*.tmp"), recursive=True)
    check(not tmp, f"temporary files left in the run folder: {tmp}")


def test_record_last_bounded(runs):
    """record.last = 100000 on a level-7 mesh (163842 nodes, 18.75 MiB a step) used to be accepted and to
    grow the coupler until std::bad_alloc: --check and the run refuse it before anything is allocated,
    naming the sizes and the largest record.last that fits. A ring that fits (50 steps of a level-5 mesh,
    59 MiB, near the 64 MiB budget) is written at Ctrl-C within the 5 s bound."""
    case = make_case(runs, "[capsule]\nmesh_level = 7\n[record]\nlast = 100000\n", name="huge")
    code, text = coupler_check(case)
    check(code != 0 and "record.last = 100000" in text and "163842 nodes" in text and "at most 3" in text,
          f"--check did not refuse the ring: exit {code}\n{text[-1500:]}")
    started_at = time.monotonic()
    code, out, err = run(case, runs, timeout=60)
    took = time.monotonic() - started_at
    check(code != 0 and "record.last = 100000" in out + err, f"the run was not refused: exit {code}\n{err}")
    check(took < 30, f"the refusal took {took:.1f} s")  # the check before any allocation: seconds
    print(f"refused in {took:.1f} s: {[l for l in (out + err).splitlines() if 'record.last' in l][0][:200]}")

    sub = os.path.join(runs, "fits")
    os.makedirs(sub)
    p, folder, procs = start_long_run(sub, "[capsule]\nmesh_level = 5\n[record]\nlast = 50\n", 40)
    os.killpg(p.pid, signal.SIGINT)  # Ctrl-C: after 200 steps, the ring is full
    took, out, err = stop_time(p, procs, 20)
    check(p.returncode == 130, f"exit {p.returncode} after Ctrl-C\n{out}\n{err}")
    check(took < STOP_WITHIN, f"Ctrl-C took {took:.1f} s with a full ring of 50 steps (bound {STOP_WITHIN} s)")
    check("killed" not in err, f"a process was killed:\n{err}")
    with h5py.File(os.path.join(folder, "exchange.h5"), "r") as f:
        steps = f["steps/membrane/step"][()] if "steps/membrane/step" in f else None
    check(steps is not None and len(steps) >= 150, f"the last steps were not written: {steps}")  # 100 + 50
    print(f"Ctrl-C with a full ring: every process stopped in {took:.2f} s; {len(steps)} steps recorded")


def participant_exits_at_once(runs, command, name):
    """A membrane command that exits at once: the run stops within 5 s, names the membrane, kills nothing and
    leaves no temporary file."""
    sub = os.path.join(runs, name)
    os.makedirs(sub)
    p = start(make_case(sub, f'[membrane]\ncommand = "{command}"\n'), sub)
    wait_for(lambda: started(sub), 30, "the participants to start")
    folder = run_folder(sub)
    procs = pids(folder)
    took, out, err = stop_time(p, procs, 30)
    wait_for(lambda: not os.path.exists(os.path.join(folder, "coupler.pid")) or
             not running(procs.get("coupler", 0)), 1, "the coupler to end")
    check(p.returncode != 0, f"{command}: exit 0")
    check(took < STOP_WITHIN, f"{command}: the run took {took:.1f} s to stop (bound {STOP_WITHIN} s)\n{err}")
    check("killed" not in err, f"{command}: a process was killed:\n{err}")
    check("membrane exited" in err, f"{command}: the launcher does not name the membrane:\n{err}")
    check_no_leftovers(folder)
    print(f"{command}: stopped in {took:.2f} s: {[l for l in err.splitlines() if 'membrane exited' in l][0]}")


def test_participant_exits_at_once(runs):
    """/bin/true took 10 s and /bin/false 5.2 to 5.5 s to stop the run, both ending in SIGKILL (the launcher
    waited 5 s for the coupler, then the coupler its stop grace and a shutdown's 2 s for a membrane that never
    connected)."""
    participant_exits_at_once(runs, "/bin/true", "true")
    participant_exits_at_once(runs, "/bin/false", "false")


def test_signal_while_waiting_for_hello(runs):
    """SIGTERM while the coupler waits for a membrane that never connects (a command that sleeps), to the
    launcher and to the coupler alone: it used to take 6.5 s and to leave exchange.h5.tmp and no log line.
    Now within 5 s, with the coupler's line naming what it waited for, and no temporary file."""
    for target in ("launcher", "coupler"):
        sub = os.path.join(runs, target)
        os.makedirs(sub)
        p = start(make_case(sub, "[transport]\nreceive_timeout = 20\n" + '[membrane]\ncommand = "sleep 30"\n'), sub)
        wait_for(lambda: started(sub), 30, "the participants to start")
        folder = run_folder(sub)
        procs = pids(folder)
        time.sleep(0.5)
        os.kill(p.pid if target == "launcher" else procs["coupler"], signal.SIGTERM)
        took, out, err = stop_time(p, procs, 30)
        log = read_log(folder, "coupler")
        check(took < STOP_WITHIN, f"SIGTERM to the {target}: {took:.1f} s to stop\n{err}")
        check("killed" not in err, f"SIGTERM to the {target}: a process was killed:\n{err}")
        check("interrupted by signal 15" in log and "hello from the membrane" in log,
              f"SIGTERM to the {target}: coupler.log does not say what it waited for:\n{log[-1500:]}")
        check_no_leftovers(folder)
        print(f"SIGTERM to the {target}: stopped in {took:.2f} s: "
              f"{[l for l in log.splitlines() if 'interrupted' in l][0]}")


def stop_outcome(folder):
    """The coupler's account of a stop: the checkpoint it names (a complete folder), or why it has none."""
    log = read_log(folder, "coupler")
    lines = [l for l in log.splitlines() if "interrupted by signal" in l or "came after the last step" in l]
    return log, (lines[-1] if lines else "")


def test_signal_at_random_moments(runs):
    """SIGTERM to the launcher at random moments of a run (from before the coupler starts to after its end):
    every stopped run names its stop's checkpoint, which is complete and of the step the run stopped at, or
    says why it has none; none stops silently. Seeded (CAPSIM_SIGNAL_SEED to repeat one), 16 trials of the
    tiny case for kt 1.5 (1440 steps, about 3 s; a checkpoint every kt 0.3), each signalled 0 to 3 s after
    its start: about 40 s on 2 cores."""
    seed = int(os.environ.get("CAPSIM_SIGNAL_SEED", time.time_ns() % 100000))
    rng = random.Random(seed)
    print(f"seed {seed}")
    case_extra = "[flow]\nkt_end = 1.5\n[output]\ncheckpoint_every_kt = 0.3\n"
    outcomes = {}
    for trial in range(int(os.environ.get("CAPSIM_SIGNAL_TRIALS", 16))):
        sub = os.path.join(runs, f"trial-{trial}")
        os.makedirs(sub)
        delay = rng.uniform(0.0, 3.0)
        p = start(make_case(sub, case_extra), sub)
        time.sleep(delay)
        p.send_signal(signal.SIGTERM)
        try:
            out, err = p.communicate(timeout=STOP_WITHIN + 5)
        except subprocess.TimeoutExpired:
            raise Failure(f"trial {trial} (seed {seed}, {delay:.3f} s): the launcher did not exit")
        folders = [os.path.join(sub, f) for f in os.listdir(sub) if os.path.isdir(os.path.join(sub, f))]
        if p.returncode == 0:
            outcomes[trial] = "finished before the signal"
            continue
        check(p.returncode in (143, -15), f"trial {trial} (seed {seed}, {delay:.3f} s): exit {p.returncode}\n{err}")
        if not folders or not os.path.exists(os.path.join(folders[0], "coupler.log")):
            outcomes[trial] = "stopped before the coupler started"
            check("interrupted" in err or p.returncode == -15, f"trial {trial}: no word of the stop:\n{err}")
            continue
        folder = folders[0]
        log, line = stop_outcome(folder)
        if "interrupted before the run started" in err and not line:
            outcomes[trial] = "stopped before the coupler's run began"
            continue
        check(line, f"trial {trial} (seed {seed}, {delay:.3f} s): the coupler does not say how it stopped:\n"
              f"{log[-2000:]}\n{err[-1000:]}")
        if "the stop's checkpoint is " in line:
            named = line.split("the stop's checkpoint is ")[1].strip()
            step = line.split(" at step ")[1].split(" ")[0]
            check(os.path.isdir(named) and re.search(r"step-0*(\d+)$", named).group(1) == step and
                  os.path.exists(os.path.join(named, "coupler.h5")),
                  f"trial {trial}: the checkpoint named is not a complete one of step {step}: {line}")
            outcomes[trial] = f"checkpoint of step {step}"
        else:
            check("no checkpoint of the stop:" in line or "came after the last step" in line,
                  f"trial {trial} (seed {seed}, {delay:.3f} s): stopped without a checkpoint, silently: {line}")
            outcomes[trial] = line.split("; ")[-1][:90]
        alive = [role for role, pid in pids(folder).items() if running(pid)]
        check(not alive, f"trial {trial}: still running after the launcher exited: {alive}")
    for trial, what in outcomes.items():
        print(f"trial {trial}: {what}")


def test_slow_stop_checkpoint(runs):
    """SIGTERM to the launcher while a participant's checkpoint takes longer than the coupler's 2.5 s stop
    grace (a big state on a slow disk: the fake membrane takes 3.5 s, heartbeating): the coupler waited out
    its grace, gave up on the checkpoint and stopped without one, saying nothing of it. Now it waits for the
    checkpoint in full (its receive deadline still bounds it) and names it."""
    fake = f"/usr/bin/python3 {FAKE} --mode slow-checkpoint --seconds 3.5"
    p, folder, procs = start_long_run(runs, f'[membrane]\ncommand = "{fake}"\n[output]\ncheckpoint_every_kt = 0\n', 20)
    p.send_signal(signal.SIGTERM)
    took, out, err = stop_time(p, procs, 30)
    log, line = stop_outcome(folder)
    check(p.returncode == 143, f"exit {p.returncode}\n{err}")
    check("the stop's checkpoint is " in line, f"the stop wrote no checkpoint: {line}\n{log[-1500:]}")
    named = line.split("the stop's checkpoint is ")[1].strip()
    check(os.path.exists(os.path.join(named, "coupler.h5")) and os.path.exists(os.path.join(named, "membrane.h5")),
          f"the checkpoint named is incomplete: {named}")
    print(f"stopped in {took:.1f} s with {named}")


def test_foreign_connections(runs):
    """Raw bytes on a tcp endpoint (an HTTP request from a stranger) were blamed on the membrane ("membrane
    disconnected"); they are now named as a process that is not part of the run, as a second connection or
    another CURVE key is (integration:curve). Plain tcp (transport.curve = false, loopback only) says loudly
    that each endpoint takes whoever connects first."""
    tcp = '[transport]\nkind = "tcp"\nport = 0\n'
    sub = os.path.join(runs, "garbage")
    os.makedirs(sub)
    p = start(make_case(sub, tcp + "[flow]\nkt_end = 40\n"), sub)
    wait_for(lambda: any(os.path.exists(os.path.join(sub, d, "launch", "membrane")) for d in os.listdir(sub)), 30,
             "the membrane's endpoint")
    folder = run_folder(sub)
    host, port = launch_fields(folder, "membrane")[0][len("tcp://"):].rsplit(":", 1)
    with socket.create_connection((host, int(port))) as stranger:
        stranger.sendall(b"GET / HTTP/1.1\r\nHost: capsim\r\n\r\n" + bytes(range(256)))
        time.sleep(0.5)
    took, out, err = stop_time(p, pids(folder), 30)
    check(p.returncode != 0, "the run went on after a stranger's bytes")
    check("a process that is not part of the run was refused" in err and "membrane failed" not in err
          and "coupler exited" not in err, f"the launcher does not name the stranger:\n{err[-1500:]}")
    print(f"stranger: {[l for l in err.splitlines() if 'not part of the run' in l][0][:220]}")

    sub = os.path.join(runs, "plain")
    code, out, err = run(make_case(runs, tcp + "curve = false\n", name="plain"), sub)
    check(code == 0, f"plain tcp on loopback: exit {code}\n{err}")
    log = read_log(run_folder(sub), "coupler")
    for role in ("membrane", "fluid"):
        check(f"WARNING: transport.curve = false: the {role} endpoint" in log and "unauthenticated" in log,
              f"no warning that the {role} endpoint takes whoever connects:\n{log[-1500:]}")


def housekeeping_left(folder, elsewhere=None):
    """What a run left that is not an output: its housekeeping folder, keys, sockets, temporary files."""
    left = [p for p in glob.glob(os.path.join(folder, "**", "*"), recursive=True)
            if p.endswith((".tmp", ".sock", ".key", ".shm")) or os.path.basename(p) in ("tmp", "keys", "ipc")]
    if elsewhere and os.path.exists(elsewhere):
        left.append(elsewhere)
    return left


def test_housekeeping(runs):
    """What a run keeps for itself (sockets, shared segments, CURVE key files, files being built) lies in
    RUN/tmp/, which the launcher removes at the end however the run ended: a coupler killed mid-run over tcp
    and over ipc (its keys, sockets and segments used to stay), one killed while it waited for a hello
    (exchange.h5.tmp used to stay), one killed in a run folder too deep for a socket (its capsim-ipc-* folder
    used to stay). A case file of 2 MiB is refused before it is copied into a run folder."""
    for name, extra in (("tcp", '[transport]\nkind = "tcp"\nport = 0\n'), ("ipc", "")):
        sub = os.path.join(runs, name)
        os.makedirs(sub)
        p, folder, procs = start_long_run(sub, extra, 20)
        check(os.path.isdir(os.path.join(folder, "tmp")), f"{name}: no RUN/tmp during the run")
        os.kill(procs["coupler"], signal.SIGKILL)
        stop_time(p, procs, 30)
        left = housekeeping_left(folder)
        check(not left, f"{name}: a killed coupler left {left}")
        print(f"{name}: the killed coupler's run left no housekeeping")

    sub = os.path.join(runs, "hello")
    os.makedirs(sub)
    p = start(make_case(sub, '[membrane]\ncommand = "sleep 30"\n'), sub)
    wait_for(lambda: started(sub), 30, "the participants to start")
    folder = run_folder(sub)
    wait_for(lambda: os.path.exists(os.path.join(folder, "exchange.h5.tmp")), 10, "the recording being built")
    procs = pids(folder)
    os.kill(procs["coupler"], signal.SIGKILL)
    stop_time(p, procs, 30)
    check(not housekeeping_left(folder), f"a coupler killed in its handshake left {housekeeping_left(folder)}")

    deep = os.path.join(runs, "d" * 60, "e" * 60)
    os.makedirs(deep)
    p, folder, procs = start_long_run(deep, "", 10)
    elsewhere = open(os.path.join(folder, "tmp", "ipc-folder")).read().strip()
    check(os.path.basename(elsewhere).startswith("capsim-ipc-") and os.path.isdir(elsewhere),
          f"the deep run's sockets are not in a capsim-ipc-* folder: {elsewhere}")
    os.kill(procs["coupler"], signal.SIGKILL)
    stop_time(p, procs, 30)
    left = housekeeping_left(folder, elsewhere)
    check(not left, f"a deep run's killed coupler left {left}")

    huge = os.path.join(runs, "huge.toml")
    with open(huge, "w") as f:
        f.write(open(TINY).read() + ("# " + "x" * 1000 + "\n") * 2100)
    sub = os.path.join(runs, "huge")
    os.makedirs(sub)
    code, out, err = run(huge, sub, timeout=60)
    check(code != 0 and "at most 1048576 bytes" in err, f"a 2 MiB case file: exit {code}\n{err}")
    check(not os.listdir(sub), f"a refused case file was copied: {os.listdir(sub)}")
    print(f"huge case file: {err.strip().splitlines()[-1][:160]}")


if __name__ == "__main__":
    sys.exit(main(globals()))
