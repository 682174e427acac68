// The fluid solver the fluid process calls: start, shear flow at rest, bad input, health, checkpoints.

#include "capsim/core/error.hpp"
#include "capsim/core/state_archive.hpp"
#include "capsim/fluid/immersed_boundary.hpp"
#include "capsim/fluid/lattice_boltzmann.hpp"
#include "capsim/fluid/shear_flow.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>

using namespace capsim::fluid;

namespace {

ShearFlowConfig small_config() {
    ShearFlowConfig c;
    c.nx = 8;
    c.ny = 6;
    c.nz = 12;
    c.tau = 0.9;
    c.shear_rate = 0.002;
    c.threads = 1; // tiny box: one thread (fork/join would dominate on a loaded machine)
    return c;
}

double cosine_first_moment(double a) {
    const double h = 0.5 * std::numbers::pi * a;
    return 0.25 * (4.0 * a - 2.0 + 2.0 * std::cos(h) - 2.0 * std::sin(h));
}

} // namespace

TEST_CASE("The solver starts from the linear shear and keeps it, and nodes move with it") {
    ShearFlowConfig c = small_config();
    c.kernel = GENERATE(DeltaKernel::cosine, DeltaKernel::peskin4);
    ShearFlowSolver solver(c);
    const auto& g = solver.block().geometry();
    const auto n = solver.block().cells();
    const auto check_profile = [&](double tol) {
        for (std::int64_t cell = 0; cell < n; ++cell) {
            const auto ijk = g.cell_of_index(cell);
            const double z = ijk[2] + 0.5;
            CHECK(std::abs(solver.velocity()[cell] - c.shear_rate * (z - c.nz / 2.0)) <= tol);
            CHECK(std::abs(solver.velocity()[n + cell]) <= tol);
            CHECK(std::abs(solver.velocity()[2 * n + cell]) <= tol);
        }
    };
    check_profile(1e-17); // the initial field is set exactly (1e-17: the rounding of k (z - nz/2))
    // Force-free nodes anywhere in the allowed region.
    const std::vector<double> X = {0.2, 0.1, 2.0, 4.3, 2.7, 6.1, 7.9, 5.99, 10.0, 3.0, 3.0, 3.9};
    const std::vector<double> F(X.size(), 0.0);
    std::vector<double> U(X.size());
    for (int s = 0; s < 200; ++s) {
        solver.advance(X, F, U);
    }
    CHECK(solver.step() == 200);
    // The linear profile is the steady state of the walls; the start contains its non-equilibrium part, so
    // it stays put to round-off (relative to the wall speed 0.012: 1e-10 is the Couette bar).
    check_profile(1e-10 * solver.wall_speed());
    for (std::size_t node = 0; node < X.size() / 3; ++node) {
        const double z = X[3 * node + 2];
        const double s = z - 0.5;
        const double shift = c.kernel == DeltaKernel::cosine ? -cosine_first_moment(s - std::floor(s)) : 0.0;
        CHECK(U[3 * node] == Approx(c.shear_rate * (z + shift - c.nz / 2.0)).margin(1e-12));
        CHECK(U[3 * node + 1] == Approx(0.0).margin(1e-12));
        CHECK(U[3 * node + 2] == Approx(0.0).margin(1e-12));
    }
    const FluidHealth h = solver.health();
    CHECK(h.total_mass == Approx(static_cast<double>(n)).epsilon(1e-12));
    CHECK(std::abs(h.relative_mass_drift) < 1e-13);
    // Fastest cells: the layers next to the walls, |u| = k (nz/2 - 1/2).
    CHECK(h.max_mach == Approx(c.shear_rate * (c.nz / 2.0 - 0.5) * std::sqrt(3.0)).epsilon(1e-9));
    CHECK((h.max_mach_cell[2] == 0 || h.max_mach_cell[2] == c.nz - 1));
    CHECK(h.max_mach_position[2] == h.max_mach_cell[2] + 0.5);
}

