#!/usr/bin/python3
"""A coupler that never stops, for the launcher's deadline after a stop signal (stop_tests.py,
test_stuck_coupler): it writes the launch files of two participants that only sleep, then ignores INT,
TERM and HUP and sleeps. Called as the launcher calls capsim-coupler: --run-folder-prefix CASE, then
--case CASE --run-dir DIR."""
import os
import signal
import sys
import time

args = sys.argv[1:]
if args[:1] == ["--run-folder-prefix"]:
    print("stuck")
    sys.exit(0)
for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
    signal.signal(s, signal.SIG_IGN)
run_dir = args[args.index("--run-dir") + 1]
os.makedirs(os.path.join(run_dir, "launch"), exist_ok=True)
for role in ("membrane", "fluid"):
    # address, receive timeout (1 s: the launcher's deadline is then 30 + 2 x (1 + 1) s), key file, program,
    # ranks, command
    fields = ["ipc:///nonexistent", "1", "", "capsim-" + role, "1", "/usr/bin/python3", "-c",
              "import time; time.sleep(120)"]
    path = os.path.join(run_dir, "launch", role)
    with open(path + ".tmp", "wb") as f:
        f.write(b"".join(x.encode() + b"\0" for x in fields))
    os.rename(path + ".tmp", path)
print("fake coupler: launch files written, ignoring stop signals", flush=True)
time.sleep(120)
