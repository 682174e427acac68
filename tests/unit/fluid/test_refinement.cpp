// The two-level lattice (coarse block everywhere, fine block in the refinement box, Yu-Girimaji interface):
// the scaling between the levels, flows that cross the interface, and conservation.

#include "capsim/core/error.hpp"
#include "capsim/fluid/immersed_boundary.hpp"
#include "capsim/fluid/lattice.hpp"
#include "capsim/fluid/lattice_boltzmann.hpp"
#include "capsim/fluid/refinement.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>

using namespace capsim::fluid;

namespace {

/// A box of nx ny nz fine spacings with walls at z = 0 and z = nz moving at -+U, refined in `box`.
TwoLevelLattice sheared(std::array<int, 3> n, const RefinementBox& box, double tau_fine, double U,
                        int threads = 1) {
    const BlockGeometry coarse{{n[0] / 2, n[1] / 2, n[2] / 2}, {0.0, 0.0, 0.0}, 2.0};
    return TwoLevelLattice(coarse, shear_faces({-U, 0, 0}, {U, 0, 0}), tau_fine, box, threads);
}

/// Largest |u - (k (z - nz/2), 0, 0)| over a block.
double shear_deviation(const Block& block, double k, double middle) {
    const auto& g = block.geometry();
    const auto n = block.cells();
    double worst = 0.0;
    for (int kk = 0; kk < g.extent[2]; ++kk) {
        for (int j = 0; j < g.extent[1]; ++j) {
            for (int i = 0; i < g.extent[0]; ++i) {
                const auto x = g.node_position(i, j, kk);
                const auto c = g.cell_index(i, j, kk);
                worst = std::max({worst, std::abs(block.velocity()[c] - k * (x[2] - middle)),
                                  std::abs(block.velocity()[n + c]), std::abs(block.velocity()[2 * n + c])});
            }
        }
    }
    return worst;
}

} // namespace

TEST_CASE("Relaxation times and the non-equilibrium factor keep the viscosity across the levels") {
    for (double tau_c : {0.55, 0.75, 1.0, 1.3}) {
        const double tau_f = fine_tau(tau_c);
        CHECK(coarse_tau(tau_f) == Approx(tau_c).epsilon(1e-15));
        // nu in fine units: (tau_f - 1/2)/3 on the fine grid, (tau_c - 1/2)/3 * dx_c^2/dt_c = 2 (tau_c -
        // 1/2)/3.
        CHECK((tau_f - 0.5) / 3.0 == Approx(2.0 * (tau_c - 0.5) / 3.0).epsilon(1e-15));
        CHECK(coarse_to_fine_nonequilibrium(tau_c, tau_f) == Approx(tau_f / (2.0 * tau_c)).epsilon(1e-15));
    }
}

TEST_CASE("A uniform shear flow crosses the interface unchanged") {
    // The paper's layout scaled down: the refinement box 40 fine spacings (20 coarse cells) from either wall,
    // k = 1.04e-4 per fine step (the paper's case: 1.2e-4). The populations of a linear shear carry O(k^2)
    // parts that do not move the fluid; the bulk form of those parts scales between the levels by the same
    // factor tau_f / (2 tau_c) as the Chapman-Enskog part (docs/fluid.md), so the interface passes them
    // exactly, but next to a bounce-back wall they take another form that decays over a few coarse cells.
    // With the box 4 coarse cells from the walls the profile was off by 2e-7 (tau_f = 1) to 3e-6 (0.8) of U;
    // at 20 cells it is 1e-11 .. 1e-10 after 10^4 coarse steps, the 1e-10 of U.
    const double tau_f = GENERATE(1.0, 0.8);
    const std::array<int, 3> n{16, 16, 96};
    const RefinementBox box{{4, 4, 40}, {12, 12, 56}};
    const double U = 0.005;
    const double k = 2.0 * U / n[2];
    TwoLevelLattice lattice = sheared(n, box, tau_f, U);
    lattice.initialize([k, &n](const std::array<double, 3>& x) {
        FlowState s;
        s.velocity = {k * (x[2] - n[2] / 2.0), 0.0, 0.0};
        s.velocity_gradient[0][2] = k;
        return s;
    });
    for (int step = 0; step < 20000; ++step) { // 10^4 coarse steps
        lattice.advance(false);
    }
    INFO("tau_f = " << tau_f);
    lattice.complete();
    CHECK(shear_deviation(lattice.fine(), k, n[2] / 2.0) <= 1e-10 * U);
    CHECK(shear_deviation(lattice.coarse(), k, n[2] / 2.0) <= 1e-10 * U);
}

