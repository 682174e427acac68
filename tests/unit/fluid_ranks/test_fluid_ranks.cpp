// The fluid on several ranks against the one-process solver (docs/architecture.md, "The fluid on several
// ranks"), run by mpirun on 1 to 4 ranks (tests/unit/fluid_ranks/CMakeLists.txt). Rank 0 runs the Catch2
// cases; the other ranks serve each team the cases build. Every comparison is exact (==): the scheme is
// built to give one process's node velocities and fields to the bit, so any difference is a bug at a rank
// border (a missed halo row, a stencil cell mapped to the wrong rank, a sum in another order), the kind of
// bug distributed immersed-boundary codes have shipped.
#define CATCH_CONFIG_RUNNER
#include "rank_test_support.hpp"

#include "capsim/core/state_archive.hpp"
#include "capsim/fluid/shear_flow.hpp"
#include "capsim/fluid_ranks/rank_team.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <mpi.h>
#include <numbers>
#include <vector>

namespace cf = capsim::fluid;
namespace cr = capsim::fluid::ranks;
using rank_tests::box;
using rank_tests::make_team;
using rank_tests::world_size;

namespace {

/// Nodes on two spheres: one across the middle of the box (the borders of a 2 x 2 split in y and z, and of
/// 3 ranks' near it), one across the periodic faces of y (wrapped into [0, ny), as the coupler sends them).
struct Capsules {
    std::vector<double> reference; // unwrapped rest positions
    std::vector<double> X, F;

    Capsules(const cf::ShearFlowConfig& c, double radius) {
        const std::array<std::array<double, 3>, 2> centres = {
            {{c.nx / 2.0 + 0.3, c.ny / 2.0 + 0.2, c.nz / 2.0 - 0.1}, {c.nx / 3.0, 0.4, c.nz / 2.0 + 0.7}}};
        const int rings = 10;
        for (const auto& centre : centres) {
            for (int i = 0; i <= rings; ++i) {
                const double theta = std::numbers::pi * i / rings;
                const int around = i == 0 || i == rings ? 1 : 2 * rings;
                for (int m = 0; m < around; ++m) {
                    const double phi = 2.0 * std::numbers::pi * m / around;
                    reference.insert(reference.end(), {centre[0] + radius * std::sin(theta) * std::cos(phi),
                                                       centre[1] + radius * std::sin(theta) * std::sin(phi),
                                                       centre[2] + radius * std::cos(theta)});
                }
            }
        }
        X = reference;
        F.assign(X.size(), 0.0);
        wrap(c);
    }

    void wrap(const cf::ShearFlowConfig& c) {
        for (std::size_t v = 0; v < X.size(); v += 3) {
            X[v] -= c.nx * std::floor(X[v] / c.nx);
            X[v + 1] -= c.ny * std::floor(X[v + 1] / c.ny);
        }
    }

    /// Moves the nodes with the velocities and sets springs back to the rest shape as the forces, then
    /// wraps x and y into the box.
    void move(const std::vector<double>& U, const cf::ShearFlowConfig& c) {
        for (std::size_t v = 0; v < X.size(); ++v) {
            reference[v] += v % 3 == 0 ? 0.5 * c.shear_rate * (reference[v + 2] - c.nz / 2.0) : 0.0;
            X[v] += U[v];
        }
        wrap(c);
        // The spring back to the rest shape, with the rest position's image nearest the node.
        for (std::size_t v = 0; v < X.size(); ++v) {
            const double period = v % 3 == 0 ? c.nx : (v % 3 == 1 ? c.ny : 0.0);
            double d = X[v] - reference[v];
            d -= period > 0.0 ? period * std::round(d / period) : 0.0;
            F[v] = -0.01 * d;
        }
    }
};

/// Steps the one-process solver and a team together with the same nodes; counts the steps whose node
/// velocities differ in any bit.
std::int64_t differing_steps(const cf::ShearFlowConfig& c, cr::RankTeam& team, int steps, Capsules& nodes,
                             cf::ShearFlowSolver& one) {
    std::vector<double> U_one(nodes.X.size()), U_team(nodes.X.size());
    std::int64_t differing = 0;
    for (int s = 0; s < steps; ++s) {
        one.advance(nodes.X, nodes.F, U_one);
        team.advance(nodes.X, nodes.F, U_team);
        differing += U_one != U_team ? 1 : 0;
        nodes.move(U_one, c);
    }
    return differing;
}

} // namespace

TEST_CASE("R ranks give one process's node velocities bit for bit over 1000 steps", "[ranks]") {
    const cf::ShearFlowConfig c = box(24, 24, 24);
    Capsules nodes(c, 4.0);
    cf::ShearFlowSolver one(c);
    auto team = make_team(c);
    INFO("ranks " << world_size() << ", grid " << cf::describe(team->grid()));
    CHECK(differing_steps(c, *team, 1000, nodes, one) == 0);
    // The mass too: rank 0 sums every rank's row masses in the one-process step's order.
    CHECK(team->health().total_mass == one.health().total_mass);
    CHECK(team->health().relative_mass_drift == one.health().relative_mass_drift);
    CHECK(team->health().max_mach == one.health().max_mach);
    CHECK(team->health().max_mach_cell == one.health().max_mach_cell);
}

