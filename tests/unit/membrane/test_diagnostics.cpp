// Shape diagnostics against exact answers: a box (polyhedral formulas are exact), ellipsoids obtained by
// linear maps of the sphere meshes, and spheres.

#include "membrane_test_support.hpp"

#include "capsim/core/error.hpp"
#include "capsim/membrane/diagnostics.hpp"
#include "capsim/membrane/fem.hpp"
#include "capsim/membrane/law.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace capsim::membrane;
using namespace capsim::membrane::test;
using Catch::Matchers::Contains;

namespace {

/// x -> Q diag(s) x + t, Q the rotation by theta in the x-z plane that turns +x towards +z.
std::vector<double> ellipsoid_nodes(const std::vector<double>& sphere, const Vec3& s, double theta,
                                    const Vec3& t) {
    Mat3 q;
    q << std::cos(theta), 0.0, -std::sin(theta), 0.0, 1.0, 0.0, std::sin(theta), 0.0, std::cos(theta);
    return rigidly_moved(rigidly_moved(sphere, Mat3(s.asDiagonal()), Vec3::Zero()), q, t);
}

} // namespace

TEST_CASE("a box has its exact volume, area, centroid and inertia tensor") {
    const double a = 1.5, b = 1.0, c = 0.5;
    const TriangleMesh box = make_box(a, b, c);
    REQUIRE_NOTHROW(verify_closed_surface(box));
    const Vec3 shift{10.0, -4.0, 7.0};
    const std::vector<double> x = rigidly_moved(box.nodes, Mat3::Identity(), shift);
    const double v = 8.0 * a * b * c;
    // The sums are exact for a polyhedron: round-off only, 1e-13.
    CHECK(enclosed_volume(x, box.triangles) == Approx(v).epsilon(1e-13));
    CHECK(surface_area(x, box.triangles) == Approx(8.0 * (a * b + b * c + c * a)).epsilon(1e-13));
    const auto centre = centroid(x, box.triangles);
    for (int d = 0; d < 3; ++d) {
        CHECK(centre[d] == Approx(shift[d]).epsilon(1e-13));
    }
    // Solid box: I_xx = V (b^2 + c^2) / 3 etc., no products of inertia.
    const auto inertia = inertia_tensor(x, box.triangles);
    const double scale = v * a * a;
    CHECK(inertia[0] == Approx(v * (b * b + c * c) / 3.0).epsilon(1e-12));
    CHECK(inertia[4] == Approx(v * (a * a + c * c) / 3.0).epsilon(1e-12));
    CHECK(inertia[8] == Approx(v * (a * a + b * b) / 3.0).epsilon(1e-12));
    for (const int offdiagonal : {1, 2, 3, 5, 6, 7}) {
        CHECK(std::abs(inertia[offdiagonal]) <= 1e-12 * scale);
    }
    // Its equivalent ellipsoid: (V/5) s^2 = V a^2 / 3, so s = sqrt(5/3) a, along the box's axes.
    const EquivalentEllipsoid ellipsoid = equivalent_ellipsoid(x, box.triangles);
    const std::array<double, 3> half{a, b, c};
    for (int k = 0; k < 3; ++k) {
        CHECK(ellipsoid.semi_axes[k] == Approx(std::sqrt(5.0 / 3.0) * half[k]).epsilon(1e-12));
        CHECK(ellipsoid.axes[k][k] == Approx(1.0).epsilon(1e-12)); // the positive unit axis
    }
}

TEST_CASE("a box rotated in the shear plane gives D = (a - c)/(a + c) and its angle, both ways") {
    // The equivalent ellipsoid of a box has semi-axes proportional to its half-sides, and so does the
    // equivalent ellipse of its rectangular section: both are exact, to round-off (1e-12).
    const double a = 1.5, b = 1.0, c = 0.5;
    const double theta = GENERATE(0.0, 0.4, std::numbers::pi / 4.0, -1.2, 1.5);
    const TriangleMesh box = make_box(a, b, c);
    const std::vector<double> x = ellipsoid_nodes(box.nodes, {1.0, 1.0, 1.0}, theta, {2.0, 3.0, -1.0});
    for (const auto& d :
         {deformation_from_ellipsoid(x, box.triangles), deformation_from_profile(x, box.triangles)}) {
        CHECK(d.taylor_D == Approx((a - c) / (a + c)).epsilon(1e-12));
        CHECK(d.inclination == Approx(theta).margin(1e-12));
    }
}