TEST_CASE("Bad solver input is refused with the quantity named") {
    ShearFlowConfig c = small_config();
    c.tau = 0.5;
    CHECK_THROWS_WITH(ShearFlowSolver(c), Catch::Contains("tau = 0.5 must be greater than 1/2"));
    c = small_config();
    c.ny = 3;
    CHECK_THROWS_WITH(ShearFlowSolver(c),
                      Catch::Contains("ny = 3 is too small for the 4-point delta kernel"));
    c = small_config();
    c.shear_rate = 0.2;
    CHECK_THROWS_WITH(ShearFlowSolver(c), Catch::Contains("wall speed |k| nz / 2 = 1.2"));
    ShearFlowSolver solver(small_config());
    std::vector<double> X = {4, 3, 6, 4, 3, 7};
    std::vector<double> F = {0, 0, 0, std::nan(""), 0, 0};
    std::vector<double> U(6);
    CHECK_THROWS_WITH(solver.advance(X, F, U), Catch::Contains("node 1 is (nan, 0, 0)"));
    X[5] = 11.0;
    F[3] = 0.0;
    CHECK_THROWS_WITH(solver.advance(X, F, U), Catch::Contains("node 1 at (4, 3, 11)") &&
                                                   Catch::Contains("1 spacings from the face z_high"));
    std::vector<double> U_short(3);
    CHECK_THROWS_WITH(solver.advance(X, F, U_short), Catch::Contains("all three must be 3 per node"));
}

TEST_CASE("A diverging step is reported with the cell, its position and values") {
    ShearFlowSolver solver(small_config());
    // A finite but absurd force: the velocity stays finite, its square overflows in the equilibrium.
    const std::vector<double> X = {4.5, 3.5, 6.5};
    const std::vector<double> F = {1e300, 0, 0};
    std::vector<double> U(3);
    CHECK_THROWS_WITH(solver.advance(X, F, U),
                      Catch::Contains("fluid diverged at step 1: cell (3, 2, 5) at (3.5, 2.5, 5.5)"));
}

TEST_CASE("Threads do not change the result") {
    ShearFlowConfig c = small_config();
    c.threads = 1;
    ShearFlowSolver a(c);
    c.threads = 2;
    ShearFlowSolver b(c);
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> f(-1e-4, 1e-4);
    std::vector<double> X = {3.1, 2.2, 5.3, 4.9, 3.3, 6.2, 1.2, 5.1, 7.7, 6.4, 0.3, 4.4};
    std::vector<double> F(X.size()), Ua(X.size()), Ub(X.size());
    for (int s = 0; s < 10; ++s) {
        for (double& v : F) {
            v = f(rng);
        }
        a.advance(X, F, Ua);
        b.advance(X, F, Ub);
        CHECK(Ua == Ub); // 1 and 2 threads: bitwise the same
        for (std::size_t i = 0; i < X.size(); i += 3) {
            X[i] += Ua[i]; // let the nodes drift a little
        }
    }
}

namespace {

/// Runs `original` for 2 * half steps with random forces on drifting nodes, saving it after `half` steps
/// into an archive that a fresh solver of `config` restores; the restored one then takes the same steps.
/// Checks that both answer the same velocities and health, bit for bit, at every step after the restore.
void check_restart(const ShearFlowConfig& config, std::vector<double> X, int half) {
    ShearFlowSolver original(config);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> f(-1e-3, 1e-3);
    std::vector<double> F(X.size()), U(X.size()), V(X.size());
    std::vector<std::vector<double>> forces;
    for (int s = 0; s < 2 * half; ++s) {
        forces.emplace_back(X.size());
        for (double& v : forces.back()) {
            v = f(rng);
        }
    }
    std::vector<double> Xr;
    capsim::MemoryStateArchive saved;
    std::unique_ptr<ShearFlowSolver> restored;
    for (int s = 0; s < 2 * half; ++s) {
        if (s == half) {
            original.serialize(saved);
            saved.rewind();
            restored = std::make_unique<ShearFlowSolver>(config);
            restored->serialize(saved);
            REQUIRE(restored->step() == half);
            Xr = X;
        }
        original.advance(X, forces[s], U);
        if (restored) {
            restored->advance(Xr, forces[s], V);
            REQUIRE(U == V);
            CHECK(original.health().max_mach == restored->health().max_mach);
            CHECK(original.health().relative_mass_drift == restored->health().relative_mass_drift);
            for (std::size_t i = 0; i < X.size(); ++i) {
                Xr[i] += V[i];
            }
        }
        for (std::size_t i = 0; i < X.size(); ++i) {
            X[i] += U[i];
        }
    }
    for (std::size_t b = 0; b < original.blocks().size(); ++b) {
        CHECK(original.blocks()[b]->copy_populations() == restored->blocks()[b]->copy_populations());
    }
}

} // namespace

