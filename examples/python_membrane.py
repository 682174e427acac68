#!/usr/bin/python3
"""A capsim membrane participant in Python: the template for a solver of your own.

Written from protocol/PROTOCOL.md with Debian's python3, python3-zmq and python3-numpy only. It computes
the paper's flat-triangle finite-element forces for the neo-Hookean (eq. 1, or in Barthes-Biesel's form)
and the Skalak (eq. 2) laws with numpy, and answers the coupler over one ZeroMQ DEALER socket. Use it from a case file:

    [membrane]
    command = "/usr/bin/python3 examples/python_membrane.py"

(the launcher appends --endpoint ADDRESS), or check it against a recording of capsim's own membrane:

    A=$(/usr/bin/python3 -c 'import sys, h5py; print(1e-10 * abs(h5py.File(sys.argv[1], "r")[
        "steps/membrane/reply/arrays/forces"][()]).max())' RUN/exchange.h5)
    ./capsim replay drive --recording RUN/exchange.h5 --role membrane \\
        --command "/usr/bin/python3 examples/python_membrane.py" --rtol 1e-10 --atol "$A"

The absolute tolerance is 1e-10 times the largest recorded force, as the test integration:replay_drive
uses: the two membranes agree to round-off, and round-off is relative to the largest forces, not to each
element. A node whose force is near zero (on a sphere at rest, every node at step 0) differs by about
1e-17 absolutely, which an atol of 1e-20 and any rtol refuse at step 0. (For the tiny case's recording,
tests/data/tiny-exchange.h5, A is 1.5e-14.)

The mechanics, in the strain invariants of each triangle (C = F^T F in the triangle's reference plane,
I1 = tr C - 2, I2 = det C - 1): the second Piola-Kirchhoff tension is S = 2 (W_1 1 + W_2 det(C) C^-1) with
W_k = dW/dI_k, and the nodal forces are -A0 P grad N with P = F S and N the linear shape functions. This is
the same energy as capsim's C++ membrane (membrane/src/fem.cpp), computed another way (no eigenvectors),
so that agreement to round-off checks both.
"""
import argparse
import struct
import sys
import time

import numpy as np
import zmq

# ---- the wire format (PROTOCOL.md §2) ---------------------------------------------------------------------
HEADER = struct.Struct("<4sHHqdII8x")  # magic "CPSM", version, type, step, time, array count, attribute bytes
ARRAY = struct.Struct("<16sIIII")  # name, dtype (1 float64, 2 int32), rows, cols, reserved
TYPES = {"hello": 1, "setup": 2, "ready": 3, "step": 4, "step_reply": 5, "heartbeat": 6, "error": 7,
         "shutdown": 8, "abort": 9, "output": 10, "checkpoint": 11, "restore": 12, "ack": 13}
NAMES = {v: k for k, v in TYPES.items()}


def send(sock, kind, step=0, t=0.0, attrs=None, arrays=()):
    text = "".join(f"{k}={v}\n" for k, v in (attrs or {}).items()).encode()
    head = HEADER.pack(b"CPSM", 1, TYPES[kind], step, t, len(arrays), len(text))
    frames = []
    for name, a in arrays:
        dtype = 1 if a.dtype == np.float64 else 2
        head += ARRAY.pack(name.encode(), dtype, a.shape[0], a.shape[1], 0)
        frames.append(np.ascontiguousarray(a, dtype="<f8" if dtype == 1 else "<i4").tobytes())
    sock.send_multipart([head, text] + frames)