TEST_CASE("ellipsoid meshes rotated in the shear plane give D and theta within the mesh error") {
    const double theta = GENERATE(0.3, std::numbers::pi / 4.0, -0.5, 1.4);
    const Vec3 semi_axes{1.5, 1.0, 0.6};
    const double exact_d = (1.5 - 0.6) / (1.5 + 0.6);
    const Vec3 shift{3.0, -1.0, 2.0};

    SECTION("from the equivalent ellipsoid: no mesh error") {
        // The ellipsoid mesh is a linear image of a sphere mesh whose second-moment tensor is isotropic
        // (octahedral or icosahedral symmetry), so its own tensor is exactly that of the ellipsoid up to a
        // common factor: D and theta are exact to round-off (1e-12) at any level, while the semi-axes carry
        // the inscribed polyhedron's O(h^2) shrinkage (level 3: -0.78% octahedron, -0.29% icosahedron;
        // bound 1%).
        const auto base = GENERATE(BasePolyhedron::octahedron, BasePolyhedron::icosahedron);
        const TriangleMesh sphere = make_sphere(base, 3, 1.0);
        const std::vector<double> x = ellipsoid_nodes(sphere.nodes, semi_axes, theta, shift);
        const ShearPlaneDeformation d = deformation_from_ellipsoid(x, sphere.triangles);
        CHECK(d.taylor_D == Approx(exact_d).epsilon(1e-12));
        CHECK(d.inclination == Approx(theta).margin(1e-12));
        const EquivalentEllipsoid e = equivalent_ellipsoid(x, sphere.triangles);
        CHECK(e.semi_axes[0] == Approx(1.5).epsilon(1e-2));
        CHECK(e.semi_axes[1] == Approx(1.0).epsilon(1e-2));
        CHECK(e.semi_axes[2] == Approx(0.6).epsilon(1e-2));
        CHECK(e.semi_axes[0] / e.semi_axes[2] == Approx(1.5 / 0.6).epsilon(1e-12));
        CHECK(std::abs(e.axes[1][1]) == Approx(1.0).epsilon(1e-12)); // the middle axis is y
    }
    SECTION("from the profile: exact for the octahedron, second order for the icosahedron") {
        // The octahedral mesh cut by y = 0 is a regular polygon (isotropic second moments): exact. The
        // icosahedral section is not; its D error is O(h^2): measured 7.96e-4 at level 3 and 1.99e-4 at
        // level 4 (ratio 4.0). Bounds 1e-3 and 2.5e-4; the inclination stays exact by the section's mirror
        // symmetry about the x and z axes.
        const TriangleMesh octahedral = make_sphere(BasePolyhedron::octahedron, 3, 1.0);
        const std::vector<double> xo = ellipsoid_nodes(octahedral.nodes, semi_axes, theta, shift);
        const ShearPlaneDeformation o = deformation_from_profile(xo, octahedral.triangles);
        CHECK(o.taylor_D == Approx(exact_d).epsilon(1e-12));
        CHECK(o.inclination == Approx(theta).margin(1e-12));
        double previous = 0.0;
        for (const int level : {3, 4}) {
            const TriangleMesh icosahedral = make_sphere(BasePolyhedron::icosahedron, level, 1.0);
            const std::vector<double> xi = ellipsoid_nodes(icosahedral.nodes, semi_axes, theta, shift);
            const ShearPlaneDeformation i = deformation_from_profile(xi, icosahedral.triangles);
            const double error = std::abs(i.taylor_D - exact_d);
            CHECK(error < (level == 3 ? 1e-3 : 2.5e-4));
            CHECK(i.inclination == Approx(theta).margin(1e-12));
            if (level == 4) {
                CHECK(previous / error == Approx(4.0).margin(0.3));
            }
            previous = error;
        }
    }
}

