// Tension-stretch curves of the finite elements against the analytic laws: uniaxial tension of a flat
// patch, isotropic inflation of a sphere, and the small-strain moduli.
//
// Uniform strain is represented exactly by linear triangles, so these curves are exact up to round-off
// and the tolerances below are round-off bounds, not discretisation errors.
//
// Uniaxial tension (T2 = 0, transverse edge free), from T1 = (1/l2) dW/dl1 and T2 = (1/l1) dW/dl2:
//  NH (eq. 1): T2 = E/(3 l1 l2) (l2^2 - 1 + 2 ln(l1 l2)) = 0  <=>  u + ln u = 1 - 2 ln l1 with u = l2^2,
//              i.e. l2^2 = W0(e / l1^2) (Lambert W), and then T1 = E (l1^2 - l2^2) / (3 l1 l2).
//  SK (eq. 2): T2 = (E/2) [(l2/l1)(l2^2 - 1) + C l1 l2 (l1^2 l2^2 - 1)] = 0
//              <=>  l2^2 = (1 + C l1^2) / (1 + C l1^4), and T1 = (E/2) [(l1/l2)(l1^2 - 1) + C l1 l2 (l1^2
//              l2^2 - 1)].
// Isotropic inflation l1 = l2 = l:
//  NH: T = E (l^2 - 1 + 4 ln l) / (3 l^2);   SK: T = (E/2) [l^2 - 1 + C l^2 (l^4 - 1)].

#include "membrane_test_support.hpp"

#include "capsim/membrane/diagnostics.hpp"
#include "capsim/membrane/fem.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace capsim::membrane;
using namespace capsim::membrane::test;

namespace {

constexpr double modulus = 1.7;
constexpr double area_ratio = 2.0; // C of the Skalak law in these tests

std::shared_ptr<const MembraneLaw> law_named(const std::string& name, double c = area_ratio) {
    return make_law(name, {.E = modulus, .C = name == "skalak" ? c : 0.0});
}

/// Transverse stretch of uniaxial tension, from the formulas above. NH: Newton on f(s) = e^s + s - rhs
/// with u = e^s; f is convex and increasing and f(rhs) = e^rhs > 0, so Newton from s = rhs decreases
/// monotonically to the root (Lambert W without a library).
double uniaxial_lambda2(const std::string& law, double l1) {
    if (law == "skalak") {
        return std::sqrt((1.0 + area_ratio * l1 * l1) / (1.0 + area_ratio * std::pow(l1, 4)));
    }
    const double rhs = 1.0 - 2.0 * std::log(l1);
    double s = rhs;
    for (int i = 0; i < 100; ++i) {
        const double step = (std::exp(s) + s - rhs) / (std::exp(s) + 1.0);
        s -= step;
        if (std::abs(step) < 1e-16) {
            break;
        }
    }
    return std::exp(0.5 * s);
}

double uniaxial_tension(const std::string& law, double l1, double l2) {
    if (law == "skalak") {
        return modulus / 2.0 * (l1 / l2 * (l1 * l1 - 1.0) + area_ratio * l1 * l2 * (l1 * l1 * l2 * l2 - 1.0));
    }
    return modulus * (l1 * l1 - l2 * l2) / (3.0 * l1 * l2);
}

double isotropic_tension(const std::string& law, double l) {
    if (law == "skalak") {
        return modulus / 2.0 * (l * l - 1.0 + area_ratio * l * l * (std::pow(l, 4) - 1.0));
    }
    return modulus * (l * l - 1.0 + 4.0 * std::log(l)) / (3.0 * l * l);
}

/// A tilted 3 x 2 patch, so that the rotation of each element into its plane is exercised.
struct TiltedPatch {
    Mat3 frame = rotation({1.0, -2.0, 0.5}, 0.9);
    Vec3 origin{1.0, 2.0, 3.0};
    FlatPatch patch = make_flat_patch(6, 4, 3.0, 2.0, frame, origin);

