#!/usr/bin/python3
"""How a run ends when a process dies, freezes or is signalled, through the real launcher (./capsim run) and
the real executables: every process stops within the issue's seconds, the launcher names the culprit and
exits with the right status, and the outputs stay readable (docs/running.md):

    stop_tests.py SOURCE_DIR BUILD_DIR TEST_NAME
"""
import os
import signal
import subprocess
import sys
import time

from harness import *  # noqa: F401,F403 (the shared helpers of every integration test)


def kill_participant(runs, role):
    p, folder, procs = start_long_run(runs, "[output]\nflush_every = 10\n", 40)
    os.kill(procs[role], signal.SIGKILL)
    killed_at = time.monotonic()
    wait_for(lambda: not any(running(pid) for pid in procs.values()), STOP_WITHIN,
             f"every process to stop after kill -9 of the {role}")
    stopped = time.monotonic() - killed_at
    out, err = p.communicate(timeout=STOP_WITHIN)
    check(p.returncode != 0, f"./capsim run exited 0 after the {role} was killed")
    check(f"{role} exited with status 137 (killed by signal 9" in err and f"{role}.log" in err,
          f"the launcher does not name the dead {role} and its log:\n{err}")
    h5, rows, _ = diagnostics(folder)  # a plain h5py open: the coupler closed the file
    steps = h5["step"]
    check(len(steps) >= 40, f"only {len(steps)} rows survived")
    every = int(steps[1] - steps[0])
    check(all(int(b - a) == every for a, b in zip(steps, steps[1:])), "rows are missing in diagnostics.h5")
    check([int(float(r["step"])) for r in rows] == [int(s) for s in steps], "h5 and csv rows differ")
    check("disconnected" in read_log(folder, "coupler"), "the coupler does not say the peer disconnected")
    print(f"all processes stopped {stopped:.2f} s after kill -9 of the {role}; {len(steps)} rows kept")


def test_kill_membrane(runs):
    kill_participant(runs, "membrane")


def test_kill_fluid(runs):
    kill_participant(runs, "fluid")


def test_stuck_membrane(runs):
    """A participant that stops answering (SIGSTOP: its process and ZeroMQ's I/O thread frozen) is found by
    the transport's heartbeats within their 5 s timeout, and every process stops within 5 s after that."""
    p, folder, procs = start_long_run(runs, "", 20)
    os.kill(procs["membrane"], signal.SIGSTOP)
    frozen_at = time.monotonic()
    detection = 5.0 + 2.0  # ZMTP heartbeat timeout, plus the heartbeat interval and scheduling slack
    wait_for(lambda: not running(procs["coupler"]), detection, "the coupler to notice the frozen membrane")
    noticed = time.monotonic() - frozen_at
    wait_for(lambda: not any(running(pid) for pid in procs.values()), STOP_WITHIN, "every process to stop")
    out, err = p.communicate(timeout=STOP_WITHIN)
    check(p.returncode != 0, "./capsim run exited 0 with a frozen membrane")
    log = read_log(folder, "coupler")
    check("membrane disconnected while waiting for step" in log and "stopped answering" in log,
          f"the coupler does not name the frozen membrane:\n{log}")
    h5, rows, _ = diagnostics(folder)
    check(len(h5["step"]) == len(rows) and len(rows) > 20, "diagnostics incomplete")
    print(f"the coupler noticed the frozen membrane after {noticed:.1f} s")


def test_interrupt(runs):
    p, folder, procs = start_long_run(runs, "", 20)
    os.killpg(p.pid, signal.SIGINT)  # what Ctrl-C in a terminal does: the whole foreground group
    sent = time.monotonic()
    wait_for(lambda: not any(running(pid) for pid in procs.values()), STOP_WITHIN,
             "every process to stop after Ctrl-C")
    stopped = time.monotonic() - sent
    out, err = p.communicate(timeout=STOP_WITHIN)
    check(p.returncode == 130, f"./capsim run exited {p.returncode} after Ctrl-C, expected 130\n{out}\n{err}")
    log = read_log(folder, "coupler")
    check("interrupted by signal 2" in log, "the coupler's last lines are missing from coupler.log:\n" + log[-2000:])
    h5, rows, _ = diagnostics(folder)
    check(len(h5["step"]) == len(rows) and len(rows) > 20, "diagnostics incomplete after Ctrl-C")
    check_series(os.path.join(folder, "vtk", "membrane.pvd"))
    print(f"all processes stopped {stopped:.2f} s after Ctrl-C; {len(rows)} rows kept")


