// The in-place AA-pattern step (collide_stream_in_place) against the two-set pull step (collide_stream):
// the same collision on the same streamed values, so the two must agree to the last bit, at periodic faces,
// at moving walls (x and z, with their corners) and on one and two threads.

#include "capsim/core/error.hpp"
#include "capsim/fluid/block.hpp"
#include "capsim/fluid/lattice.hpp"
#include "capsim/fluid/lattice_boltzmann.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace capsim::fluid;
using d3q19::opposite;
using d3q19::Q;

namespace {

/// A block in a sheared, perturbed state with a random force: every population of every node differs.
void prepare(Block& block, std::mt19937& rng) {
    initialize_flow(block, [](const std::array<double, 3>& x) {
        FlowState s;
        s.velocity = {0.02 * std::sin(0.3 * x[2]), 0.01 * std::cos(0.2 * x[0]), 0.005 * std::sin(0.4 * x[1])};
        return s;
    });
    std::uniform_real_distribution<double> jitter(-0.01, 0.01);
    double* f = block.population_array<double>();
    const auto& g = block.geometry();
    for (int q = 0; q < Q; ++q) {
        for (std::int64_t r = 0; r < static_cast<std::int64_t>(g.extent[1]) * g.extent[2]; ++r) {
            for (int i = 0; i < g.extent[0]; ++i) {
                f[q * block.population_stride() + r * block.population_row() + i] *= 1.0 + jitter(rng);
            }
        }
    }
    std::uniform_real_distribution<double> force(-1e-3, 1e-3);
    for (double& value : block.force()) {
        value = force(rng);
    }
}

/// Value of velocity q at cell n (row-major index) of a set in the block's layout.
double& at(Block& block, double* set, int q, std::int64_t n) {
    const int nx = block.geometry().extent[0];
    return set[q * block.population_stride() + (n / nx) * block.population_row() + n % nx];
}

} // namespace

TEST_CASE("The in-place (AA) step gives the pull step's populations, velocities and sums to the last bit") {
    const bool walls = GENERATE(false, true);
    const int threads = GENERATE(1, 2);
    // nx = 70: a whole chunk of 64 nodes and a short one, rows padded to 72.
    const BlockGeometry g{{70, 6, 5}, {0, 0, 0}, 1.0};
    BlockFaces faces = periodic_faces();
    if (walls) { // moving walls in x and z: faces, edges and corners bounce back
        faces = shear_faces({-0.01, 0.02, 0.0}, {0.03, -0.01, 0.0});
        faces[static_cast<int>(FaceSide::x_low)] = {FaceKind::moving_wall, {0.0, 0.01, -0.02}};
        faces[static_cast<int>(FaceSide::x_high)] = {FaceKind::moving_wall, {0.0, -0.02, 0.01}};
    }
    CAPTURE(walls, threads);
    const double tau = 0.8;
    Block pull(g, faces, tau, threads);
    Block aa(g, faces, tau, threads);
    std::mt19937 rng(7);
    prepare(pull, rng);
    std::copy(pull.force().begin(), pull.force().end(), aa.force().begin());
    // The state after an even step: f*_q(x) in array opposite(q) at x.
    double* set = aa.population_array<double>();
    for (std::int64_t n = 0; n < g.cells(); ++n) {
        for (int q = 0; q < Q; ++q) {
            at(aa, set, opposite[q], n) = at(pull, pull.population_array<double>(), q, n);
        }
    }
    InPlaceArrays arrays;
    arrays.populations = set;
    arrays.population_stride = aa.population_stride();
    arrays.population_row = aa.population_row();
    arrays.force = aa.force().data();
    arrays.velocity = aa.velocity().data();
    KernelOptions options;
    options.threads = threads;
    for (int step = 1; step <= 6; ++step) {
        CAPTURE(step);
        const StepSummary expected = collide_stream(pull);
        const StepSummary got = collide_stream_in_place(
            g, faces, tau, arrays, step % 2 == 1 ? InPlaceStep::odd : InPlaceStep::even, options);
        CHECK(got.mass == expected.mass);
        CHECK(got.max_speed2 == expected.max_speed2);
        CHECK(got.max_speed_row == expected.max_speed_row);
        CHECK(got.nonfinite_row == -1);
        std::int64_t velocity_mismatches = 0;
        for (std::size_t v = 0; v < pull.velocity().size(); ++v) {
            velocity_mismatches += pull.velocity()[v] != aa.velocity()[v] ? 1 : 0;
        }
        CHECK(velocity_mismatches == 0);
        if (step % 2 == 0) { // after an even step the set holds f*_q(x) in array opposite(q) at x
            std::int64_t mismatches = 0;
            for (std::int64_t n = 0; n < g.cells(); ++n) {
                for (int q = 0; q < Q; ++q) {
                    mismatches +=
                        at(aa, set, opposite[q], n) != at(pull, pull.population_array<double>(), q, n);
                }
            }
            CHECK(mismatches == 0);
        }
    }
}

TEST_CASE("The in-place step refuses an interface face and names it") {
    const BlockGeometry g{{8, 4, 4}, {0, 0, 0}, 1.0};
    BlockFaces faces = periodic_faces();
    faces[static_cast<int>(FaceSide::y_low)].kind = FaceKind::interface;
    faces[static_cast<int>(FaceSide::y_high)].kind = FaceKind::interface;
    Block block(g, faces, 0.8, 1);
    InPlaceArrays arrays;
    arrays.populations = block.population_array<double>();
    arrays.population_stride = block.population_stride();
    arrays.population_row = block.population_row();
    CHECK_THROWS_WITH(collide_stream_in_place(g, faces, 0.8, arrays, InPlaceStep::even, KernelOptions{}),
                      Catch::Contains("face y_low is an interface"));
}