    std::vector<double> deformed(double a, double b, double c, double d) const {
        return deformed_patch(patch, frame, origin, a, b, c, d);
    }
    /// Sum of the forces on the nodes of column i (or row j), projected on the in-plane axis `axis`.
    double column_force(const std::vector<double>& f, int i, int axis) const {
        double sum = 0.0;
        for (int j = 0; j <= patch.ny; ++j) {
            sum += node_of(f, static_cast<std::size_t>(i + j * (patch.nx + 1))).dot(frame.col(axis));
        }
        return sum;
    }
    double row_force(const std::vector<double>& f, int j, int axis) const {
        double sum = 0.0;
        for (int i = 0; i <= patch.nx; ++i) {
            sum += node_of(f, static_cast<std::size_t>(i + j * (patch.nx + 1))).dot(frame.col(axis));
        }
        return sum;
    }
};

} // namespace

TEST_CASE("uniaxial tension of a flat patch follows the analytic curve of each law") {
    const auto law = GENERATE(as<std::string>{}, "neo-hookean", "skalak");
    const double l1 = GENERATE(0.8, 1.1, 1.5, 2.0, 3.0);
    const TiltedPatch tilted;
    const FiniteElementMembrane membrane(tilted.patch.mesh, law_named(law));
    std::vector<double> f(tilted.patch.mesh.nodes.size());
    // The free transverse edge: find l2 where the forces on the edge v = width vanish, by bisection
    // (the transverse tension rises with l2), to the last bits of l2.
    const auto transverse_force = [&](double l2) {
        membrane.compute_forces(tilted.deformed(l1, 0.0, 0.0, l2), f);
        return tilted.row_force(f, tilted.patch.ny, 1); // = -T2 l1 length
    };
    double lo = 0.05, hi = 2.0;
    REQUIRE(transverse_force(lo) > 0.0);
    REQUIRE(transverse_force(hi) < 0.0);
    for (int i = 0; i < 200 && hi - lo > 1e-16; ++i) {
        const double mid = 0.5 * (lo + hi);
        (transverse_force(mid) > 0.0 ? lo : hi) = mid;
    }
    const double l2 = 0.5 * (lo + hi);
    INFO(law << " lambda1 = " << l1 << ", lambda2 = " << l2);
    // l2 from the FEM root equals the analytic transverse stretch: bisection to 1e-16 and the round-off
    // of the edge sum give ~1e-14; tolerance 1e-12.
    CHECK(l2 == Approx(uniaxial_lambda2(law, l1)).epsilon(1e-12));
    // The pulling edge u = length carries -T1 times its deformed length l2 * width.
    const std::vector<double> x = tilted.deformed(l1, 0.0, 0.0, l2);
    membrane.compute_forces(x, f);
    const double t1 = -tilted.column_force(f, tilted.patch.nx, 0) / (l2 * tilted.patch.width);
    const double expected = uniaxial_tension(law, l1, uniaxial_lambda2(law, l1));
    CHECK(t1 == Approx(expected).epsilon(1e-11));
    // Uniform stress: interior nodes are in equilibrium (round-off of the sum of six element forces).
    double interior = 0.0;
    for (int j = 1; j < tilted.patch.ny; ++j) {
        for (int i = 1; i < tilted.patch.nx; ++i) {
            interior = std::max(interior,
                                node_of(f, static_cast<std::size_t>(i + j * (tilted.patch.nx + 1))).norm());
        }
    }
    CHECK(interior <= 1e-12 * std::abs(expected));
    // The element tensions report the same state: T along the pulled direction, zero across. The larger
    // stretch is the pulled one for l1 > 1 and the transverse one in compression.
    std::vector<double> t_big(membrane.element_count()), t_small(membrane.element_count());
    membrane.element_tensions(x, t_big, t_small);
    const std::vector<double>& pulled = l1 > 1.0 ? t_big : t_small;
    const std::vector<double>& across = l1 > 1.0 ? t_small : t_big;
    for (std::size_t e = 0; e < membrane.element_count(); ++e) {
        CHECK(pulled[e] == Approx(expected).epsilon(1e-11));
        CHECK(std::abs(across[e]) <= 1e-11 * std::abs(expected));
    }
}