def test_hangup(runs):
    """A closed terminal (SIGHUP to the whole foreground group) stops every process like Ctrl-C: within the
    issue's seconds, outputs readable, the coupler's last lines kept, the launcher's status 128 + 1."""
    p, folder, procs = start_long_run(runs, "", 20)
    os.killpg(p.pid, signal.SIGHUP)
    wait_for(lambda: not any(running(pid) for pid in procs.values()), STOP_WITHIN,
             "every process to stop after SIGHUP")
    out, err = p.communicate(timeout=STOP_WITHIN)
    check(p.returncode == 129, f"./capsim run exited {p.returncode} after SIGHUP, expected 129\n{out}\n{err}")
    h5, rows, _ = diagnostics(folder)
    check(len(h5["step"]) == len(rows) and len(rows) > 20, "diagnostics incomplete after SIGHUP")
    check("interrupted by signal 1" in read_log(folder, "coupler"), "the coupler did not stop on SIGHUP")


def test_hangup_closed_terminal(runs):
    """SIGHUP from a terminal that is really gone: the launcher's stdout and stderr are a pseudo-terminal whose
    other end is closed, so every sentence it writes fails (EIO). It must still stop every process within the
    issue's seconds and exit 129; a failed write under set -e used to end it first, leaving the processes."""
    import pty
    master, slave = pty.openpty()
    case = make_case(runs, "[flow]\nkt_end = 40\n")
    p = start(case, runs, stdin=subprocess.DEVNULL, stdout=slave, stderr=slave)
    os.close(slave)
    try:
        # Keep the terminal drained while the run starts, so that the launcher never blocks on it.
        end = time.monotonic() + 60
        while not started(runs) and time.monotonic() < end:
            try:
                os.read(master, 65536)
            except OSError:
                pass
            time.sleep(0.05)
        check(started(runs), "the run did not start")
        folder = run_folder(runs)
        csv_path = os.path.join(folder, "diagnostics.csv")
        wait_for(lambda: os.path.exists(csv_path) and csv_lines(csv_path) > 20, 60, "diagnostic rows")
        procs = pids(folder)
    finally:
        os.close(master)  # the terminal is gone: writes to it fail from now on
    os.killpg(p.pid, signal.SIGHUP)
    sent = time.monotonic()
    wait_for(lambda: not any(running(pid) for pid in procs.values()), STOP_WITHIN,
             "every process to stop after the terminal closed")
    p.wait(timeout=STOP_WITHIN)
    check(p.returncode == 129, f"the launcher exited {p.returncode} after SIGHUP with its terminal gone, "
                               "expected 129")
    h5, rows, _ = diagnostics(folder)
    check(len(h5["step"]) == len(rows) and len(rows) > 20, "diagnostics incomplete after SIGHUP")
    print(f"all processes stopped {time.monotonic() - sent:.2f} s after the terminal closed")


def test_early_signal(runs):
    """SIGTERM to the launcher while the coupler is still starting (before it has written its launch files,
    or just after): the launcher passes the signal on and everything stops within the issue's seconds, with
    the status 128 + 15. The signal is sent at several moments, so that some land before the participants
    exist."""
    for delay in (0.0, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4):
        sub = os.path.join(runs, f"at-{delay}")
        os.makedirs(sub)
        p = start(make_case(sub, "[flow]\nkt_end = 40\n"), sub)
        time.sleep(delay)
        p.send_signal(signal.SIGTERM)
        sent = time.monotonic()
        try:
            out, err = p.communicate(timeout=STOP_WITHIN + 1)
        except subprocess.TimeoutExpired:
            raise Failure(f"the launcher signalled {delay} s after its start did not exit within "
                          f"{STOP_WITHIN + 1} s")
        # 143 from the trap; -15 when the signal came before the trap was set, and before any process was
        # started (the trap is set before the coupler starts).
        check(p.returncode in (143, -15), f"the launcher signalled {delay} s after its start exited "
              f"{p.returncode}, expected 143\n{out}\n{err}")
        left = [f for f in os.listdir(sub) if os.path.isdir(os.path.join(sub, f))]
        for folder in (os.path.join(sub, f) for f in left):
            alive = [role for role, pid in pids(folder).items() if running(pid)]
            check(not alive, f"still running {time.monotonic() - sent:.1f} s after the signal: {alive}")
        print(f"signalled after {delay} s: exit {p.returncode} in {time.monotonic() - sent:.2f} s")