TEST_CASE("A fluid restored from its saved state continues bit for bit, on one block and on two") {
    // Checkpoint and restart (docs/running.md): the state of serialize() is all the next steps read. Random
    // forces on four nodes that drift with the flow; the saved solver and a fresh one restored from its state
    // must give the same velocities and health to the last bit. On two grids the restore falls once after an
    // even and once after an odd fine step (the coarse block steps on every other one).
    SECTION("one block") {
        check_restart(small_config(), {3.1, 2.2, 5.3, 4.9, 3.3, 6.2, 1.2, 5.1, 7.7, 6.4, 0.3, 4.4}, 10);
    }
    ShearFlowConfig two = small_config();
    two.nx = two.ny = two.nz = 24;
    two.refinement = RefinementBox{{6, 6, 6}, {18, 18, 18}};
    const std::vector<double> inside = {11.1, 12.2, 11.3, 12.9, 11.3, 12.2, 11.2, 13.1, 12.7};
    SECTION("two grids, restored after an even fine step") {
        check_restart(two, inside, 10);
    }
    SECTION("two grids, restored after an odd fine step") {
        check_restart(two, inside, 11);
    }
    SECTION("two grids in single precision (the floats travel as doubles)") {
        two.precision = PopulationPrecision::single_precision;
        check_restart(two, inside, 11);
    }
}

TEST_CASE("A fluid that works ahead between requests answers as one that does not, outputs between") {
    // The fluid participant calls prepare_next_step() while it waits (the coarse step and the interface
    // pass of an even fine step, TwoLevelLattice::prepare_even_step). Its replies, its health and the
    // blocks it writes must be those of a fluid that does not, with outputs (complete_blocks) after even
    // and after odd fine steps, some of them after the work done ahead.
    ShearFlowConfig config = small_config();
    config.nx = config.ny = config.nz = 24;
    config.refinement = RefinementBox{{6, 6, 6}, {18, 18, 18}};
    ShearFlowSolver plain(config);
    ShearFlowSolver ahead(config);
    std::vector<double> X = {11.1, 12.2, 11.3, 12.9, 11.3, 12.2, 11.2, 13.1, 12.7};
    std::vector<double> U(X.size()), V(X.size());
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> f(-1e-4, 1e-4);
    for (int s = 0; s < 16; ++s) {
        std::vector<double> F(X.size());
        for (double& v : F) {
            v = f(rng);
        }
        ahead.prepare_next_step();
        if (s % 5 == 3 || s % 7 == 2) { // outputs after odd and after even fine steps
            plain.complete_blocks();
            ahead.complete_blocks();
            for (std::size_t b = 0; b < plain.blocks().size(); ++b) {
                INFO("step " << s << ", block " << b);
                CHECK(plain.blocks()[b]->copy_populations() == ahead.blocks()[b]->copy_populations());
            }
        }
        plain.advance(X, F, U);
        ahead.advance(X, F, V);
        INFO("step " << s);
        for (std::size_t b = 0; b < plain.blocks().size(); ++b) {
            INFO("block " << b);
            CHECK(plain.blocks()[b]->copy_populations() == ahead.blocks()[b]->copy_populations());
        }
        REQUIRE(U == V);
        CHECK(plain.health().max_mach == ahead.health().max_mach);
        CHECK(plain.health().relative_mass_drift == ahead.health().relative_mass_drift);
        for (std::size_t i = 0; i < X.size(); ++i) {
            X[i] += U[i];
        }
    }
}

TEST_CASE("A fluid state of another size is refused, naming the array") {
    ShearFlowSolver a(small_config());
    capsim::MemoryStateArchive saved;
    a.serialize(saved);
    saved.rewind();
    ShearFlowConfig other = small_config();
    other.nx = 10;
    ShearFlowSolver b(other);
    CHECK_THROWS_WITH(b.serialize(saved), Catch::Contains("block/populations") && Catch::Contains("needs"));
}

