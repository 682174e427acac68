// Immersed-boundary cost per coupling step (eqs. 5-7; docs/performance.md): stencils, clearing last step's
// cells, spreading and interpolation for 4098 nodes on a sphere of radius 12 (the paper's capsule, a = 12
// fine spacings, octahedral mesh of 4098 nodes) at the centre of the paper's 48^3 fine block. Goal:
// interpolation + spreading <= 0.5 ms at 2 threads.

#include "bench_util.hpp"

#include "capsim/fluid/block.hpp"
#include "capsim/fluid/immersed_boundary.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <omp.h>
#include <string>
#include <vector>

using namespace capsim::fluid;

using capsim::bench::load_average;
using capsim::bench::median;
using capsim::bench::now;

int main(int argc, char** argv) {
    capsim::bench::goals().take_flag(argc, argv);
    std::printf("bench_ibm: immersed boundary on the fine block, 4098 nodes, sphere of radius 12 in 48^3\n");
    std::printf("load average at start: %s (other work on the machine lowers every figure)\n",
                load_average().c_str());
    const int nodes = 4098;
    const double radius = 12.0;
    const BlockGeometry g{{48, 48, 48}, {0, 0, 0}, 1.0};
    const BlockFaces faces = shear_faces({-0.01, 0, 0}, {0.01, 0, 0});
    // Quasi-uniform points on the sphere (Fibonacci lattice): the same count and spacing as the mesh nodes,
    // which is all the cost depends on. Forces: radial, like a membrane under tension.
    std::vector<double> X(3 * nodes);
    std::vector<double> F(3 * nodes);
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    for (int n = 0; n < nodes; ++n) {
        const double z = 1.0 - 2.0 * (n + 0.5) / nodes;
        const double r = std::sqrt(1.0 - z * z);
        const double phi = golden * n;
        const double d[3] = {r * std::cos(phi), r * std::sin(phi), z};
        for (int a = 0; a < 3; ++a) {
            X[3 * n + a] = 24.0 + radius * d[a];
            F[3 * n + a] = -1e-4 * d[a];
        }
    }
    std::vector<double> velocity(3 * g.cells());
    for (std::int64_t c = 0; c < g.cells(); ++c) {
        const auto ijk = g.cell_of_index(c);
        velocity[c] = 0.001 * (ijk[2] - 23.5);
        velocity[g.cells() + c] = 1e-4 * std::sin(0.1 * ijk[0]);
        velocity[2 * g.cells() + c] = 0.0;
    }
    std::vector<double> force(3 * g.cells(), 0.0);
    std::vector<double> U(3 * nodes);
    std::vector<NodeStencil> stencils;
    std::vector<NodeStencil> previous;
    compute_stencils(g, faces, DeltaKernel::cosine, X, previous);

    const int max_threads = std::min(2, omp_get_max_threads());
    double goal_figure = 0.0;
    std::printf("\n%-7s %10s %10s %10s %12s %12s %14s\n", "threads", "stencils", "clear", "spread",
                "interpolate", "spread+interp", "whole IB step");
    for (int t = 1; t <= max_threads; ++t) {
        std::vector<double> ts, tc, tsp, ti, total;
        for (int rep = 0; rep < 3000; ++rep) {
            const double t0 = now();
            compute_stencils(g, faces, DeltaKernel::cosine, X, stencils, t);
            const double t1 = now();
            clear_stencil_region(g, previous, force, t);
            const double t2 = now();
            spread_forces(g, stencils, F, force, t);
            const double t3 = now();
            interpolate_velocity(g, stencils, velocity, U, t);
            const double t4 = now();
            std::swap(stencils, previous);
            if (rep >= 100) { // after warm-up
                ts.push_back(t1 - t0);
                tc.push_back(t2 - t1);
                tsp.push_back(t3 - t2);
                ti.push_back(t4 - t3);
                total.push_back(t4 - t0);
            }
        }
        std::vector<double> si(tsp.size());
        for (std::size_t i = 0; i < si.size(); ++i) {
            si[i] = tsp[i] + ti[i];
        }
        const double ms = 1e3;
        std::printf("%-7d %8.3f ms %8.3f ms %8.3f ms %10.3f ms %10.3f ms %12.3f ms\n", t, median(ts) * ms,
                    median(tc) * ms, median(tsp) * ms, median(ti) * ms, median(si) * ms, median(total) * ms);
        if (t == max_threads) {
            goal_figure = median(si) * ms;
        }
    }
    std::printf("(medians of 2900 repetitions)\n\n");
    std::printf("spread + interpolate at %d threads: %.3f ms   goal <= 0.5 ms: %s\n", max_threads,
                goal_figure, capsim::bench::goals().verdict(goal_figure <= 0.5));
    std::printf("load average at end: %s\n", load_average().c_str());
    return capsim::bench::goals().finish();
}
