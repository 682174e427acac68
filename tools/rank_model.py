#!/usr/bin/python3
"""The fluid on many ranks on paper (docs/performance.md, "bench_fluid_ranks"): strong and weak scaling of
capsim's one-grid fluid split over R ranks, from the costs bench_fluid_ranks measures on one machine and a
stated network. Per step and rank:

  lattice      cells per rank / (rate per core)
  halos        per shared face: 5 populations x face nodes x 8 bytes (and back), 2 x 2 x 3 velocities of the
               capsules' rows; each message costs latency + bytes / bandwidth
  rank 0       every node's stencil (the refusals and the owners), and the nodes near each rank sent to it
               (56 bytes a node, each node to the ranks whose frames it reaches), the velocities (24 bytes a
               node) and row masses (8 bytes a row) back: the part that does not shrink with R
  IB           each rank's nodes: their stencils again, the spreading and interpolation (shrinks with R)

    tools/rank_model.py [--rate MLUPS_PER_CORE] [--stencil-us US_PER_NODE] [--bandwidth GBS] [--latency US]
"""
import argparse
import math


def best_grid(ranks, ny, nz):
    """The 1 x py x pz grid with the fewest halo cells on the largest rank (fluid/rank_grid.cpp's rule)."""
    best = None
    for pz in range(1, ranks + 1):
        if ranks % pz:
            continue
        py = ranks // pz
        if (py > 1 and ny < 4 * py) or (pz > 1 and nz < 4 * pz):
            continue
        halo = (2 * math.ceil(nz / pz) if py > 1 else 0) + (2 * math.ceil(ny / py) if pz > 1 else 0)
        if best is None or halo < best[0]:
            best = (halo, py, pz)
    return best


def step_time(box, nodes, ranks, a, p):
    nx, ny, nz = box
    grid = best_grid(ranks, ny, nz)
    if grid is None:
        return None
    _, py, pz = grid
    my, mz = math.ceil(ny / py), math.ceil(nz / pz)
    lattice = nx * (my + 2 * (py > 1)) * (mz + 2 * (pz > 1)) / (p.rate * 1e6)  # ghost layers stepped too
    messages, sent = 0, 0.0
    for split, other in ((py > 1, mz), (pz > 1, my)):
        if split:
            messages += 4  # two faces, the lattice halo and the velocity frame
            sent += 2 * 5 * nx * other * 8  # the populations, both faces
            sent += 2 * 2 * 3 * nx * min(other, 2 * a + 4) * 8  # the capsules' rows of the velocity frame
    halo = messages * p.latency * 1e-6 + sent / (p.bandwidth * 1e9)
    # A node reaches the frames of the ranks within 3 cells of its stencil: about (1 + 8 / m)^2 ranks for
    # parts of m nodes along y and z.
    dup = (1 + 8 / my if py > 1 else 1) * (1 + 8 / mz if pz > 1 else 1)
    bw, lat = p.bandwidth * 1e9, p.latency * 1e-6
    rank0 = nodes * p.stencil_us * 1e-6 + (ranks - 1) * 2 * lat + (56 * nodes * dup + 24 * nodes + 8 * ny * nz) / bw
    ib = nodes * dup / ranks * (p.stencil_us + p.ib_us) * 1e-6
    return lattice + halo + rank0 + ib, (py, pz)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rate", type=float, default=50.0, help="lattice updates per second per core, millions")
    ap.add_argument("--stencil-us", type=float, default=0.05, help="every node's stencil on every rank, us a node")
    ap.add_argument("--ib-us", type=float, default=0.12, help="spreading and interpolation, us a node on one core")
    ap.add_argument("--bandwidth", type=float, default=10.0, help="network bandwidth per rank, GB/s")
    ap.add_argument("--latency", type=float, default=1.5, help="network latency per message, us")
    p = ap.parse_args()
    print(f"model: {p.rate:g} MLUPS per core, a node's stencil {p.stencil_us:g} us, spreading and interpolation "
          f"{p.ib_us:g} us a node, network {p.bandwidth:g} GB/s and {p.latency:g} us a message")
    cases = {"the paper's case at a/dx = 12, one grid (120^3, 4098 nodes)": ((120, 120, 120), 4098, 12),
             "a suspension box (256^3, 200 capsules of 2562 nodes)": ((256, 256, 256), 200 * 2562, 8)}
    for title, (box, nodes, a) in cases.items():
        print(f"\nstrong scaling, {title}")
        print(f"{'ranks':>6} {'grid':>9} {'ms/step':>9} {'efficiency':>11}")
        t1 = step_time(box, nodes, 1, a, p)[0]
        for ranks in (1, 2, 4, 8, 16, 32, 64, 256, 1024):
            t = step_time(box, nodes, ranks, a, p)
            if t is None:
                print(f"{ranks:>6}   (the box cannot be split: 4 nodes a rank along y and z at least)")
                continue
            share = (box[0], math.ceil(box[1] / t[1][0]), math.ceil(box[2] / t[1][1]))
            print(f"{ranks:>6} {'1x%dx%d' % t[1]:>9} {1e3 * t[0]:9.3f} {t1 / (ranks * t[0]):11.2f}   "
                  f"a rank's box {share[0]} x {share[1]} x {share[2]}")
    print("\nweak scaling: a rank box of 120 x m x m per rank, one capsule of 2562 nodes per 64 a^3 (a = 8)")
    print(f"{'m':>4} {'ranks':>6} {'efficiency':>11}")
    for m in (8, 16, 32, 64):
        for ranks in (4, 64, 1024):
            side = int(round(math.sqrt(ranks)))
            box = (120, m * side, m * side)
            nodes = max(1, round(120 * m * m * ranks / (64 * 8 ** 3))) * 2562
            single = 120 * m * m / (p.rate * 1e6) + 2562 * (p.stencil_us + p.ib_us) * 1e-6 * nodes / 2562 / ranks
            t = step_time(box, nodes, ranks, 8, p)
            print(f"{m:>4} {ranks:>6} {single / t[0]:11.2f}" if t else f"{m:>4} {ranks:>6}   (too small)")


if __name__ == "__main__":
    main()