def receive(sock, timeout_s):
    if not sock.poll(int(timeout_s * 1000)):
        sys.exit(f"python_membrane: the coupler sent nothing for {timeout_s} s")
    frames = sock.recv_multipart()
    head = frames[0]
    if len(head) < HEADER.size or head[:4] != b"CPSM":
        raise ValueError("not a capsim message")
    _, version, kind, step, t, count, attr_size = HEADER.unpack_from(head)
    if version != 1 or len(frames) != 2 + count or len(frames[1]) != attr_size:
        raise ValueError("malformed message, or another protocol version")
    attrs = dict(line.partition("=")[::2] for line in frames[1].decode().splitlines())
    arrays = {}
    for i in range(count):
        name, dtype, rows, cols, _ = ARRAY.unpack_from(head, HEADER.size + i * ARRAY.size)
        data = np.frombuffer(frames[2 + i], dtype="<f8" if dtype == 1 else "<i4")
        arrays[name.rstrip(b"\0").decode()] = data.reshape(rows, cols)
    return NAMES.get(kind, str(kind)), step, t, attrs, arrays


# ---- the membrane -------------------------------------------------------------------------------------------
def neo_hookean(I1, I2, E, C):  # W = (E/6) [I1 - log(I2 + 1) + log^2(I2 + 1) / 2]
    L = np.log(I2 + 1)
    return E / 6 * (I1 - L + 0.5 * L * L), np.full_like(I1, E / 6), E / 6 * (L - 1) / (I2 + 1)


def neo_hookean_bb(I1, I2, E, C):  # W = (E/6) [I1 - 1 + 1 / (I2 + 1)]
    return E / 6 * (I1 - 1 + 1 / (I2 + 1)), np.full_like(I1, E / 6), -E / 6 / (I2 + 1) ** 2


def skalak(I1, I2, E, C):  # W = (E/4) [I1^2 / 2 + I1 - I2] + (C E / 8) I2^2
    return (E / 4 * (0.5 * I1 * I1 + I1 - I2) + C * E / 8 * I2 * I2, E / 4 * (I1 + 1),
            -E / 4 + C * E / 4 * I2)


# The laws by the names of the setup's `law`: W, dW/dI1 and dW/dI2 per unit reference area.
LAWS = {"neo-hookean": neo_hookean, "neo-hookean-bb": neo_hookean_bb, "skalak": skalak}


class Membrane:
    def __init__(self, nodes, triangles, law, E, C):
        self.tri = triangles.astype(np.int64)
        self.law, self.E, self.C = law, E, C
        x0, x1, x2 = (nodes[self.tri[:, k]] for k in range(3))
        d1, d2 = x1 - x0, x2 - x0
        e1 = d1 / np.linalg.norm(d1, axis=1)[:, None]
        normal = np.cross(d1, d2)
        self.area = 0.5 * np.linalg.norm(normal, axis=1)
        e2 = np.cross(normal / (2 * self.area)[:, None], e1)
        # The edges in the triangle's own plane, D0 = [[d1.e1, d2.e1], [d1.e2, d2.e2]], and its inverse.
        D0 = np.stack([np.stack([np.sum(d1 * e1, 1), np.sum(d2 * e1, 1)], 1),
                       np.stack([np.sum(d1 * e2, 1), np.sum(d2 * e2, 1)], 1)], 1)
        self.D0inv = np.linalg.inv(D0)
        self.count = len(nodes)

    def derivatives(self, I1, I2):
        """W, dW/dI1, dW/dI2 per unit reference area."""
        return LAWS[self.law](I1, I2, self.E, self.C)

    def forces(self, x, tensions=False):
        x0, x1, x2 = (x[self.tri[:, k]] for k in range(3))
        Ds = np.stack([x1 - x0, x2 - x0], axis=2)  # (T, 3, 2)
        F = Ds @ self.D0inv  # (T, 3, 2)
        Cm = np.transpose(F, (0, 2, 1)) @ F  # (T, 2, 2)
        det = Cm[:, 0, 0] * Cm[:, 1, 1] - Cm[:, 0, 1] * Cm[:, 1, 0]
        I1, I2 = Cm[:, 0, 0] + Cm[:, 1, 1] - 2, det - 1
        W, W1, W2 = self.derivatives(I1, I2)
        Cinv = np.stack([np.stack([Cm[:, 1, 1], -Cm[:, 0, 1]], 1), np.stack([-Cm[:, 1, 0], Cm[:, 0, 0]], 1)], 1)
        S = 2 * (W1[:, None, None] * np.eye(2) + W2[:, None, None] * Cinv)  # det C C^-1 = adj C
        G = -self.area[:, None, None] * (F @ S @ np.transpose(self.D0inv, (0, 2, 1)))  # (T, 3, 2)
        f = np.zeros((self.count, 3))
        np.add.at(f, self.tri[:, 1], G[:, :, 0])
        np.add.at(f, self.tri[:, 2], G[:, :, 1])
        np.add.at(f, self.tri[:, 0], -(G[:, :, 0] + G[:, :, 1]))
        out = {"forces": f, "energy": float(np.sum(self.area * W))}
        if tensions:  # principal Cauchy tensions T_a = (1/l_b) dW/dl_a, larger stretch first
            half = 0.5 * (Cm[:, 0, 0] - Cm[:, 1, 1])
            r = np.sqrt(half * half + Cm[:, 0, 1] ** 2)
            l1 = np.sqrt(0.5 * (Cm[:, 0, 0] + Cm[:, 1, 1]) + r)
            l2 = np.sqrt(det) / l1
            t1 = 2 * l1 / l2 * (W1 + W2 * l2 * l2)
            t2 = 2 * l2 / l1 * (W1 + W2 * l1 * l1)
            out["tensions"] = np.stack([t1, t2], 1)
        return out


