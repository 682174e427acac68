#!/usr/bin/python3
"""The fluid on many ranks on paper (docs/performance.md, "bench_fluid_ranks"): strong and weak scaling of
capsim's one-grid fluid split over R ranks, from the costs bench_fluid_ranks measures on one machine and a
stated network. Per step and rank:

  lattice      cells per rank / (rate per core)
  halos        per shared face: 5 populations x face nodes x 8 bytes (and back), 2 x 2 x 3 velocities of the
               capsules' rows; each message costs latency + bytes / bandwidth
  every node   the nodes' broadcast from rank 0 (48 bytes a node to each other rank: R - 1 sends, or a tree
               of log2 R), every node's stencil on every rank (per node, measured), the velocities and row
               masses back to rank 0
  IB           the spreading and interpolation of the nodes that touch the rank (shrinks with R)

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


def step_time(box, nodes, ranks, a, p, tree):
    nx, ny, nz = box
    grid = best_grid(ranks, ny, nz)
    if grid is None:
        return None
    _, py, pz = grid
    my, mz = math.ceil(ny / py), math.ceil(nz / pz)
    lattice = nx * (my + 2 * (py > 1)) * (mz + 2 * (pz > 1)) / (p.rate * 1e6)  # ghost layers stepped too
    faces = 2 * (py > 1) * (1 if py == 2 else 2) // (1 if py == 2 else 2) * 2 if False else 0
    messages, sent = 0, 0.0
    for split, other in ((py > 1, mz), (pz > 1, my)):
        if split:
            messages += 4  # two faces, the lattice halo and the velocity frame
            sent += 2 * 5 * nx * other * 8  # the populations, both faces
            sent += 2 * 2 * 3 * nx * min(other, 2 * a + 4) * 8  # the capsules' rows of the velocity frame
    halo = messages * p.latency * 1e-6 + sent / (p.bandwidth * 1e9)
    broadcast_bytes = 48 * nodes
    if ranks == 1:
        broadcast = 0.0
    elif tree:
        broadcast = math.ceil(math.log2(ranks)) * (p.latency * 1e-6 + broadcast_bytes / (p.bandwidth * 1e9))
    else:
        broadcast = (ranks - 1) * (p.latency * 1e-6 + broadcast_bytes / (p.bandwidth * 1e9))
    gather = (ranks - 1) * p.latency * 1e-6 + (24 * nodes + 8 * ny * nz) / (p.bandwidth * 1e9)
    stencils = nodes * p.stencil_us * 1e-6
    ib = nodes * p.ib_us * 1e-6 / ranks
    return lattice + halo + broadcast + gather + stencils + ib, (py, pz)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rate", type=float, default=50.0, help="lattice updates per second per core, millions")
    ap.add_argument("--stencil-us", type=float, default=0.05, help="every node's stencil on every rank, us a node")
    ap.add_argument("--ib-us", type=float, default=0.12, help="spreading and interpolation, us a node on one core")
    ap.add_argument("--bandwidth", type=float, default=10.0, help="network bandwidth per rank, GB/s")
    ap.add_argument("--latency", type=float, default=1.5, help="network latency per message, us")
    p = ap.parse_args()
    print(f"model: {p.rate:g} MLUPS per core, stencils {p.stencil_us:g} us a node on every rank, IB "
          f"{p.ib_us:g} us a node, network {p.bandwidth:g} GB/s and {p.latency:g} us a message")
    cases = {"the paper's case at a/dx = 12, one grid (120^3, 4098 nodes)": ((120, 120, 120), 4098, 12),
             "a suspension box (256^3, 200 capsules of 2562 nodes)": ((256, 256, 256), 200 * 2562, 8)}
    for title, (box, nodes, a) in cases.items():
        print(f"\nstrong scaling, {title}")
        print(f"{'ranks':>6} {'grid':>9} {'ms/step':>9} {'eff. (R-1 sends)':>17} {'eff. (tree)':>12}")
        t1 = step_time(box, nodes, 1, a, p, True)[0]
        for ranks in (1, 2, 4, 16, 64, 256, 1024):
            linear, tree = step_time(box, nodes, ranks, a, p, False), step_time(box, nodes, ranks, a, p, True)
            if linear is None:
                print(f"{ranks:>6}   (the box cannot be split: 4 nodes a rank along y and z at least)")
                continue
            print(f"{ranks:>6} {'1x%dx%d' % tree[1]:>9} {1e3 * tree[0]:9.3f} {t1 / (ranks * linear[0]):17.2f} "
                  f"{t1 / (ranks * tree[0]):12.2f}")
    print("\nweak scaling: a rank box of 120 x m x m per rank, one capsule of 2562 nodes per 64 a^3 (a = 8)")
    print(f"{'m':>4} {'ranks':>6} {'eff. (tree)':>12}")
    for m in (8, 16, 32, 64):
        for ranks in (4, 64, 1024):
            side = int(round(math.sqrt(ranks)))
            box = (120, m * side, m * side)
            nodes = max(1, round(120 * m * m * ranks / (64 * 8 ** 3))) * 2562
            single = 120 * m * m / (p.rate * 1e6) + 2562 * (p.stencil_us + p.ib_us) * 1e-6 * nodes / 2562 / ranks
            t = step_time(box, nodes, ranks, 8, p, True)
            print(f"{m:>4} {ranks:>6} {single / t[0]:12.2f}" if t else f"{m:>4} {ranks:>6}   (too small)")


if __name__ == "__main__":
    main()
