"""Checks that files written by capsim::io open in h5py (Debian's python3-h5py).

Usage: check_h5py.py WRITER, where WRITER is the io_write_samples helper. Exit 77 (skipped) without h5py.
"""
import os
import subprocess
import sys
import tempfile

try:
    import h5py
except ImportError:
    print("h5py is not installed: skipped")
    sys.exit(77)

COLUMNS = ["step", "kt", "D", "theta"]
failures = []


def expect(condition, message):
    if not condition:
        failures.append(message)


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [[float(v) for v in line.split(",")] for line in f]
    return header, rows


with tempfile.TemporaryDirectory() as folder:
    subprocess.run([sys.argv[1], folder], check=True)
    header, rows = read_csv(os.path.join(folder, "diagnostics.csv"))
    expect(header == COLUMNS, f"CSV header {header}")
    expect(len(rows) == 50, f"CSV has {len(rows)} rows")

    # A cleanly closed file opens in plain read mode. The root group lists the columns in creation order
    # (h5py's File object itself lists them by name, as it looks at the file's creation properties).
    with h5py.File(os.path.join(folder, "diagnostics.h5"), "r") as f:
        expect(list(f["/"]) == COLUMNS, f"h5py lists the columns of '/' as {list(f['/'])}")
        for c, name in enumerate(COLUMNS):
            values = list(f[name][:])
            expect(values == [row[c] for row in rows], f"column {name} differs from the CSV")
        expect(f.attrs["G"] == 0.05, f"attribute G = {f.attrs['G']}")
        expect(f.attrs["law"] == "neo-hookean", f"attribute law = {f.attrs['law']!r}")

    # A killed writer's file opens for SWMR reading and holds the 30 flushed rows.
    with h5py.File(os.path.join(folder, "killed.h5"), "r", swmr=True) as f:
        for c, name in enumerate(COLUMNS):
            values = list(f[name][:])
            expect(values == [row[c] for row in rows[:30]], f"killed file: column {name} is {values}")

    with h5py.File(os.path.join(folder, "exchange.h5"), "r") as f:
        nodes = f["setup/membrane/nodes"]
        expect(nodes.shape == (5, 3), f"setup nodes shape {nodes.shape}")
        expect(f["setup/membrane"].attrs["law"] == "skalak", "setup attribute law")
        positions = f["steps/positions"]
        expect(positions.shape == (4, 5, 3), f"positions shape {positions.shape}")
        expect(float(positions[3, 4, 2]) == 0.5 * 14 + 4.0, f"positions[3, 4, 2] = {positions[3, 4, 2]}")
        expect(list(f["steps/index"][:]) == [0.0, 1.0, 2.0, 3.0], "step index")

for message in failures:
    print("FAILED:", message)
sys.exit(1 if failures else 0)
