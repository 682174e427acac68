// Finite-element forces: minus the gradient of the energy, zero at rest, free of net force and torque,
// objective under rigid motions; bad input refused.

#include "membrane_test_support.hpp"

#include "capsim/core/error.hpp"
#include "capsim/membrane/fem.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <omp.h>

using namespace capsim::membrane;
using namespace capsim::membrane::test;
using Catch::Matchers::Contains;

namespace {

std::shared_ptr<const MembraneLaw> law_named(const std::string& name) {
    return make_law(name, {.E = 1.0, .C = name == "skalak" ? 10.0 : 0.0});
}

/// Small meshes of the two shapes, radius 1: an icosahedral sphere (162 nodes) and a 2:1 oblate
/// spheroid from the octahedron (66 nodes).
TriangleMesh small_mesh(const std::string& shape) {
    return shape == "sphere" ? make_sphere(BasePolyhedron::icosahedron, 2, 1.0)
                             : make_oblate_spheroid(BasePolyhedron::octahedron, 2, 1.0, 0.5);
}

} // namespace

TEST_CASE("forces equal minus the gradient of the total energy (central differences)") {
    const auto law = GENERATE(as<std::string>{}, "neo-hookean", "neo-hookean-bb", "skalak");
    const auto shape = GENERATE(as<std::string>{}, "sphere", "oblate");
    const auto seed = GENERATE(1u, 2u);
    const TriangleMesh mesh = small_mesh(shape);
    const FiniteElementMembrane membrane(mesh, law_named(law));
    // Affine stretch up to 15% plus random node displacements of 0.03 (element edges are 0.2-0.5).
    std::vector<double> x = randomly_deformed(mesh.nodes, 0.03, seed);
    std::vector<double> forces(x.size());
    const double energy = membrane.compute_forces(x, forces);
    CHECK(energy == Approx(membrane.energy(x)).epsilon(1e-15));
    // Step h: the relative error of central differences is c h^2 (truncation) + r / h (round-off of the
    // energy difference). On these meshes (unit radius, edges 0.2-0.5) c ~ 47 (measured: 4.7e-7 at
    // h = 1e-4, 4.7e-9 at 1e-5) and r ~ 2.8e-16 (2.8e-9 at h = 1e-7); the sum is smallest near
    // h = (r / 2c)^(1/3) ~ 2e-6, where the measured error is at most 1.8e-10 over these cases: the 1e-6
    // tolerance leaves a wide margin yet fails for any wrong term (a 10% error in one stress component
    // gives ~1e-2).
    const double h = 2e-6;
    std::vector<double> difference(x.size());
    for (std::size_t k = 0; k < x.size(); ++k) {
        const double saved = x[k];
        x[k] = saved + h;
        const double plus = membrane.energy(x);
        x[k] = saved - h;
        const double minus = membrane.energy(x);
        x[k] = saved;
        difference[k] = -(plus - minus) / (2.0 * h) - forces[k];
    }
    INFO(law << " " << shape << " seed " << seed << ": max |F| = " << max_abs(forces));
    CHECK(max_abs(difference) <= 1e-6 * max_abs(forces));
}

TEST_CASE("the reference shape carries no force and no energy") {
    const auto law = GENERATE(as<std::string>{}, "neo-hookean", "neo-hookean-bb", "skalak");
    const TriangleMesh mesh = make_oblate_spheroid(BasePolyhedron::octahedron, 3, 12.0, 2.0 / 3.0);
    const FiniteElementMembrane membrane(mesh, law_named(law));
    std::vector<double> forces(mesh.nodes.size());
    const double energy = membrane.compute_forces(mesh.nodes, forces);
    // Round-off only: C = I to a few eps, so the forces are ~eps E h (h ~ 2, the edge length) and the
    // energy ~eps^2 E A; 1e-12 E a is far below the force of a 1e-6 strain (~1e-6 E h).
    CHECK(max_abs(forces) <= 1e-12 * 12.0);
    CHECK(std::abs(energy) <= 1e-20 * 12.0 * 12.0);
}

TEST_CASE("forces have no resultant and no moment, for any deformation") {
    const auto law = GENERATE(as<std::string>{}, "neo-hookean", "neo-hookean-bb", "skalak");
    const TriangleMesh mesh = small_mesh("oblate");
    const FiniteElementMembrane membrane(mesh, law_named(law));
    // Offset from the origin so that the moment test is not trivial.
    const std::vector<double> x =
        rigidly_moved(randomly_deformed(mesh.nodes, 0.1, 7u), Mat3::Identity(), {5, -3, 2});
    std::vector<double> forces(x.size());
    membrane.compute_forces(x, forces);
    const ForceBalance b = force_balance(x, forces);
    // Each element's three forces cancel exactly in exact arithmetic (f0 = -(f1 + f2)) and so do their
    // moments (P S P^T symmetric); what is left is summation round-off, 1e-14 of the summed magnitudes.
    CHECK(b.resultant.norm() <= 1e-14 * b.force_scale);
    CHECK(b.moment.norm() <= 1e-14 * b.moment_scale);
}

