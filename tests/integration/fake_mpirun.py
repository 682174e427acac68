"""A stand-in for mpirun, for the launcher's tests of a participant on several ranks (docs/running.md, "The
fluid on several ranks"): writes its arguments and the environment it was given to FAKE_MPIRUN_RECORD (JSON),
prints them, then runs the program after mpirun's options once, as rank 0 of its -np, so that a fluid of one
process stands for the ranks."""
import json
import os
import sys

args = sys.argv[1:]
record = {"argv": args, "env": {k: v for k, v in os.environ.items() if k.startswith(("OMP_", "OMPI_"))}}
with open(os.environ["FAKE_MPIRUN_RECORD"], "w") as f:
    json.dump(record, f)
print("fake mpirun:", json.dumps(record), flush=True)
with_value = {"-np", "-n", "-x", "--bind-to", "--map-by", "--mca"}
i = 0
while i < len(args) and args[i].startswith("-"):
    i += 2 if args[i] in with_value else 1
os.environ["OMPI_COMM_WORLD_RANK"] = "0"
os.execv(args[i], args[i:])