def test_stuck_coupler(runs):
    """A coupler that ignores Ctrl-C (a stand-in that never stops, tests/integration/fake_coupler.py, with
    participants that only sleep): the launcher does not wait for it for ever. 30 s + 2 x (the receive
    timeout + 1 s) after the signal (34 s here: the coupler's time to ask for checkpoints and stop the
    participants) it stops every process itself, says so, and exits 130."""
    fake = os.path.join(runs, "fake-build")
    os.makedirs(os.path.join(fake, "bin"))
    wrapper = os.path.join(fake, "bin", "capsim-coupler")
    with open(wrapper, "w") as f:
        f.write(f'#!/bin/sh\nexec /usr/bin/python3 {os.path.join(HERE, "fake_coupler.py")} "$@"\n')
    os.chmod(wrapper, 0o755)
    env = launcher_env(runs)
    env["CAPSIM_BUILD_DIR"] = fake
    p = start(make_case(runs), runs, env=env)
    wait_for(lambda: any(d.startswith("stuck-") for d in os.listdir(runs)), 30, "the run folder")
    folder = os.path.join(runs, next(d for d in os.listdir(runs) if d.startswith("stuck-")))
    # The participants must have their own sessions before Ctrl-C goes to the launcher's group, else it
    # would reach one that setsid has not yet moved, and the run would end for that reason.
    wait_for(lambda: len(pids(folder)) == 3 and running(pids(folder)["coupler"]) and
             all(session_leader(pids(folder)[role]) for role in ("membrane", "fluid")), 30,
             "the stuck coupler and its two participants")
    procs = pids(folder)
    os.killpg(p.pid, signal.SIGINT)
    sent = time.monotonic()
    try:
        out, err = p.communicate(timeout=34 + STOP_WITHIN + 10)
    except subprocess.TimeoutExpired:
        raise Failure(f"the launcher was still waiting {34 + STOP_WITHIN + 10} s after Ctrl-C")
    finally:
        # Whatever the launcher did, none of the stand-ins outlives the test (they have no parent-death
        # signal, and kill_leftovers only looks after launchers that are still running).
        left = [role for role, pid in procs.items() if running(pid)]
        for pid in procs.values():
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
    took = time.monotonic() - sent
    check(p.returncode == 130, f"exit {p.returncode} after Ctrl-C, expected 130\n{out}\n{err}")
    check("nothing stopped within 34 s of the signal" in err, f"the launcher did not say why it stopped:\n{err}")
    check(34 <= took <= 34 + STOP_WITHIN + 2,
          f"stopped {took:.1f} s after Ctrl-C, expected 34 to {34 + STOP_WITHIN + 2}")
    check(not left, f"still running after the launcher exited: {left}")
    print(f"the launcher stopped the stuck coupler and its participants {took:.1f} s after Ctrl-C")


def test_launcher_killed(runs):
    """kill -9 of the launcher leaves nothing behind: the coupler and both participants get SIGTERM from the
    kernel (parent-death signal), flush and stop within the issue's seconds."""
    p, folder, procs = start_long_run(runs, "", 20)
    os.kill(p.pid, signal.SIGKILL)
    wait_for(lambda: not any(running(pid) for pid in procs.values()), STOP_WITHIN,
             "every process to stop after the launcher was killed")
    p.communicate(timeout=STOP_WITHIN)
    h5, rows, _ = diagnostics(folder)
    check(len(h5["step"]) == len(rows) and len(rows) > 20, "diagnostics incomplete after the launcher died")


if __name__ == "__main__":
    sys.exit(main(globals()))