def main():
    p = argparse.ArgumentParser(description="capsim membrane participant in Python (examples/)")
    p.add_argument("--endpoint", required=True)
    p.add_argument("--receive-timeout", type=float, default=30.0)
    args = p.parse_args()
    sock = zmq.Context.instance().socket(zmq.DEALER)
    sock.setsockopt(zmq.LINGER, 0)
    sock.connect(args.endpoint)
    # "stateless": the forces depend on the setup and the positions alone, so a restarted run needs nothing
    # of this process but its setup (PROTOCOL.md §5).
    send(sock, "hello", attrs={"role": "membrane", "solver": "python-membrane", "solver_version": "1.0",
                               "capabilities": "stateless", "units.dx": 1, "units.dt": 1, "units.rho0": 1,
                               "force_convention": "nodal_force_on_fluid", "ib_kernel": "none"})
    membrane = None
    while True:
        kind, step, t, attrs, arrays = receive(sock, args.receive_timeout)
        if kind == "heartbeat":  # the coupler is alive (it waits for the fluid): the deadline starts again
            continue
        try:
            if kind == "setup":
                law = attrs["law"]
                if law not in LAWS:
                    raise ValueError(f"unknown law '{law}' (this membrane has {', '.join(LAWS)})")
                membrane = Membrane(arrays["reference_nodes"], arrays["triangles"], law, float(attrs["modulus_E"]),
                                    float(attrs.get("area_ratio_C", 0)))
                send(sock, "ready", step, t, {"node_count": attrs["node_count"],
                                              "topology_hash": attrs["topology_hash"]})
            elif kind == "step":
                start = time.perf_counter()
                out = membrane.forces(arrays["positions"], attrs.get("tensions") == "1")
                reply = [("forces", out["forces"])] + ([("tensions", out["tensions"])] if "tensions" in out else [])
                send(sock, "step_reply", step, t, {"energy": repr(out["energy"]),
                                                   "compute_seconds": repr(time.perf_counter() - start)}, reply)
            elif kind in ("shutdown", "abort"):
                send(sock, "ack", step, t)
                return 0 if kind == "shutdown" else 2
            else:
                send(sock, "error", step, t, {"code": "unsupported", "text": f"python_membrane has no {kind}"})
        except Exception as e:  # the coupler stops the run with this reason
            send(sock, "error", step, t, {"code": "step_failed" if kind == "step" else "setup_failed",
                                          "text": f"python_membrane: {type(e).__name__}: {e}"})


if __name__ == "__main__":
    sys.exit(main())