TEST_CASE("the volume gradient is the derivative of the volume, sums to zero and has no moment") {
    const TriangleMesh sphere = make_sphere(BasePolyhedron::icosahedron, 2, 1.0);
    const std::vector<double> x = ellipsoid_nodes(sphere.nodes, {8.0, 5.0, 4.0}, 0.3, {40.0, 41.0, 39.0});
    std::vector<double> gradient(x.size());
    volume_gradient(x, sphere.triangles, gradient);
    // V is cubic in the coordinates, so a central difference is exact up to its h^2 term (h^2 times a
    // length, 1e-8 here) and round-off (1e-16 V / h = 1e-13): 1e-7 relative to the largest component.
    const double h = 1e-4;
    double largest = 0.0, error = 0.0;
    std::vector<double> y = x;
    for (std::size_t i = 0; i < x.size(); ++i) {
        y[i] = x[i] + h;
        const double up = enclosed_volume(y, sphere.triangles);
        y[i] = x[i] - h;
        const double down = enclosed_volume(y, sphere.triangles);
        y[i] = x[i];
        error = std::max(error, std::abs((up - down) / (2 * h) - gradient[i]));
        largest = std::max(largest, std::abs(gradient[i]));
    }
    CHECK(error < 1e-7 * largest);
    // Translations and rotations keep V: sum_n g_n = 0 and sum_n x_n x g_n = 0, to round-off.
    Vec3 sum = Vec3::Zero(), moment = Vec3::Zero();
    for (std::size_t n = 0; n < x.size() / 3; ++n) {
        const Vec3 g(&gradient[3 * n]);
        sum += g;
        moment += Vec3(&x[3 * n]).cross(g);
    }
    CHECK(sum.norm() < 1e-12 * largest);
    CHECK(moment.norm() < 1e-10 * largest * 40.0);
}

TEST_CASE("the volume and its gradient from one pass are those of the two alone, to the bit") {
    // The coupler restores the volume each step with one pass (volume_budget.cpp); its positions must stay
    // those of the two passes, so that recorded runs replay at rtol 0.
    const TriangleMesh sphere = make_sphere(BasePolyhedron::octahedron, 3, 1.0);
    const std::vector<double> x = ellipsoid_nodes(sphere.nodes, {8.0, 5.0, 4.0}, 0.3, {40.0, 41.0, 39.0});
    std::vector<double> alone(x.size()), together(x.size(), 7.0);
    volume_gradient(x, sphere.triangles, alone);
    const double volume = volume_with_gradient(x, sphere.triangles, together);
    CHECK(volume == enclosed_volume(x, sphere.triangles));
    CHECK(together == alone);
}

TEST_CASE("the volume rate is the gradient dotted with the velocities and the derivative of the volume") {
    const TriangleMesh sphere = make_sphere(BasePolyhedron::octahedron, 3, 1.0);
    const std::vector<double> x = ellipsoid_nodes(sphere.nodes, {8.0, 5.0, 4.0}, 0.3, {40.0, 41.0, 39.0});
    // A velocity field with a flux (a dilation) and one without (a rotation), plus a node-by-node part.
    std::vector<double> u(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
        u[i] = 0.01 * (x[i] - 40.0) + 0.003 * std::sin(1.7 * static_cast<double>(i));
    }
    std::vector<double> gradient(x.size());
    volume_gradient(x, sphere.triangles, gradient);
    double dotted = 0.0, scale = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        dotted += gradient[i] * u[i];
        scale += std::abs(gradient[i] * u[i]);
    }
    const double rate = volume_rate(x, sphere.triangles, u);
    // The same terms summed in another order: round-off of the sum of magnitudes.
    CHECK(std::abs(rate - dotted) < 1e-14 * scale);
    // V(X + h U) is cubic in h: the central difference is exact to h^2 |U|^3 area terms and round-off.
    const double h = 1e-3;
    std::vector<double> up = x, down = x;
    for (std::size_t i = 0; i < x.size(); ++i) {
        up[i] += h * u[i];
        down[i] -= h * u[i];
    }
    const double difference =
        (enclosed_volume(up, sphere.triangles) - enclosed_volume(down, sphere.triangles)) / (2 * h);
    CHECK(std::abs(difference - rate) < 1e-8 * scale);
    // A rigid rotation about the centre carries no flux.
    std::vector<double> turn(x.size());
    for (std::size_t n = 0; n < x.size() / 3; ++n) {
        turn[3 * n] = -(x[3 * n + 1] - 41.0);
        turn[3 * n + 1] = x[3 * n] - 40.0;
        turn[3 * n + 2] = 0.0;
    }
    double turn_scale = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        turn_scale += std::abs(gradient[i] * turn[i]);
    }
    CHECK(std::abs(volume_rate(x, sphere.triangles, turn)) < 1e-14 * turn_scale);
}