TEST_CASE("energy is invariant and forces rotate under a rigid motion") {
    const auto law = GENERATE(as<std::string>{}, "neo-hookean", "neo-hookean-bb", "skalak");
    const TriangleMesh mesh = small_mesh("sphere");
    const FiniteElementMembrane membrane(mesh, law_named(law));
    const std::vector<double> x = randomly_deformed(mesh.nodes, 0.05, 3u);
    const Mat3 q = rotation({1.0, 2.0, 3.0}, 0.7);
    const Vec3 t{3.0, -2.0, 5.0};
    const std::vector<double> y = rigidly_moved(x, q, t);
    std::vector<double> fx(x.size()), fy(y.size());
    const double wx = membrane.compute_forces(x, fx);
    const double wy = membrane.compute_forces(y, fy);
    // Both evaluations differ only by the rounding of the rotated coordinates: 1e-12 relative.
    CHECK(wy == Approx(wx).epsilon(1e-12));
    const std::vector<double> rotated = rigidly_moved(fx, q, Vec3::Zero());
    double difference = 0.0;
    for (std::size_t k = 0; k < fy.size(); ++k) {
        difference = std::max(difference, std::abs(fy[k] - rotated[k]));
    }
    CHECK(difference <= 1e-12 * max_abs(fx));
}

TEST_CASE("forces are the same bits on one and two threads") {
    // The paper's mesh takes the OpenMP path. Each element writes its own force slots and each node adds
    // its slots in a fixed order, so every nodal sum is the same whatever the thread count: the forces
    // must agree exactly. The energy is a reduction whose order does depend on the threads.
    const TriangleMesh mesh = make_sphere(BasePolyhedron::octahedron, 5, 12.0);
    const FiniteElementMembrane membrane(mesh, law_named("skalak"));
    const std::vector<double> x = randomly_deformed(mesh.nodes, 0.2, 11u);
    std::vector<double> serial(x.size()), parallel(x.size());
    omp_set_num_threads(1);
    const double w1 = membrane.compute_forces(x, serial);
    omp_set_num_threads(2);
    const double w2 = membrane.compute_forces(x, parallel);
    CHECK(serial == parallel);
    CHECK(w2 == Approx(w1).epsilon(1e-13)); // 8192 positive terms summed in two orders
}

TEST_CASE("bad input to the finite elements is refused with the element or the size") {
    const TriangleMesh mesh = make_sphere(BasePolyhedron::octahedron, 1, 1.0);
    const FiniteElementMembrane membrane(mesh, law_named("neo-hookean"));
    std::vector<double> forces(mesh.nodes.size());
    SECTION("wrong array sizes") {
        const std::vector<double> short_positions(mesh.nodes.size() - 3);
        CHECK_THROWS_WITH(membrane.compute_forces(short_positions, forces),
                          Contains("expected 3 x 18 nodes"));
        std::vector<double> short_forces(3);
        CHECK_THROWS_WITH(membrane.compute_forces(mesh.nodes, short_forces), Contains("forces array has 3"));
    }
    SECTION("a collapsed element in the deformed configuration") {
        std::vector<double> x = mesh.nodes;
        const std::int32_t* v = &mesh.triangles[3 * 5];
        for (int d = 0; d < 3; ++d) { // node 2 of triangle 5 onto node 1: lambda2 = 0
            x[3 * v[2] + d] = x[3 * v[1] + d];
        }
        // Both triangles on the edge (v1, v2) collapse; the message names the first of them.
        std::size_t first = mesh.triangle_count();
        for (std::size_t t = 0; t < mesh.triangle_count() && first == mesh.triangle_count(); ++t) {
            int shared = 0;
            for (int k = 0; k < 3; ++k) {
                shared += mesh.triangles[3 * t + k] == v[1] || mesh.triangles[3 * t + k] == v[2] ? 1 : 0;
            }
            first = shared == 2 ? t : first;
        }
        CHECK_THROWS_WITH(membrane.compute_forces(x, forces),
                          Contains("degenerate or not finite in the deformed configuration") &&
                              Contains("membrane element " + std::to_string(first) + " "));
    }
    SECTION("a non-finite position") {
        std::vector<double> x = mesh.nodes;
        x[4] = NAN;
        CHECK_THROWS_WITH(membrane.compute_forces(x, forces), Contains("not finite"));
    }
    SECTION("a degenerate reference triangle") {
        TriangleMesh flat = mesh;
        for (int d = 0; d < 3; ++d) {
            flat.nodes[3 * flat.triangles[2] + d] =
                0.5 * (flat.nodes[3 * flat.triangles[0] + d] + flat.nodes[3 * flat.triangles[1] + d]);
        }
        CHECK_THROWS_WITH(FiniteElementMembrane(flat, law_named("skalak")),
                          Contains("reference triangle 0") && Contains("is degenerate"));
    }
    SECTION("no law") {
        CHECK_THROWS_WITH(FiniteElementMembrane(mesh, nullptr), Contains("need a law"));
    }
}