TEST_CASE("isotropic inflation of a sphere follows the analytic tension") {
    const auto law = GENERATE(as<std::string>{}, "neo-hookean", "skalak");
    const double l = GENERATE(0.9, 1.1, 1.5, 2.0);
    const TriangleMesh mesh = make_sphere(BasePolyhedron::icosahedron, 2, 1.5);
    const FiniteElementMembrane membrane(mesh, law_named(law));
    std::vector<double> x = mesh.nodes;
    for (double& c : x) {
        c *= l;
    }
    const double expected = isotropic_tension(law, l);
    // Every flat element is stretched by exactly l in every direction (a homothety).
    std::vector<double> t1(membrane.element_count()), t2(membrane.element_count());
    membrane.element_tensions(x, t1, t2);
    for (std::size_t e = 0; e < membrane.element_count(); ++e) {
        CHECK(t1[e] == Approx(expected).epsilon(1e-12));
        CHECK(t2[e] == Approx(expected).epsilon(1e-12));
    }
    // The nodal forces carry that tension: for a homothety, -sum F.x = l dW_total/dl = 2 A T exactly
    // (A the deformed area), the integrated Laplace law p A R = 2 T A with p = 2T/R.
    std::vector<double> f(x.size());
    const double energy = membrane.compute_forces(x, f);
    double virial = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) {
        virial -= f[k] * x[k];
    }
    const double area = surface_area(x, mesh.triangles);
    CHECK(virial / (2.0 * area) == Approx(expected).epsilon(1e-12));
    CHECK(energy == Approx(membrane.law().energy_density(l, l).W * area / (l * l)).epsilon(1e-12));
}

TEST_CASE("small-strain moduli from the forces: G_s = E/3 (NH), E/2 and (1 + 2C) G_s (SK)") {
    const auto [law, c, shear, area] =
        GENERATE(std::tuple{"neo-hookean", 0.0, modulus / 3.0, modulus},
                 std::tuple{"skalak", 2.0, modulus / 2.0, 5.0 * modulus / 2.0},
                 std::tuple{"skalak", 100.0, modulus / 2.0, 201.0 * modulus / 2.0});
    const TiltedPatch tilted;
    const FiniteElementMembrane membrane(tilted.patch.mesh, law_named(law, c));
    std::vector<double> f(tilted.patch.mesh.nodes.size());
    // Central differences in the strain eps = 1e-5: the odd terms of the tension beyond the linear one
    // are O(eps^3), a relative error below 5 (1 + C) eps^2 = 5e-8 for C = 100 (worst case); round-off
    // in the O(eps) tensions ~ 1e-16 / eps = 1e-11. Tolerance 1e-7.
    const double eps = 1e-5;
    // Simple shear (u, v) -> (u + g v, v): the top edge, of unchanged length, carries -tau * length.
    const auto shear_stress = [&](double g) {
        membrane.compute_forces(tilted.deformed(1.0, g, 0.0, 1.0), f);
        return -tilted.row_force(f, tilted.patch.ny, 0) / tilted.patch.length;
    };
    const double g_s = (shear_stress(eps) - shear_stress(-eps)) / (2.0 * eps);
    // Isotropic dilation (1 + e): T = K_s dA/A = 2 K_s e at small strain.
    const auto isotropic = [&](double e) {
        membrane.compute_forces(tilted.deformed(1.0 + e, 0.0, 0.0, 1.0 + e), f);
        return -tilted.column_force(f, tilted.patch.nx, 0) / ((1.0 + e) * tilted.patch.width);
    };
    const double k_s = (isotropic(eps) - isotropic(-eps)) / (4.0 * eps);
    INFO(law << " C = " << c);
    CHECK(g_s == Approx(shear).epsilon(1e-7));
    CHECK(k_s == Approx(area).epsilon(1e-7));
    CHECK(g_s == Approx(membrane.law().shear_modulus()).epsilon(1e-7));
    CHECK(k_s == Approx(membrane.law().area_modulus()).epsilon(1e-7));
}
