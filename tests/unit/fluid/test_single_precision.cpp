// Single-precision populations (docs/fluid.md): storage shifted by the rest equilibrium, arithmetic in
// double. Against double precision on the flows of the double tests: Poiseuille (1e-5 of u_max), a slow
// Poiseuille flow that only the shift resolves, and the two-grid solver under a capsule's forcing.

#include "capsim/core/error.hpp"
#include "capsim/fluid/block.hpp"
#include "capsim/fluid/lattice.hpp"
#include "capsim/fluid/lattice_boltzmann.hpp"
#include "capsim/fluid/shear_flow.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

using namespace capsim::fluid;
using d3q19::Q;
using d3q19::w;

namespace {

/// Largest |a - b| over two velocity fields.
double max_difference(std::span<const double> a, std::span<const double> b) {
    double worst = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        worst = std::max(worst, std::abs(a[i] - b[i]));
    }
    return worst;
}

/// Body-force Poiseuille flow between resting walls at z = 0 and z = h, started from its exact profile and
/// run for `steps` steps, in the given precision.
Block poiseuille(PopulationPrecision precision, double tau, int h, double u_max, int steps) {
    const double nu = (tau - 0.5) / 3.0;
    const double g_x = 8.0 * nu * u_max / (h * h);
    Block block({{4, 4, h}, {0, 0, 0}, 1.0}, shear_faces({0, 0, 0}, {0, 0, 0}), tau, 1, precision);
    initialize_flow(block, [&](const std::array<double, 3>& x) {
        FlowState s;
        s.velocity = {g_x / (2.0 * nu) * x[2] * (h - x[2]), 0, 0};
        s.velocity_gradient[0][2] = g_x / (2.0 * nu) * (h - 2.0 * x[2]);
        return s;
    });
    auto force = block.force();
    std::fill(force.begin(), force.begin() + block.cells(), g_x);
    for (int s = 0; s < steps; ++s) {
        collide_stream(block);
    }
    return block;
}

} // namespace

TEST_CASE("Single-precision storage holds the deviation from w_i, and the block's layout says so") {
    const BlockGeometry g{{13, 4, 5}, {0, 0, 0}, 1.0};
    Block single(g, periodic_faces(), 0.8, 1, PopulationPrecision::single_precision);
    Block twice(g, periodic_faces(), 0.8, 1);
    CHECK(single.precision() == PopulationPrecision::single_precision);
    CHECK(single.population_row() == 16); // whole 64-byte lines of floats
    CHECK(twice.population_row() == 16);  // two lines of doubles
    CHECK_THROWS_WITH(single.population_array<double>(), Catch::Contains("single precision"));
    CHECK_THROWS_WITH(twice.population_array<float>(), Catch::Contains("double precision"));
    // A value w_q (1 + d) keeps d to float's relative precision, 2^-24 of w_q d (round to nearest); unshifted
    // storage would keep it only to 2^-24 of w_q, 1/d times worse. The rest state w_q is stored as an exact
    // 0.
    const PopulationsOut f = single.populations();
    for (const double d : {1e-2, -3e-5, 7e-8}) {
        for (int q = 0; q < Q; ++q) {
            f.set(q, 17, w[q] * (1.0 + d));
            const double deviation = single.populations().get(q, 17) - w[q];
            CHECK(std::abs(deviation - w[q] * d) <= std::ldexp(std::abs(w[q] * d), -24));
        }
    }
    for (int q = 0; q < Q; ++q) {
        f.set(q, 3, w[q]);
        CHECK(single.population_array<float>()[q * single.population_stride() + 3] == 0.0f);
        CHECK(single.populations().get(q, 3) == w[q]);
    }
    CHECK(capsim::fluid::population_precision_from_name("single") == PopulationPrecision::single_precision);
    CHECK_THROWS_WITH(population_precision_from_name("half"),
                      Catch::Contains("unknown population precision 'half'") &&
                          Catch::Contains("double, single"));
}

