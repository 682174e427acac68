// The volume budget against exact answers: fluxes of linear velocity fields through a closed mesh, and the
// restoring step of keep_volume.
#include "capsim/coupler/volume_budget.hpp"
#include "capsim/membrane/diagnostics.hpp"
#include "capsim/membrane/mesh.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <vector>

using capsim::coupler::VolumeBudget;
namespace membrane = capsim::membrane;

namespace {

/// A sphere of radius 8 about (40, 41, 39), squeezed into an ellipsoid so that nothing is symmetric by luck.
std::vector<double> capsule_nodes(const membrane::TriangleMesh& unit) {
    const std::array<double, 3> centre{40.0, 41.0, 39.0}, axes{9.0, 8.0, 6.5};
    std::vector<double> x(unit.nodes.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
        x[i] = centre[i % 3] + axes[i % 3] * unit.nodes[i];
    }
    return x;
}

/// u = A (x - c) for the row-major 3x3 matrix A.
std::vector<double> linear_field(std::span<const double> x, const std::array<double, 9>& A,
                                 const std::array<double, 3>& c) {
    std::vector<double> u(x.size());
    for (std::size_t n = 0; n < x.size() / 3; ++n) {
        for (int i = 0; i < 3; ++i) {
            double v = 0.0;
            for (int j = 0; j < 3; ++j) {
                v += A[3 * i + j] * (x[3 * n + j] - c[j]);
            }
            u[3 * n + i] = v;
        }
    }
    return u;
}

} // namespace

TEST_CASE("the flux of a linear velocity field is the trace of its gradient times the volume") {
    const membrane::TriangleMesh unit = membrane::make_sphere(membrane::BasePolyhedron::icosahedron, 3, 1.0);
    const std::vector<double> x = capsule_nodes(unit);
    const double V = membrane::enclosed_volume(x, unit.triangles);
    VolumeBudget budget(unit.triangles, V, false);
    // dV/dt = tr(A) V for u = A x: exact for the polyhedron, whose volume changes as det(1 + A dt).
    // A shear with rotation (trace 0) carries nothing; adding 1e-3 of expansion carries 3e-3 V.
    const std::array<double, 9> shear{0, 0, 1e-2, 0, 0, 0, 0, 0, 0};
    budget.add_flux(x, linear_field(x, shear, {1.0, -2.0, 3.0}));
    CHECK(std::abs(budget.flux()) < 1e-15);
    const std::array<double, 9> expansion{1e-3, 0, 1e-2, 0, 1e-3, 0, 0, 0, 1e-3};
    budget.add_flux(x, linear_field(x, expansion, {1.0, -2.0, 3.0}));
    // Round-off of sums of 2562 products of O(1e-3 V) terms: 1e-12 relative.
    CHECK(budget.flux() == Approx(3e-3).epsilon(1e-12));
    CHECK(budget.correction() == 0.0);
}

TEST_CASE("the pressure jump of forces -P dV/dX is P, and a force with no normal part holds up none") {
    const membrane::TriangleMesh unit = membrane::make_sphere(membrane::BasePolyhedron::icosahedron, 3, 1.0);
    const std::vector<double> x = capsule_nodes(unit);
    VolumeBudget budget(unit.triangles, membrane::enclosed_volume(x, unit.triangles), false);
    std::vector<double> g(x.size()), F(x.size());
    membrane::volume_gradient(x, unit.triangles, g);
    for (std::size_t i = 0; i < x.size(); ++i) {
        F[i] = -2.5e-4 * g[i];
    }
    CHECK(budget.pressure_jump(x, F) == Approx(2.5e-4).epsilon(1e-13));
    // A rigid rotation's field is orthogonal to every dV/dX (V is invariant under rotations): no pressure.
    const std::array<double, 9> rotation{0, 0, 1e-3, 0, 0, 0, -1e-3, 0, 0};
    F = linear_field(x, rotation, {40.0, 41.0, 39.0});
    CHECK(std::abs(budget.pressure_jump(x, F)) < 1e-15);
}

TEST_CASE("keep_volume restores the reference volume, keeps the node mean, and reports what it restored") {
    const membrane::TriangleMesh unit = membrane::make_sphere(membrane::BasePolyhedron::icosahedron, 3, 1.0);
    std::vector<double> x = capsule_nodes(unit);
    const double V0 = membrane::enclosed_volume(x, unit.triangles);
    // Shrink the capsule by 1e-4 in volume, unevenly (a sheared, squeezed copy), as a leak would.
    const std::array<double, 9> leak{-4e-5, 0, 3e-3, 0, -3e-5, 0, 0, 0, -3e-5};
    const std::vector<double> u = linear_field(x, leak, {40.0, 41.0, 39.0});
    for (std::size_t i = 0; i < x.size(); ++i) {
        x[i] += u[i];
    }
    const double V = membrane::enclosed_volume(x, unit.triangles);
    REQUIRE(V / V0 - 1.0 == Approx(-1e-4).epsilon(0.01));
    std::array<double, 3> mean_before{};
    for (std::size_t i = 0; i < x.size(); ++i) {
        mean_before[i % 3] += x[i];
    }

    SECTION("off: nothing moves") {
        VolumeBudget budget(unit.triangles, V0, false);
        const std::vector<double> before = x;
        budget.restore(x);
        CHECK(x == before);
        CHECK(budget.correction() == 0.0);
    }
    SECTION("on: one Newton step along the gradient") {
        VolumeBudget budget(unit.triangles, V0, true);
        budget.restore(x);
        // Newton's step leaves O((dV/V)^2) of the volume: at most 1e-8 here (a run's deficit per step is
        // 1e-7, so it leaves 1e-14 there). A second step squares that again, down to round-off (1e-15).
        const double after_one = membrane::enclosed_volume(x, unit.triangles) / V0 - 1.0;
        CHECK(std::abs(after_one) < 1e-8);
        CHECK(budget.correction() == Approx(1.0 - V / V0).epsilon(1e-12));
        budget.restore(x);
        CHECK(std::abs(membrane::enclosed_volume(x, unit.triangles) / V0 - 1.0) < 1e-15);
        CHECK(budget.correction() == Approx(1.0 - V / V0 - after_one).epsilon(1e-12));
        std::array<double, 3> mean_after{};
        for (std::size_t i = 0; i < x.size(); ++i) {
            mean_after[i % 3] += x[i];
        }
        for (int d = 0; d < 3; ++d) {
            // Gradients sum to zero: the node mean moves by round-off only (1e-12 of a coordinate of 40).
            CHECK(std::abs(mean_after[d] - mean_before[d]) / static_cast<double>(x.size() / 3) < 1e-12 * 40);
        }
    }
}
