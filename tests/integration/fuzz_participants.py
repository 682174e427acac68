#!/usr/bin/python3
"""Fuzzing of the participants (protocol/PROTOCOL.md): thousands of mutated protocol messages, from a seeded and so
reproducible generator, against capsim-membrane and capsim-fluid; no crash and no hang allowed.

    fuzz_participants.py BUILD_DIR RECORDING [--messages N] [--seed S]

The seeds are the real setup and step requests of a recording (tests/data/tiny-exchange.h5). Each trial
starts a participant, plays the coupler: takes its hello, sends the setup, then up to 40 steps, any of
them mutated, and, as the coupler does, aborts the participant after an error reply: bytes of the header flipped, frames cut, added or dropped, array
descriptors with other shapes or types, attribute values replaced by garbage, huge, negative or
non-finite numbers, keys removed, unknown message types, steps out of order. After each message the
participant must answer (a reply or an error) or exit on its own with a non-signal status within the
deadline. A process killed by a signal is a crash; one that neither answers nor exits is a hang.
"""
import argparse
import os
import random
import signal
import struct
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np
import zmq

from fake_participant import HEADER, TYPES, encode  # the one Python codec of the tests

DEADLINE = 10.0  # seconds for an answer or an exit: far above a tiny case's step (ms)


def recorded(f, group):
    """A handshake message of the recording: (attributes, arrays)."""
    attrs = dict(f[group + "/attributes"].attrs)
    arrays = []
    for name in f[group + "/arrays"]:
        a = f[group + "/arrays/" + name][()]
        arrays.append((name, a.astype(np.int32) if a.dtype == np.int32 else a.astype(np.float64)))
    return attrs, arrays


def step_request(f, role, i):
    attrs = {}
    if f"steps/{role}/request/attributes" in f:
        for key in f[f"steps/{role}/request/attributes"]:
            v = f[f"steps/{role}/request/attributes/{key}"][i, 0]
            if np.isfinite(v):
                attrs[key] = int(v) if v == int(v) else repr(float(v))
    arrays = [(name, f[f"steps/{role}/request/arrays/{name}"][i].astype(np.float64))
              for name in f[f"steps/{role}/request/arrays"]]
    return attrs, arrays


GARBAGE = ["", "-1", "0", "1e400", "nan", "-inf", "18446744073709551616", "4294967312", "65536", "1e-320",
           "abc", "1.5", " 1", "0x10", "9" * 300, "cosine4", "neo-hookean", "\xff"]


def mutate(rng, kind, step, attrs, arrays):
    """One mutated message (a list of frames) from a valid one, or the valid one itself."""
    attrs, arrays = dict(attrs), list(arrays)
    choice = rng.randrange(12)
    if choice == 0 and attrs:  # an attribute's value replaced
        key = rng.choice(sorted(attrs))
        attrs[key] = rng.choice(GARBAGE)
    elif choice == 1 and attrs:  # an attribute removed
        del attrs[rng.choice(sorted(attrs))]
    elif choice == 2 and arrays:  # an array's rows or columns changed (with the data to match, or not)
        i = rng.randrange(len(arrays))
        name, a = arrays[i]
        rows = max(0, a.shape[0] + rng.choice([-1, 1, -a.shape[0], 1000]))
        arrays[i] = (name, np.resize(a, (rows, a.shape[1])) if rng.random() < 0.5 else a)
    elif choice == 3 and arrays:  # an array dropped
        del arrays[rng.randrange(len(arrays))]
    elif choice == 4 and arrays:  # non-finite or huge values
        i = rng.randrange(len(arrays))
        name, a = arrays[i]
        if a.dtype == np.float64:
            a = a.copy()
            a.flat[rng.randrange(a.size)] = rng.choice([np.nan, np.inf, -np.inf, 1e308, -1e300])
        else:
            a = a.copy()
            a.flat[rng.randrange(a.size)] = rng.choice([-1, 2**31 - 1, 100000])
        arrays[i] = (name, a)
    elif choice == 5:  # another step number (out of order)
        step = rng.choice([step + 7, -1, 2**62])
    frames = encode(kind, step, float(step), attrs, arrays)
    if choice == 6:  # bytes of the header flipped
        head = bytearray(frames[0])
        for _ in range(rng.randint(1, 4)):
            head[rng.randrange(len(head))] ^= 1 << rng.randrange(8)
        frames[0] = bytes(head)
    elif choice == 7:  # a frame cut short or grown
        i = rng.randrange(len(frames))
        frames[i] = frames[i][: rng.randrange(len(frames[i]) + 1)] if rng.random() < 0.5 else frames[i] + b"\0" * 9
    elif choice == 8:  # a frame dropped or added
        if rng.random() < 0.5 and len(frames) > 1:
            del frames[rng.randrange(len(frames))]
        else:
            frames.append(b"\1" * rng.randrange(64))
    elif choice == 9:  # an unknown or unexpected message type
        head = bytearray(frames[0])
        head[6:8] = struct.pack("<H", rng.choice([0, 14, 99, 65535, TYPES["hello"], TYPES["ready"]]))
        frames[0] = bytes(head)
    elif choice == 10:  # the descriptor's dtype or name garbled
        if len(frames[0]) > HEADER.size:
            head = bytearray(frames[0])
            head[HEADER.size + rng.choice([0, 15, 16, 20, 24])] = rng.randrange(256)
            frames[0] = bytes(head)
    return frames  # choice 11 (and the cases that did not apply): the valid message


