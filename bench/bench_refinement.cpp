// The two-level fluid at the paper's size (box 120^3 fine spacings, a = 12: coarse 60^3 nodes of spacing 2,
// fine block [36, 84]^3 with 47^3 nodes): the bare lattice steps, the same with the Yu-Girimaji interface,
// and the fluid participant's whole step with the immersed boundary (4098 nodes on the capsule's sphere).
// Printed per fine step (one coupling step: one fine step, half a coarse step) beside the goals of
// docs/performance.md, with the roofline ratio: MLUPS * bytes per update / the copy bandwidth measured in the
// same run. Bytes per update: 19 populations read and written and the velocity written (328), and the force
// read on the fine block when the immersed boundary spreads into it (352). The interface's own traffic is not
// counted: its time lowers the ratio, as it should.
// The bare lattice and the interface are measured once more in a process of their own whose threads sleep as
// soon as a region ends (OMP_WAIT_POLICY=PASSIVE, which the launcher sets for coupled runs and libgomp reads
// when a process starts): there every parallel region and every barrier wakes a sleeping thread. That
// interface per fine step is printed beside its goal, 0.15 ms at 2 threads, and as a share of the bare
// lattice.

#include "bench_util.hpp"
#include "copy_bandwidth.hpp"

#include "capsim/fluid/lattice_boltzmann.hpp"
#include "capsim/fluid/refinement.hpp"
#include "capsim/fluid/shear_flow.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <omp.h>
#include <random>
#include <string>
#include <vector>

using namespace capsim::fluid;

namespace {

constexpr int box = 120;
constexpr int steps = 200; // fine steps per measurement (even)
const RefinementBox refinement{{36, 36, 36}, {84, 84, 84}};
constexpr double k = 1.157e-4; // the paper's sphere cases: Re = 0.1, tau = 1, a = 12

ShearFlowConfig config(int threads) {
    ShearFlowConfig c;
    c.nx = c.ny = c.nz = box;
    c.tau = 1.0;
    c.shear_rate = k;
    c.threads = threads;
    c.refinement = refinement;
    return c;
}

/// Seconds per fine step of the bare lattice (coarse and fine steps without the interface, the median of
/// three rounds) and of the interface's passes (its timers, the median of three rounds of the whole step).
struct LatticeAndInterface {
    double bare = 0.0, with_interface = 0.0, lattice = 0.0, interface = 0.0;
};

LatticeAndInterface lattice_and_interface(TwoLevelLattice& lattice) {
    LatticeAndInterface m;
    std::vector<double> bare;
    for (int round = 0; round < 3; ++round) {
        const double t0 = capsim::bench::now();
        for (int s = 0; s < steps; s += 2) {
            collide_stream(lattice.coarse(), false);
            collide_stream(lattice.fine(), false);
            collide_stream(lattice.fine(), false);
        }
        bare.push_back((capsim::bench::now() - t0) / steps);
    }
    m.bare = capsim::bench::median(bare);
    // With the interface, three rounds as for the bare steps: the round of the median whole step gives the
    // split into the lattice's steps and the interface's passes (its timers).
    lattice.initialize([](const std::array<double, 3>&) { return FlowState{}; });
    std::vector<LatticeAndInterface> rounds;
    for (int round = 0; round < 3; ++round) {
        const InterfaceTimes before = lattice.times();
        const double t0 = capsim::bench::now();
        for (int s = 0; s < steps; ++s) {
            lattice.advance(false);
        }
        const InterfaceTimes& t = lattice.times();
        rounds.push_back({m.bare, (capsim::bench::now() - t0) / steps,
                          (t.coarse_step - before.coarse_step + t.fine_step - before.fine_step) / steps,
                          (t.interface - before.interface) / steps});
    }
    std::sort(rounds.begin(), rounds.end(), [](const LatticeAndInterface& a, const LatticeAndInterface& b) {
        return a.with_interface < b.with_interface;
    });
    return rounds[1];
}

TwoLevelLattice paper_lattice(int threads) {
    const BlockGeometry coarse{{60, 60, 60}, {0, 0, 0}, 2.0};
    TwoLevelLattice lattice(coarse, shear_faces({-k * 60, 0, 0}, {k * 60, 0, 0}), 1.0, refinement, threads);
    lattice.initialize([](const std::array<double, 3>&) { return FlowState{}; });
    return lattice;
}

/// lattice_and_interface at `threads` in a process of its own under OMP_WAIT_POLICY=PASSIVE: this program
/// run with --passive THREADS. All zero when that failed.
LatticeAndInterface passive(int threads) {
    const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
    const std::string command = "OMP_WAIT_POLICY=PASSIVE '" + self + "' --passive " + std::to_string(threads);
    LatticeAndInterface m;
    if (FILE* pipe = popen(command.c_str(), "r")) {
        if (std::fscanf(pipe, "%lf %lf %lf %lf", &m.bare, &m.with_interface, &m.lattice, &m.interface) != 4) {
            m = {};
        }
        pclose(pipe);
    }
    return m;
}

/// The PASSIVE process's line: the interface per fine step against its goal (at 2 threads, the coupled
/// runs' count) and against the bare lattice.
void print_passive(int threads) {
    const LatticeAndInterface m = passive(threads);
    if (m.bare <= 0.0) {
        std::printf("threads %d, PASSIVE: the measurement in a process of its own failed\n", threads);
        return;
    }
    std::printf("threads %d, PASSIVE (a process of its own): bare lattice %.3f ms, with interface %.3f ms: "
                "lattice %.3f ms + interface %.3f ms per fine step",
                threads, 1e3 * m.bare, 1e3 * m.with_interface, 1e3 * m.lattice, 1e3 * m.interface);
    if (threads == 2) {
        std::printf(" (goal <= 0.150 ms: %s)", capsim::bench::goals().verdict(m.interface <= 0.15e-3));
    }
    std::printf(", %.1f%% of the bare lattice\n", 100.0 * m.interface / m.bare);
}

} // namespace

