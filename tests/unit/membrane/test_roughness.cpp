// The membrane's roughness (roughness.hpp) against exact answers: the dihedral angles of the regular
// octahedron, and their change when it is stretched along an axis, in closed form; zero for rigid motions
// and uniform scaling, which turn no hinge; the wrap at the flat hinge's +-pi.

#include "membrane_test_support.hpp"

#include "capsim/core/error.hpp"
#include "capsim/membrane/roughness.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace capsim::membrane;
using namespace capsim::membrane::test;

namespace {

constexpr double pi = std::numbers::pi;

std::vector<double> angles_of(const std::vector<double>& x, const std::vector<std::int32_t>& hinges) {
    std::vector<double> angles(hinges.size() / 4);
    dihedral_angles(x, hinges, angles);
    return angles;
}

} // namespace

TEST_CASE("the octahedron's hinges have its dihedral angle, and stretching it turns them as in closed form") {
    const TriangleMesh octahedron = make_unit_sphere(BasePolyhedron::octahedron, 0);
    REQUIRE(octahedron.node_count() == 6);
    const auto hinges = mesh_hinges(octahedron);
    REQUIRE(hinges.size() == 4 * 12);
    const auto reference = angles_of(octahedron.nodes, hinges);
    // The interior dihedral angle of the regular octahedron is pi - acos(1/3); the hinge's phi is pi for a
    // flat hinge, so |phi| is the interior angle. Round-off only: 1e-12.
    for (double phi : reference) {
        CHECK(std::abs(phi) == Approx(pi - std::acos(1.0 / 3.0)).epsilon(1e-12));
    }
    // Stretched along z by s: the faces' outward normals are (+-s, +-s, +-1), so across an edge to a pole the
    // normals meet at acos(1 / (2 s^2 + 1)), across an equatorial edge at acos((2 s^2 - 1) / (2 s^2 + 1)).
    const double s = 1.6;
    std::vector<double> stretched = octahedron.nodes;
    for (std::size_t n = 0; n < stretched.size() / 3; ++n) {
        stretched[3 * n + 2] *= s;
    }
    const double start = std::acos(1.0 / 3.0);
    const double polar = std::acos(1.0 / (2 * s * s + 1)) - start;
    const double equatorial = std::acos((2 * s * s - 1) / (2 * s * s + 1)) - start;
    const double expected = std::sqrt((8 * polar * polar + 4 * equatorial * equatorial) / 12.0);
    const double rms = rms_angle_change(angles_of(stretched, hinges), reference);
    CHECK(rms == Approx(expected).epsilon(1e-12));
    CHECK(rms > 0.1); // the test's own check that the shape moved the hinges
}

TEST_CASE("rigid motions and uniform scaling turn no hinge") {
    const TriangleMesh sphere = make_unit_sphere(BasePolyhedron::icosahedron, 3);
    const auto hinges = mesh_hinges(sphere);
    CHECK(hinges.size() == 4 * (3 * sphere.triangle_count() / 2)); // a closed mesh: 3 edges per 2 triangles
    const auto reference = angles_of(sphere.nodes, hinges);
    std::vector<double> moved =
        rigidly_moved(sphere.nodes, rotation(Vec3(1.0, -2.0, 0.5), 0.7), Vec3(30, -5, 2));
    for (double& v : moved) {
        v *= 7.5;
    }
    // The angles are invariant: round-off of positions near 40 on edges near 1.5, 1e-12 radians.
    CHECK(rms_angle_change(angles_of(moved, hinges), reference) < 1e-12);
}

TEST_CASE("a change across the flat hinge's +-pi is wrapped, and mismatched lists are refused") {
    const std::vector<double> reference{pi - 0.01, -pi + 0.02};
    const std::vector<double> angles{-pi + 0.01, pi - 0.02};
    // Each hinge turned by 0.02 and 0.04 through the flat position, not by 2 pi - 0.02 and 2 pi - 0.04.
    CHECK(rms_angle_change(angles, reference) == Approx(std::sqrt((0.02 * 0.02 + 0.04 * 0.04) / 2)));
    CHECK_THROWS_AS(rms_angle_change(angles, std::vector<double>{0.0}), capsim::Error);
    std::vector<double> too_few(1);
    CHECK_THROWS_AS(dihedral_angles(std::vector<double>(18), std::vector<std::int32_t>(8), too_few),
                    capsim::Error);
}