TEST_CASE("every rank grid of the ranks gives the same node velocities, single precision too", "[ranks]") {
    const int size = world_size();
    for (int pz = 1; pz <= size; ++pz) {
        if (size % pz != 0) {
            continue;
        }
        for (auto precision :
             {cf::PopulationPrecision::double_precision, cf::PopulationPrecision::single_precision}) {
            cf::ShearFlowConfig c = box(16, 20, 28);
            c.precision = precision;
            c.kernel = pz % 2 == 0 ? cf::DeltaKernel::peskin4 : cf::DeltaKernel::cosine;
            Capsules nodes(c, 3.0);
            cf::ShearFlowSolver one(c);
            const cf::RankGrid grid{{1, size / pz, pz}};
            auto team = make_team(c, grid);
            INFO("grid " << cf::describe(grid) << ", " << cf::population_precision_name(precision));
            CHECK(differing_steps(c, *team, 150, nodes, one) == 0);
        }
    }
}

TEST_CASE("Couette flow across rank borders: the whole field equals one process's", "[ranks]") {
    // No nodes: the walls drive the flow from the linear profile's start; the fields the ranks gather
    // (populations, velocity completed everywhere, force) are one process's to the bit.
    cf::ShearFlowConfig c = box(8, 16, 32);
    c.shear_rate = 0.004;
    cf::ShearFlowSolver one(c);
    auto team = make_team(c);
    std::vector<double> none;
    for (int s = 0; s < 300; ++s) {
        one.advance(none, none, none);
        team->advance(none, none, none);
    }
    one.complete_blocks();
    const cr::LatticeFields fields = team->gather_fields();
    CHECK(fields.density == one.density());
    CHECK(std::equal(fields.velocity.begin(), fields.velocity.end(), one.velocity().begin(),
                     one.velocity().end()));
    // And it is Couette flow: u_x linear in z through the walls' speeds (BGK with halfway bounce-back is
    // exact for it to round-off once steady; 300 steps at nu = 0.1 on nz = 32 leave a transient below 1e-3
    // of the wall speed).
    const double wall = c.shear_rate * c.nz / 2.0;
    double worst = 0.0;
    for (int k = 0; k < c.nz; ++k) {
        const double exact = c.shear_rate * (k + 0.5 - c.nz / 2.0);
        worst = std::max(worst, std::abs(fields.velocity[static_cast<std::size_t>(k * c.nx * c.ny)] - exact));
    }
    CHECK(worst < 1e-3 * wall);
}

TEST_CASE("a checkpoint of R ranks restarts bit for bit on R ranks and on one process", "[ranks]") {
    const cf::ShearFlowConfig c = box(16, 24, 24);
    Capsules nodes(c, 3.5);
    cf::ShearFlowSolver one(c);
    auto team = make_team(c);
    CHECK(differing_steps(c, *team, 40, nodes, one) == 0);
    capsim::MemoryStateArchive saved;
    team->serialize(saved);
    capsim::MemoryStateArchive saved_again = saved;
    saved.rewind();
    saved_again.rewind();
    Capsules later = nodes;
    cf::ShearFlowSolver uninterrupted = std::move(one);
    std::vector<double> U_ref(nodes.X.size()), U(nodes.X.size()), U_one(nodes.X.size());
    std::vector<std::vector<double>> reference;
    for (int s = 0; s < 30; ++s) {
        uninterrupted.advance(later.X, later.F, U_ref);
        reference.push_back(U_ref);
        later.move(U_ref, c);
    }
    team.reset();
    auto restarted = make_team(c);
    restarted->serialize(saved);
    cf::ShearFlowSolver one_process(c);
    one_process.serialize(saved_again);
    CHECK(restarted->step() == 40);
    CHECK(one_process.step() == 40);
    int differing = 0;
    for (int s = 0; s < 30; ++s) {
        restarted->advance(nodes.X, nodes.F, U);
        one_process.advance(nodes.X, nodes.F, U_one);
        differing +=
            (U != reference[static_cast<std::size_t>(s)]) + (U_one != reference[static_cast<std::size_t>(s)]);
        nodes.move(reference[static_cast<std::size_t>(s)], c);
    }
    CHECK(differing == 0);
}

TEST_CASE("a lattice too small for the ranks is refused with the grid and the box", "[ranks]") {
    if (world_size() < 2) {
        return;
    }
    CHECK_THROWS_WITH(cf::validate_rank_grid(cf::RankGrid{{world_size(), 1, 1}}, world_size(), {32, 32, 32}),
                      Catch::Contains("splits x"));
    CHECK_THROWS_WITH(cf::choose_rank_grid(world_size(), {8, 7, 7}), Catch::Contains("cannot be split"));
}

int main(int argc, char** argv) {
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    int status = 0;
    if (rank == 0) {
        status = Catch::Session().run(argc, argv);
        cr::release_other_ranks(MPI_COMM_WORLD);
    } else {
        cr::serve_other_rank(MPI_COMM_WORLD);
    }
    MPI_Finalize();
    return status;
}
