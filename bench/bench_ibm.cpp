// Immersed-boundary cost per coupling step (eqs. 5-7; docs/performance.md): stencils, clearing last step's
// cells, spreading, the forced rows and interpolation for 4098 nodes on a sphere of radius 12 (the paper's
// capsule, a = 12 fine spacings, octahedral mesh of 4098 nodes) at the centre of the paper's 48^3 fine block.
//   - parts: each operation called alone, at 1 and 2 threads (the threads spin between the calls);
//   - step: the calls of ShearFlowSolver::advance, at 2 threads, in this process (libgomp's default:
//     threads spin a while after a region) and in one whose threads sleep at once (PASSIVE, the launcher's
//     policy for the three processes: each parallel region then wakes a sleeping thread).
// Goals: interpolation + spreading <= 0.5 ms at 2 threads (parts); the whole immersed-boundary step <= 0.30
// ms at 2 threads with the threads PASSIVE.

#include "bench_util.hpp"

#include "capsim/fluid/block.hpp"
#include "capsim/fluid/immersed_boundary.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <omp.h>
#include <string>
#include <string_view>
#include <vector>

using namespace capsim::fluid;

using capsim::bench::load_average;
using capsim::bench::median;
using capsim::bench::now;

namespace {

constexpr int nodes = 4098;
constexpr int repetitions = 3000;
constexpr int warm_up = 100;
constexpr double ms = 1e3;

/// The capsule and the fields of one benchmark: quasi-uniform points on the sphere (Fibonacci lattice: the
/// same count and spacing as the mesh nodes, which is all the cost depends on), radial forces like a
/// membrane under tension, and a shear-like velocity in the block.
struct Setup {
    BlockGeometry g{{48, 48, 48}, {0, 0, 0}, 1.0};
    BlockFaces faces = shear_faces({-0.01, 0, 0}, {0.01, 0, 0});
    std::vector<double> X, F, velocity, U;

    Setup()
        : X(3 * nodes)
        , F(3 * nodes)
        , velocity(3 * g.cells())
        , U(3 * nodes) {
        const double radius = 12.0;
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
        for (std::int64_t c = 0; c < g.cells(); ++c) {
            const auto ijk = g.cell_of_index(c);
            velocity[c] = 0.001 * (ijk[2] - 23.5);
            velocity[g.cells() + c] = 1e-4 * std::sin(0.1 * ijk[0]);
            velocity[2 * g.cells() + c] = 0.0;
        }
    }
};

/// Each operation alone at `threads`: medians in ms of stencils, clear, spread, interpolate, spread +
/// interpolate and their sum.
std::array<double, 6> parts(Setup& s, int threads) {
    std::vector<double> force(3 * s.g.cells(), 0.0);
    std::vector<NodeStencil> stencils;
    std::vector<NodeStencil> previous;
    compute_stencils(s.g, s.faces, DeltaKernel::cosine, s.X, previous);
    std::array<std::vector<double>, 6> times;
    for (int rep = 0; rep < repetitions; ++rep) {
        const double t0 = now();
        compute_stencils(s.g, s.faces, DeltaKernel::cosine, s.X, stencils, threads);
        const double t1 = now();
        clear_stencil_region(s.g, previous, force, threads);
        const double t2 = now();
        spread_forces(s.g, stencils, s.F, force, threads);
        const double t3 = now();
        interpolate_velocity(s.g, stencils, s.velocity, s.U, threads);
        const double t4 = now();
        std::swap(stencils, previous);
        if (rep >= warm_up) {
            const double each[6] = {t1 - t0, t2 - t1, t3 - t2, t4 - t3, t4 - t2, t4 - t0};
            for (int i = 0; i < 6; ++i) {
                times[i].push_back(each[i]);
            }
        }
    }
    std::array<double, 6> result{};
    for (int i = 0; i < 6; ++i) {
        result[i] = median(times[i]) * ms;
    }
    return result;
}

/// The immersed-boundary lines of ShearFlowSolver::advance at `threads`: medians in ms of the part before
/// the lattice step (stencils, clearing, spreading, forced rows), of the interpolation after it, and of the
/// two together.
std::array<double, 3> step(Setup& s, int threads) {
    Block block(s.g, s.faces, 1.0, threads);
    std::copy(s.velocity.begin(), s.velocity.end(), block.velocity().begin());
    const FaceFills fills = default_fills(s.faces);
    std::vector<NodeStencil> stencils;
    std::vector<NodeStencil> previous;
    std::vector<std::uint8_t> rows;
    bool clear_whole = true;
    std::array<std::vector<double>, 3> times;
    for (int rep = 0; rep < repetitions; ++rep) {
        const double t0 = now();
        place_and_spread_step(block, fills, DeltaKernel::cosine, s.X, s.F, previous, stencils, clear_whole,
                              rows, threads);
        const double t1 = now();
        interpolate_velocity(s.g, stencils, block.velocity(), s.U, threads);
        const double t2 = now();
        clear_whole = false;
        std::swap(stencils, previous);
        if (rep >= warm_up) {
            times[0].push_back(t1 - t0);
            times[1].push_back(t2 - t1);
            times[2].push_back(t2 - t0);
        }
    }
    return {median(times[0]) * ms, median(times[1]) * ms, median(times[2]) * ms};
}

/// step() in a process of its own whose OpenMP threads are PASSIVE (libgomp reads the policy when a
/// process starts): this program run with --step THREADS. Zeros when that failed.
std::array<double, 3> passive_step(int threads) {
    const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
    const std::string command = "OMP_WAIT_POLICY=PASSIVE '" + self + "' --step " + std::to_string(threads);
    std::array<double, 3> result{};
    if (FILE* pipe = popen(command.c_str(), "r")) {
        if (std::fscanf(pipe, "%lf %lf %lf", &result[0], &result[1], &result[2]) != 3) {
            result = {};
        }
        pclose(pipe);
    }
    return result;
}

} // namespace