// The measurements in the order they are printed, each a few lines: long because it is the list of them.
int main(int argc, char** argv) {
    capsim::bench::goals().take_flag(argc, argv);
    if (argc == 3 && std::string(argv[1]) == "--passive") {
        TwoLevelLattice lattice = paper_lattice(std::atoi(argv[2]));
        const LatticeAndInterface m = lattice_and_interface(lattice);
        std::printf("%.9f %.9f %.9f %.9f\n", m.bare, m.with_interface, m.lattice, m.interface);
        return 0;
    }
    // Optional arguments: the thread counts to measure (default 1 and 2), e.g. one count for a profile.
    std::vector<int> thread_counts;
    for (int i = 1; i < argc; ++i) {
        thread_counts.push_back(std::atoi(argv[i]));
        if (thread_counts.back() < 1) {
            std::fprintf(stderr,
                         "bench_refinement: '%s' is not a thread count (usage: bench_refinement "
                         "[THREADS...])\n",
                         argv[i]);
            return 2;
        }
    }
    if (thread_counts.empty()) {
        thread_counts = {1, 2};
    }
    std::printf("bench_refinement: two-level fluid at paper size, load average %s\n",
                capsim::bench::load_average().c_str());
    const double fine_cells = 47.0 * 47 * 47;
    const double coarse_cells = 60.0 * 60 * 60;
    const double updates = fine_cells + coarse_cells / 2.0; // node updates per fine step
    std::printf("node updates per fine step: %.0f fine + %.0f coarse / 2 = %.0f\n", fine_cells, coarse_cells,
                updates);
    constexpr double bare_bytes = 19 * 16 + 24;
    const double coupled_bytes = (fine_cells * (bare_bytes + 24) + coarse_cells / 2.0 * bare_bytes) / updates;
    for (int threads : thread_counts) {
        const double bandwidth = std::max(capsim::bench::copy_bandwidth(threads, false),
                                          capsim::bench::copy_bandwidth(threads, true));
        const auto roofline = [bandwidth](double seconds_per_step, double updates_per_step, double bytes) {
            return updates_per_step / seconds_per_step * bytes / (bandwidth * 1e9);
        };
        std::printf("threads %d: copy bandwidth %.1f GB/s\n", threads, bandwidth);
        const ShearFlowConfig c = config(threads);
        TwoLevelLattice lattice = paper_lattice(threads);
        // Reference: each block alone, and a plain 60^3 periodic block (what this machine's kernel does).
        const auto block_alone = [](const char* name, Block& block) {
            for (int r = 0; r < 3; ++r) {
                const double t = capsim::bench::now();
                for (int s = 0; s < 50; ++s) {
                    collide_stream(block, false);
                }
                std::printf("%s: %.1f MLUPS\n", name,
                            static_cast<double>(block.cells()) * 50 / (capsim::bench::now() - t) / 1e6);
            }
        };
        Block single({{60, 60, 60}, {0, 0, 0}, 1.0}, periodic_faces(), 1.0, threads);
        initialize_flow(single, [](const std::array<double, 3>&) { return FlowState{}; });
        block_alone("periodic 60^3", single);
        block_alone("coarse 60^3", lattice.coarse());
        block_alone("fine 47^3", lattice.fine());
        // Bare: the same lattice steps without the interface; then with it.
        const LatticeAndInterface m = lattice_and_interface(lattice);
        const double with_interface = m.with_interface;
        const double lbm = m.lattice;
        const double interface = m.interface;

        ShearFlowSolver solver(c);
        std::vector<double> X, F;
        capsim::bench::sphere_nodes(4098, box / 2.0, 12.0, X, F);
        std::vector<double> U(X.size(), 0.0);
        solver.advance(X, F, U);
        const double t1 = capsim::bench::now();
        for (int s = 0; s < steps; ++s) {
            solver.advance(X, F, U);
        }
        const double whole = (capsim::bench::now() - t1) / steps;
        const double b = m.bare;
        std::printf(
            "threads %d: bare lattice %.3f ms (%.1f MLUPS, roofline ratio %.2f); with interface %.3f ms "
            "(%.1f MLUPS, ratio %.2f): lattice %.3f ms + interface %.3f ms = %.1f%% of the lattice "
            "(goal <= 15%%: %s), the whole step %+.1f%% over the bare lattice; fluid participant's step with "
            "the "
            "immersed boundary %.3f ms (%.1f MLUPS, ratio %.2f)\n",
            threads, 1e3 * b, updates / b / 1e6, roofline(b, updates, bare_bytes), 1e3 * with_interface,
            updates / with_interface / 1e6, roofline(with_interface, updates, bare_bytes), 1e3 * lbm,
            1e3 * interface, 100.0 * interface / lbm, capsim::bench::goals().verdict(interface <= 0.15 * lbm),
            100.0 * (with_interface / b - 1.0), 1e3 * whole, updates / whole / 1e6,
            roofline(whole, updates, coupled_bytes));
        print_passive(threads);
    }
    std::printf("load average at the end %s\n", capsim::bench::load_average().c_str());
    return capsim::bench::goals().finish();
}