TEST_CASE("Poiseuille flow in single precision is the double one to 1e-5, slow flows included") {
    // The bar: the profile within 1e-5 relative of double. u_max = 1e-4 is where the shift matters:
    // there f_i - w_i is of order 3 w_i 1e-4, which a float resolves to 2^-24 of itself, while an unshifted
    // float would resolve f_i only to 2^-24 w_i, about 2e-4 of the deviation, 20 times the bar.
    const double tau = GENERATE(0.7, 1.2);
    const double u_max = GENERATE(1e-2, 1e-4);
    const int h = 16;
    const int steps = 6000; // about 1.5 viscous times h^2 / nu at tau = 0.7: the profile has settled
    const Block d = poiseuille(PopulationPrecision::double_precision, tau, h, u_max, steps);
    const Block s = poiseuille(PopulationPrecision::single_precision, tau, h, u_max, steps);
    const double worst = max_difference(d.velocity(), s.velocity());
    INFO("tau " << tau << ", u_max " << u_max << ": max |u_single - u_double| / u_max = " << worst / u_max);
    CHECK(worst <= 1e-5 * u_max);
    // The mass: every stored value rounds, so single precision conserves it only to the rounding of the
    // deviations: half an ulp of |f - w| (about 6e-11 at u = 1e-2) for each of 19 values per node and step,
    // unbiased, a random walk of some 1e-7 over 6000 steps of 256 nodes: 1e-8 of the mass is the bound
    // (measured 2.5e-9 at u_max = 1e-2), where double keeps it to round-off.
    const double mass_d = summarize(d).mass;
    const double mass_s = summarize(s).mass;
    CHECK(std::abs(mass_s - mass_d) <= 1e-8 * mass_d);
}

TEST_CASE("Two grids in single precision follow double under a capsule's forcing") {
    // The ShearFlowSolver on two grids (the interface, the immersed boundary, walls) with random nodal forces
    // on nodes that drift with the flow: the interpolated velocities of single precision stay within 1e-6 of
    // the wall speed of the double ones over 400 steps (the rounding of each step is 2^-24 of the deviations,
    // about 1e-10 of the wall speed, and the flow damps it rather than amplifying it).
    ShearFlowConfig c;
    c.nx = c.ny = c.nz = 24;
    c.tau = 0.9;
    c.shear_rate = 0.002;
    c.threads = 1;
    c.refinement = RefinementBox{{6, 6, 6}, {18, 18, 18}};
    ShearFlowSolver d(c);
    c.precision = PopulationPrecision::single_precision;
    ShearFlowSolver s(c);
    std::vector<double> X = {11.1, 12.2, 11.3, 12.9, 11.3, 12.2, 11.2, 13.1, 12.7};
    std::vector<double> Xs = X;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> f(-1e-3, 1e-3);
    std::vector<double> F(X.size()), Ud(X.size()), Us(X.size());
    double worst = 0.0;
    for (int step = 0; step < 400; ++step) {
        for (double& v : F) {
            v = f(rng);
        }
        d.advance(X, F, Ud);
        s.advance(Xs, F, Us);
        worst = std::max(worst, max_difference(Ud, Us));
        for (std::size_t i = 0; i < X.size(); ++i) {
            X[i] += Ud[i];
            Xs[i] += Us[i];
        }
    }
    INFO("max |U_single - U_double| / wall speed = " << worst / d.wall_speed());
    CHECK(worst <= 1e-6 * d.wall_speed());
    CHECK(worst > 0.0); // the two really differ: single precision is in use
    // The mass: the two-grid interface does not conserve it even in double (docs/fluid.md, "What is not
    // conserved": 1e-7 here after 400 steps); single precision adds the rounding of the stored deviations,
    // half an ulp of |f - w| (about 6e-11 here) for 19 values per node and step, unbiased: a random walk of
    // about 4e-11 of the mass over 400 steps of some 16,000 nodes. 1e-9 is the bound.
    INFO("mass drift: single " << s.health().relative_mass_drift << ", double "
                               << d.health().relative_mass_drift);
    CHECK(std::abs(s.health().relative_mass_drift - d.health().relative_mass_drift) <= 1e-9);
}