class Participant:
    def __init__(self, binary, folder, index):
        self.context = zmq.Context.instance()
        self.socket = self.context.socket(zmq.DEALER)
        self.socket.setsockopt(zmq.LINGER, 0)
        address = f"ipc://{folder}/p{index}.sock"
        self.socket.bind(address)
        # One thread that sleeps when idle: the target is the message handling, and spinning OpenMP threads
        # of hundreds of short-lived fluids would starve a loaded 2-core machine.
        env = dict(os.environ, OMP_NUM_THREADS="1", OMP_WAIT_POLICY="PASSIVE")
        self.process = subprocess.Popen([binary, "--endpoint", address, "--receive-timeout", "5"], env=env,
                                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def send(self, frames):
        """Sends `frames`; False when the participant is gone. A DEALER with no connected peer cannot send
        (it would block), so the socket is polled for room while the process is watched."""
        end = time.monotonic() + DEADLINE
        while time.monotonic() < end:
            if self.socket.poll(50, zmq.POLLOUT):
                try:
                    self.socket.send_multipart(frames, flags=zmq.NOBLOCK)
                    return True
                except zmq.Again:
                    pass
            if self.process.poll() is not None:
                return False
        raise RuntimeError(f"hang: the participant took no message for {DEADLINE} s")

    def answer(self):
        """'reply' or 'error' (what came back), 'exited' (a non-signal status), or raises on a crash or hang."""
        end = time.monotonic() + DEADLINE
        while time.monotonic() < end:
            if self.socket.poll(50):
                frames = self.socket.recv_multipart()
                kind = struct.unpack_from("<H", frames[0], 6)[0] if len(frames[0]) >= 8 else 0
                if kind == TYPES["heartbeat"]:
                    continue
                return "error" if kind == TYPES["error"] else "reply"
            status = self.process.poll()
            if status is not None:
                if status < 0:
                    raise RuntimeError(f"crash: killed by signal {-status}")
                return "exited"
        raise RuntimeError(f"hang: no answer and no exit in {DEADLINE} s")

    def close(self):
        if self.process.poll() is None:
            # As a coupler that is gone: a participant keeps answering for 3 s after a stop signal while its
            # coupler is there (PROTOCOL.md §8), and stops at once when it is not.
            self.socket.close()
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(5)
            except subprocess.TimeoutExpired:
                self.process.kill()
                raise RuntimeError("hang: did not stop within 5 s of SIGTERM")
        elif self.process.returncode < 0 and self.process.returncode != -signal.SIGTERM:
            raise RuntimeError(f"crash: killed by signal {-self.process.returncode}")
        if not self.socket.closed:
            self.socket.close()


def fuzz(role, binary, f, rng, messages, folder):
    setup_attrs, setup_arrays = recorded(f, f"handshake/{role}/setup")
    steps = [step_request(f, role, i) for i in range(len(f[f"steps/{role}/step"]))]
    sent, outcomes, index = 0, {"reply": 0, "error": 0, "exited": 0}, 0
    while sent < messages:
        p = Participant(binary, folder, index)
        index += 1
        try:
            if p.answer() != "reply":  # the hello
                raise RuntimeError("no hello")
            frames = mutate(rng, "setup", 0, setup_attrs, setup_arrays) if rng.random() < 0.3 else \
                encode("setup", 0, 0.0, setup_attrs, setup_arrays)
            if not p.send(frames):
                continue
            sent += 1
            outcome = p.answer()
            outcomes[outcome] += 1
            if outcome == "error":  # a refused setup: the coupler aborts the participant (PROTOCOL.md §4)
                if p.send(encode("abort", 0, 0.0, {"reason": "fuzz: setup refused"}, [])):
                    p.answer()
                continue
            n = 0
            while outcome == "reply" and sent < messages and p.process.poll() is None and n < 40:
                attrs, arrays = steps[n % len(steps)]
                if not p.send(mutate(rng, "step", n, attrs, arrays)):
                    outcome = "exited"
                    break
                sent += 1
                outcome = p.answer()
                outcomes[outcome] += 1
                n += 1
            if outcome == "error":  # the coupler stops a run whose participant refused a step: abort
                if p.send(encode("abort", n, float(n), {"reason": "fuzz: step refused"}, [])):
                    p.answer()
        except RuntimeError as e:
            raise RuntimeError(f"{role}, after {sent} messages (seed trial {index}): {e}") from None
        finally:
            p.close()
    return sent, outcomes, index


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("build")
    parser.add_argument("recording")
    parser.add_argument("--messages", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=20261217)
    args = parser.parse_args()
    rng = random.Random(args.seed)
    folder = tempfile.mkdtemp(prefix="capsim-fuzz-")
    failed = False
    with h5py.File(args.recording, "r") as f:
        for role in ("membrane", "fluid"):
            binary = os.path.join(args.build, "bin", f"capsim-{role}")
            start = time.monotonic()
            try:
                sent, outcomes, started = fuzz(role, binary, f, rng, args.messages, folder)
                print(f"{role}: {sent} messages, {outcomes['reply']} answered, {outcomes['error']} refused with an "
                      f"error reply, {outcomes['exited']} ended the "
                      f"participant (a named failure), {started} processes, no crash, no hang "
                      f"({time.monotonic() - start:.0f} s, seed {args.seed})")
            except RuntimeError as e:
                print(f"FAILED {e}")
                failed = True
    os.system(f"rm -rf {folder}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