TEST_CASE("Sparse forcing gives the populations of the dense path to the last bit") {
    // Sparse forcing (docs/fluid.md): the rows the immersed boundary does not reach take the bare step. A
    // capsule-like set of 400 nodes on a sphere of radius 5 in a 24^3 box between moving walls, random forces
    // each step, 1000 steps: the dense path (every row reads the force and writes the velocity) and the
    // sparse one must agree bitwise in every population, and in the velocity of every forced row
    // (interpolation reads only those).
    const BlockGeometry g{{24, 24, 24}, {0.0, 0.0, 0.0}, 1.0};
    const BlockFaces faces = shear_faces({-0.01, 0, 0}, {0.01, 0, 0});
    const PopulationPrecision precision =
        GENERATE(PopulationPrecision::double_precision, PopulationPrecision::single_precision);
    INFO("precision " << population_precision_name(precision));
    Block dense(g, faces, 0.8, 2, precision), sparse(g, faces, 0.8, 2, precision);
    const auto rest = [](const std::array<double, 3>&) { return FlowState{}; };
    initialize_flow(dense, rest);
    initialize_flow(sparse, rest);
    const int nodes = 400;
    std::vector<double> X(3 * nodes), F(3 * nodes);
    for (int i = 0; i < nodes; ++i) {
        const double z = 1.0 - 2.0 * (i + 0.5) / nodes;
        const double r = std::sqrt(1.0 - z * z);
        const double phi = i * std::numbers::pi * (3.0 - std::sqrt(5.0));
        const double p[3] = {r * std::cos(phi), r * std::sin(phi), z};
        for (int a = 0; a < 3; ++a) {
            X[3 * i + a] = 12.3 + 5.0 * p[a];
        }
    }
    std::vector<NodeStencil> stencils;
    compute_stencils(g, faces, DeltaKernel::cosine, X, stencils, 1);
    std::vector<std::uint8_t> rows(static_cast<std::size_t>(g.extent[1]) * g.extent[2], 0);
    mark_stencil_rows(g, stencils, rows);
    const auto forced = std::count(rows.begin(), rows.end(), std::uint8_t{1});
    CHECK(forced > 0);
    CHECK(forced < static_cast<std::ptrdiff_t>(rows.size())); // some rows take the bare step
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> f(-1e-5, 1e-5);
    for (int step = 0; step < 1000; ++step) {
        for (double& v : F) {
            v = f(rng);
        }
        for (Block* b : {&dense, &sparse}) {
            std::fill(b->force().begin(), b->force().end(), 0.0);
            spread_forces(g, stencils, F, b->force(), 1);
        }
        collide_stream(dense, true);
        collide_stream(sparse, true, rows.data());
    }
    CHECK(dense.copy_populations() == sparse.copy_populations());
    std::int64_t mismatched = 0;
    for (std::int64_t c = 0; c < dense.cells(); ++c) {
        if (rows[static_cast<std::size_t>(c / g.extent[0])] != 0) {
            for (int a = 0; a < 3; ++a) {
                mismatched +=
                    dense.velocity()[a * dense.cells() + c] != sparse.velocity()[a * sparse.cells() + c];
            }
        }
    }
    CHECK(mismatched == 0);
}

TEST_CASE("allocated_bytes is what the solver's blocks allocate, on one grid and two, in both precisions") {
    // The coupler's memory check takes this figure (derived_parameters.cpp); it must be the allocation's own,
    // padding and huge-page rounding included, not an estimate of bytes per node.
    for (const auto precision :
         {PopulationPrecision::double_precision, PopulationPrecision::single_precision}) {
        for (const bool two_grids : {false, true}) {
            ShearFlowConfig config;
            config.nx = config.ny = config.nz = 40;
            config.tau = 1.0;
            config.shear_rate = 1e-4;
            config.precision = precision;
            if (two_grids) {
                config.refinement = RefinementBox{{12, 12, 12}, {28, 28, 28}};
            }
            const ShearFlowSolver solver(config);
            std::size_t allocated = 0;
            for (const Block* block : solver.blocks()) {
                allocated += block->allocated_bytes();
            }
            INFO("two grids " << two_grids << ", single precision "
                              << (precision == PopulationPrecision::single_precision));
            CHECK(allocated == allocated_bytes(config));
            CHECK(allocated >= static_cast<std::size_t>(2 * 19 * 40 * 40 * 40 / (two_grids ? 8 : 1)) * 4);
        }
    }
}