namespace {

/// Nodal forces at random points well inside the fine block (the kernel stays off the ghost layer), spread
/// into its force field, as a capsule's membrane would.
void spread_random_forces(TwoLevelLattice& lattice, int nodes, bool zero_sum, unsigned seed,
                          std::array<double, 3>& total) {
    std::mt19937 rng(seed);
    const RefinementBox& box = lattice.box();
    std::vector<double> X(3 * nodes), F(3 * nodes);
    total = {0.0, 0.0, 0.0};
    for (int n = 0; n < nodes; ++n) {
        for (int a = 0; a < 3; ++a) {
            std::uniform_real_distribution<double> at(box.lower[a] + 4.0, box.upper[a] - 4.0);
            X[3 * n + a] = at(rng);
            F[3 * n + a] = std::uniform_real_distribution<double>(-1e-4, 1e-4)(rng);
        }
    }
    for (int a = 0; a < 3 && zero_sum; ++a) {
        double sum = 0.0;
        for (int n = 0; n < nodes; ++n) {
            sum += F[3 * n + a];
        }
        for (int n = 0; n < nodes; ++n) {
            F[3 * n + a] -= sum / nodes;
        }
    }
    for (int n = 0; n < nodes; ++n) {
        for (int a = 0; a < 3; ++a) {
            total[a] += F[3 * n + a];
        }
    }
    std::vector<NodeStencil> stencils;
    const Block& fine = lattice.fine();
    compute_stencils(fine.geometry(), fine.faces(), DeltaKernel::cosine, X, stencils, 1);
    spread_forces(fine.geometry(), stencils, F, lattice.fine().force(), 1);
}

TwoLevelLattice periodic_lattice(double tau_f) {
    const BlockGeometry coarse{{16, 16, 16}, {0.0, 0.0, 0.0}, 2.0};
    TwoLevelLattice lattice(coarse, periodic_faces(), tau_f, RefinementBox{{8, 8, 8}, {24, 24, 24}}, 1);
    lattice.initialize([](const std::array<double, 3>&) { return FlowState{}; });
    return lattice;
}

} // namespace

TEST_CASE("Mass and momentum of the two levels under a capsule's forcing") {
    // The interface of Dupuis & Chopard and Yu & Girimaji interpolates the coarse state onto the fine ghost
    // layer; it does not balance the fluxes through the interface, so mass and momentum are conserved to the
    // interpolation error, not to round-off (docs/fluid.md, "Two grids: what is not conserved"). These
    // bounds are the measured leak with margin, so that a change that makes it worse fails.
    const double tau_f = GENERATE(1.0, 0.8);
    INFO("tau_f = " << tau_f);
    SECTION("momentum grows by the spread force") {
        TwoLevelLattice lattice = periodic_lattice(tau_f);
        std::array<double, 3> total{};
        spread_random_forces(lattice, 40, false, 7, total);
        const auto start = lattice.totals();
        const int steps = 200;
        for (int step = 1; step <= steps; ++step) {
            lattice.advance(true);
        }
        const auto now = lattice.totals();
        // Measured: 2.0 .. 2.6 % of the impulse once the flow has reached the interface.
        for (int a = 0; a < 3; ++a) {
            CHECK(std::abs(now.momentum[a] - start.momentum[a] - steps * total[a]) <=
                  0.05 * std::abs(steps * total[a]));
        }
        CHECK(std::abs(now.mass - start.mass) <= 1e-7 * start.mass); // measured 4e-8
    }
    SECTION("mass over 10^4 coarse steps of a steady force dipole") {
        TwoLevelLattice lattice = periodic_lattice(tau_f);
        std::array<double, 3> total{};
        spread_random_forces(lattice, 40, true, 11, total);
        const auto start = lattice.totals();
        for (int step = 1; step <= 20000; ++step) {
            lattice.advance(true);
        }
        // Measured: 2.3e-6 (tau_f = 1), 5.0e-7 (tau_f = 0.8), growing linearly in time.
        CHECK(std::abs(lattice.totals().mass - start.mass) <= 5e-6 * start.mass);
    }
}