TEST_CASE("a sphere has D = 0") {
    const auto base = GENERATE(BasePolyhedron::octahedron, BasePolyhedron::icosahedron);
    const TriangleMesh sphere = make_sphere(base, 3, 12.0);
    // Isotropic second moments by symmetry: D = 0 to round-off (1e-14).
    CHECK(deformation_from_ellipsoid(sphere.nodes, sphere.triangles).taylor_D <= 1e-14);
    // The section: a regular polygon for the octahedron (round-off), and for the icosahedron the O(h^2)
    // anisotropy of its section, measured 9.75e-4 at level 3 (bound 1.2e-3).
    const double profile_d = deformation_from_profile(sphere.nodes, sphere.triangles).taylor_D;
    CHECK(profile_d <= (base == BasePolyhedron::octahedron ? 1e-14 : 1.2e-3));
}

TEST_CASE("element area changes and the maximum principal stretch") {
    const TriangleMesh sphere = make_sphere(BasePolyhedron::icosahedron, 2, 1.0);
    const FiniteElementMembrane membrane(sphere, make_law("neo-hookean", {.E = 1.0}));
    std::vector<double> x = sphere.nodes;
    for (double& c : x) {
        c *= 1.2;
    }
    std::vector<double> change(sphere.triangle_count());
    element_area_changes(sphere.nodes, x, sphere.triangles, change);
    for (const double c : change) {
        CHECK(c == Approx(0.44).epsilon(1e-13)); // 1.2^2 - 1 for a homothety
    }
    CHECK(max_principal_stretch(sphere, x) == Approx(1.2).epsilon(1e-14));
    // A stretch of 1.3 along x: no flat element is stretched more, and some edge lies almost along x.
    x = sphere.nodes;
    for (std::size_t i = 0; i < sphere.node_count(); ++i) {
        x[3 * i] *= 1.3;
    }
    const double max_stretch = max_principal_stretch(sphere, x);
    CHECK(max_stretch <= 1.3 + 1e-14);
    CHECK(max_stretch > 1.28);
    // The stretches from the two meshes alone are the finite elements' to the last bit.
    std::vector<double> l1(sphere.triangle_count()), l2(sphere.triangle_count());
    std::vector<double> m1(sphere.triangle_count()), m2(sphere.triangle_count());
    principal_stretches(sphere, x, l1, l2);
    membrane.element_stretches(x, m1, m2);
    CHECK(l1 == m1);
    CHECK(l2 == m2);
}

TEST_CASE("diagnostics refuse inconsistent arrays") {
    const TriangleMesh sphere = make_sphere(BasePolyhedron::octahedron, 1, 1.0);
    std::vector<std::int32_t> triangles = sphere.triangles;
    triangles[7] = 40;
    CHECK_THROWS_WITH(enclosed_volume(sphere.nodes, triangles), Contains("triangle 2 refers to node 40"));
    const std::vector<double> odd(sphere.nodes.begin(), sphere.nodes.end() - 1);
    CHECK_THROWS_WITH(surface_area(odd, sphere.triangles), Contains("not 3 per node"));
    std::vector<double> change(3);
    CHECK_THROWS_WITH(element_area_changes(sphere.nodes, sphere.nodes, sphere.triangles, change),
                      Contains("area-change array has 3 values, expected 32"));
}
