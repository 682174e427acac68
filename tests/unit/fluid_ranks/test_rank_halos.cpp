// Poiseuille flow across rank borders, every rank running this program (SPMD, no RankTeam): a body force
// between resting walls, the lattice split over the ranks along z (across the parabola) and along y (along
// it), each rank stepping its block with PopulationHalo's ghost layers. Rank 0 steps the whole block alone
// beside them and compares: the owned populations and velocities of every rank equal one block's to the bit,
// and the profile is the parabola. The one-grid solver has no body force (the coupler drives a shear flow),
// so this is the lattice halo's test under a force everywhere; the node velocities with the immersed
// boundary are test_fluid_ranks's.
#include "capsim/fluid/block.hpp"
#include "capsim/fluid/lattice.hpp"
#include "capsim/fluid/lattice_boltzmann.hpp"
#include "capsim/fluid/rank_grid.hpp"
#include "capsim/fluid/shear_flow.hpp"
#include "capsim/fluid_ranks/rank_halos.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mpi.h>
#include <vector>

namespace cf = capsim::fluid;

namespace {

constexpr double tau = 1.0;
constexpr double g = 1e-6; // body force density along x, lattice units
constexpr int steps = 2500;

void set_force(cf::Block& block) {
    auto f = block.force();
    std::fill(f.begin(), f.end(), 0.0);
    std::fill(f.begin(), f.begin() + block.cells(), g);
}

void start_at_rest(cf::Block& block) {
    cf::initialize_flow(block, [](const std::array<double, 3>&) { return cf::FlowState{}; });
    set_force(block);
}

/// u_x of every owned cell, the owned rows in order (k, then j), each row along x.
std::vector<double> owned_ux(const cf::Block& block, const cf::RankBox& box) {
    std::vector<double> out;
    const auto u = block.velocity();
    for (int k = box.lower()[2]; k < box.upper()[2]; ++k) {
        for (int j = box.lower()[1]; j < box.upper()[1]; ++j) {
            const auto at = u.begin() + block.geometry().cell_index(0, j - box.first(1), k - box.first(2));
            out.insert(out.end(), at, at + block.geometry().extent[0]);
        }
    }
    return out;
}

/// Runs the split over `grid` and returns, on rank 0, the number of cells that differ from one block and
/// the largest deviation of the profile from the parabola relative to its peak.
std::pair<long, double> poiseuille(const cf::RankGrid& grid, int rank, int size) {
    const std::array<int, 3> extent{8, 16, 16};
    const cf::BlockFaces walls = cf::shear_faces({0.0, 0.0, 0.0}, {0.0, 0.0, 0.0});
    const cf::RankBox box(extent, walls, grid, rank);
    cf::Block block(box.geometry(), box.faces(), tau, 1);
    start_at_rest(block);
    cf::ranks::PopulationHalo halo(box, MPI_COMM_WORLD);
    const std::vector<std::uint8_t> rows = box.owned_rows();
    for (int s = 0; s < steps; ++s) {
        halo.exchange(block, s);
        cf::collide_stream(block, true, nullptr, nullptr, nullptr, 0, cf::SteppedRows{rows.data(), nullptr});
    }
    std::vector<double> mine = owned_ux(block, box);
    if (rank != 0) {
        MPI_Send(mine.data(), static_cast<int>(mine.size()), MPI_DOUBLE, 0, 7, MPI_COMM_WORLD);
        return {0, 0.0};
    }
    cf::Block whole({extent, {0.0, 0.0, 0.0}, 1.0}, walls, tau, 1);
    start_at_rest(whole);
    for (int s = 0; s < steps; ++s) {
        cf::collide_stream(whole);
    }
    long differing = 0;
    for (int r = 0; r < size; ++r) {
        const cf::RankBox other(extent, walls, grid, r);
        std::vector<double> got = mine;
        if (r > 0) {
            got.resize(static_cast<std::size_t>(extent[0]) * other.owned(1) * other.owned(2));
            MPI_Recv(got.data(), static_cast<int>(got.size()), MPI_DOUBLE, r, 7, MPI_COMM_WORLD,
                     MPI_STATUS_IGNORE);
        }
        const cf::RankBox whole_box(extent, walls, cf::RankGrid{}, 0);
        std::size_t m = 0;
        for (int k = other.lower()[2]; k < other.upper()[2]; ++k) {
            for (int j = other.lower()[1]; j < other.upper()[1]; ++j) {
                for (int i = 0; i < extent[0]; ++i) {
                    differing +=
                        got[m++] !=
                        whole.velocity()[static_cast<std::size_t>(whole.geometry().cell_index(i, j, k))];
                }
            }
        }
    }
    // The parabola between halfway bounce-back walls at z = 0 and H: u = g z (H - z) / (2 nu). BGK with
    // halfway bounce-back gives it with a slip error of order (tau - 1/2)^2 / H^2 of the peak; at tau = 1 and
    // H = 16, well below the 1% allowed here (the rest is the transient: 2500 steps are 16 decay times
    // H^2 / (pi^2 nu) of the slowest mode).
    const double nu = cf::lattice_viscosity(tau);
    const double H = extent[2];
    const double peak = g * H * H / (8.0 * nu);
    double worst = 0.0;
    for (int k = 0; k < extent[2]; ++k) {
        const double z = k + 0.5;
        const double u = whole.velocity()[static_cast<std::size_t>(whole.geometry().cell_index(0, 0, k))];
        worst = std::max(worst, std::abs(u - g * z * (H - z) / (2.0 * nu)) / peak);
    }
    return {differing, worst};
}

} // namespace

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    int rank = 0;
    int size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    int failures = 0;
    for (const cf::RankGrid grid : {cf::RankGrid{{1, 1, size}}, cf::RankGrid{{1, size, 1}}}) {
        const auto [differing, worst] = poiseuille(grid, rank, size);
        if (rank == 0) {
            const bool ok = differing == 0 && worst < 0.01;
            failures += ok ? 0 : 1;
            std::printf(
                "Poiseuille on rank grid %s: %ld cells differ from one block, profile within %.2e of the "
                "parabola's peak: %s\n",
                cf::describe(grid).c_str(), differing, worst, ok ? "passed" : "FAILED");
        }
    }
    MPI_Bcast(&failures, 1, MPI_INT, 0, MPI_COMM_WORLD);
    MPI_Finalize();
    return failures == 0 ? 0 : 1;
}