int main(int argc, char** argv) {
    capsim::bench::goals().take_flag(argc, argv);
    Setup setup;
    if (argc == 3 && std::string_view(argv[1]) == "--step") {
        const std::array<double, 3> t = step(setup, std::stoi(argv[2]));
        std::printf("%.6f %.6f %.6f\n", t[0], t[1], t[2]);
        return 0;
    }
    std::printf("bench_ibm: immersed boundary on the fine block, 4098 nodes, sphere of radius 12 in 48^3\n");
    std::printf("load average at start: %s (other work on the machine lowers every figure)\n",
                load_average().c_str());
    const int max_threads = std::min(2, omp_get_max_threads());
    std::printf("\nEach part alone (medians of %d repetitions):\n", repetitions - warm_up);
    std::printf("%-7s %10s %10s %10s %12s %12s %14s\n", "threads", "stencils", "clear", "spread",
                "interpolate", "spread+interp", "sum of parts");
    double goal_parts = 0.0;
    for (int t = 1; t <= max_threads; ++t) {
        const std::array<double, 6> p = parts(setup, t);
        std::printf("%-7d %8.3f ms %8.3f ms %8.3f ms %10.3f ms %10.3f ms %12.3f ms\n", t, p[0], p[1], p[2],
                    p[3], p[4], p[5]);
        goal_parts = p[4];
    }
    std::printf("\nThe step as ShearFlowSolver::advance does it, %d threads (medians of %d steps):\n",
                max_threads, repetitions - warm_up);
    std::printf("%-34s %16s %12s %12s\n", "", "before lattice", "interpolate", "whole IB");
    const std::array<double, 3> inside = step(setup, max_threads);
    std::printf("%-34s %13.3f ms %9.3f ms %9.3f ms\n", "in this process (threads spin)", inside[0], inside[1],
                inside[2]);
    const std::array<double, 3> passive = passive_step(max_threads);
    std::printf("%-34s %13.3f ms %9.3f ms %9.3f ms\n", "a process of PASSIVE threads", passive[0], passive[1],
                passive[2]);
    std::printf("\nspread + interpolate at %d threads: %.3f ms   goal <= 0.5 ms: %s\n", max_threads,
                goal_parts, capsim::bench::goals().verdict(goal_parts <= 0.5));
    std::printf("whole immersed-boundary step at %d threads, PASSIVE: %.3f ms (%.3f ms spinning)   goal <= "
                "0.30 ms: %s\n",
                max_threads, passive[2], inside[2],
                capsim::bench::goals().verdict(passive[2] > 0.0 && passive[2] <= 0.30));
    std::printf("load average at end: %s\n", load_average().c_str());
    return capsim::bench::goals().finish();
}