TEST_CASE("Body-force Poiseuille flow across the interface") {
    // Walls at rest at z = 0 and 48, a uniform body force, the refinement box across the middle. The
    // relative L2 error of the steady profile against g z (H - z) / (2 nu), along a column that crosses the
    // interface twice, is set against those of a single fine and a single coarse grid.
    const double tau_f = 1.0;
    const std::array<int, 3> n{16, 16, 48};
    const double g = 1e-6; // fine units; the coarse block takes 2 g (force density scales as dx / dt^2)
    const double nu = (tau_f - 0.5) / 3.0;
    const auto exact = [&](double z) { return g / (2.0 * nu) * z * (n[2] - z); };
    const auto fill = [](Block& b, double gx) {
        auto f = b.force();
        std::fill(f.begin(), f.end(), 0.0);
        std::fill(f.begin(), f.begin() + b.cells(), gx);
    };
    TwoLevelLattice lattice = sheared(n, RefinementBox{{4, 4, 16}, {12, 12, 32}}, tau_f, 0.0);
    lattice.initialize([](const std::array<double, 3>&) { return FlowState{}; });
    fill(lattice.fine(), g);
    fill(lattice.coarse(), 2.0 * g);
    Block fine_only({n, {0.0, 0.0, 0.0}, 1.0}, shear_faces({0, 0, 0}, {0, 0, 0}), tau_f, 1);
    Block coarse_only({{n[0] / 2, n[1] / 2, n[2] / 2}, {0.0, 0.0, 0.0}, 2.0},
                      shear_faces({0, 0, 0}, {0, 0, 0}), coarse_tau(tau_f), 1);
    for (Block* b : {&fine_only, &coarse_only}) {
        initialize_flow(*b, [](const std::array<double, 3>&) { return FlowState{}; });
    }
    fill(fine_only, g);
    fill(coarse_only, 2.0 * g);
    const int steps = 40000; // 2.9 viscous times H^2 / nu: the slowest mode has decayed to 1e-12
    for (int s = 0; s < steps; ++s) {
        lattice.advance(true, true);
        collide_stream(fine_only, true);
        if (s % 2 == 0) {
            collide_stream(coarse_only, true);
        }
    }
    const auto column_error = [&](const std::vector<std::pair<double, double>>& zu) {
        double err2 = 0.0, norm = 0.0;
        for (const auto& [z, u] : zu) {
            err2 += (u - exact(z)) * (u - exact(z));
            norm += exact(z) * exact(z);
        }
        return std::sqrt(err2 / norm);
    };
    const auto column = [](const Block& b, int i, int j, int k0, int k1) {
        std::vector<std::pair<double, double>> zu;
        for (int k = k0; k < k1; ++k) {
            zu.emplace_back(b.geometry().node_position(i, j, k)[2],
                            b.velocity()[b.geometry().cell_index(i, j, k)]);
        }
        return zu;
    };
    // Two levels: coarse nodes below and above the box, the fine block's owned nodes inside it.
    auto two = column(lattice.coarse(), 4, 4, 0, 8);
    const auto inside = column(lattice.fine(), 3, 3, 1, lattice.fine().geometry().extent[2] - 1);
    two.insert(two.end(), inside.begin(), inside.end());
    const auto above = column(lattice.coarse(), 4, 4, 16, 24);
    two.insert(two.end(), above.begin(), above.end());
    const double e_two = column_error(two);
    const double e_fine = column_error(column(fine_only, 0, 0, 0, n[2]));
    const double e_coarse = column_error(column(coarse_only, 0, 0, 0, n[2] / 2));
    // Measured: two levels 2.05e-3, single coarse grid 1.58e-3, single fine grid 2.0e-4. Outside the box the
    // coarse grid sets the accuracy; the interface may add at most half of the coarse grid's own error.
    INFO("two levels " << e_two << ", fine grid " << e_fine << ", coarse grid " << e_coarse);
    CHECK(e_two <= 1.5 * e_coarse);
    CHECK(e_fine < e_coarse);
}
