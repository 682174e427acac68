// Membrane laws: eqs. 1-2, their derivatives, the factory and the refusal of bad parameters.

#include "capsim/core/error.hpp"
#include "capsim/membrane/law.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace capsim::membrane;
using Catch::Matchers::Contains;

TEST_CASE("the factory knows the two laws of the paper and Barthes-Biesel's neo-Hookean by name") {
    CHECK(law_names() == std::vector<std::string>{"neo-hookean", "neo-hookean-bb", "skalak"});
    CHECK(make_law("neo-hookean", {.E = 2.0})->name() == "neo-hookean");
    CHECK(make_law("neo-hookean-bb", {.E = 2.0})->name() == "neo-hookean-bb");
    CHECK_THROWS_WITH(make_law("neo-hookean-bb", {.E = 2.0, .C = 1.0}), Contains("'C' must be 0"));
    const auto skalak = make_law("skalak", {.E = 2.0, .C = 100.0});
    CHECK(skalak->name() == "skalak");
    CHECK(skalak->parameters().C == 100.0);
}

TEST_CASE("the laws evaluate eqs. 1 and 2 at a known state") {
    // Direct evaluation of the paper's formulas in terms of the invariants, at l1 = 1.3, l2 = 0.8.
    const double l1 = 1.3, l2 = 0.8, e = 1.7, c = 10.0;
    const double i1 = l1 * l1 + l2 * l2 - 2.0;
    const double i2 = l1 * l1 * l2 * l2 - 1.0;
    const double nh = e / 6.0 * (i1 - std::log(i2 + 1.0) + 0.5 * std::pow(std::log(i2 + 1.0), 2));
    const double sk = e / 4.0 * (0.5 * i1 * i1 + i1 - i2) + c * e / 8.0 * i2 * i2;
    // Barthes-Biesel, Diaz & Dhenin (2002): W = (G_s / 2) [I1 - 1 + 1 / (I2 + 1)], G_s = E / 3.
    const double bb = e / 3.0 / 2.0 * (i1 - 1.0 + 1.0 / (i2 + 1.0));
    // Rounding of a few operations: 1e-14 relative.
    CHECK(make_law("neo-hookean", {.E = e})->energy_density(l1, l2).W == Approx(nh).epsilon(1e-14));
    CHECK(make_law("neo-hookean-bb", {.E = e})->energy_density(l1, l2).W == Approx(bb).epsilon(1e-14));
    CHECK(make_law("skalak", {.E = e, .C = c})->energy_density(l1, l2).W == Approx(sk).epsilon(1e-14));
}

TEST_CASE("law derivatives equal the finite-difference slopes of W, and W is symmetric and zero at rest") {
    const auto law = GENERATE(as<std::string>{}, "neo-hookean", "neo-hookean-bb", "skalak");
    const auto m = make_law(law, {.E = 1.0, .C = law == "skalak" ? 5.0 : 0.0});
    CHECK(m->energy_density(1.0, 1.0).W == 0.0);
    CHECK(m->energy_density(1.0, 1.0).dW_dlambda1 == Approx(0.0).margin(1e-15));
    for (const auto& [l1, l2] : {std::pair{1.2, 0.9}, std::pair{2.0, 0.6}, std::pair{0.8, 0.7}}) {
        const StrainEnergyDensity w = m->energy_density(l1, l2);
        const StrainEnergyDensity swapped = m->energy_density(l2, l1);
        CHECK(swapped.W == Approx(w.W).epsilon(1e-14));
        CHECK(swapped.dW_dlambda1 == Approx(w.dW_dlambda2).epsilon(1e-14));
        // Central differences with h = 1e-5: truncation h^2 W'''/6 ~ 1e-10 and round-off eps W / h ~ 1e-11,
        // both far below the 1e-8 relative tolerance.
        const double h = 1e-5;
        const double d1 = (m->energy_density(l1 + h, l2).W - m->energy_density(l1 - h, l2).W) / (2.0 * h);
        const double d2 = (m->energy_density(l1, l2 + h).W - m->energy_density(l1, l2 - h).W) / (2.0 * h);
        CHECK(w.dW_dlambda1 == Approx(d1).epsilon(1e-8));
        CHECK(w.dW_dlambda2 == Approx(d2).epsilon(1e-8));
    }
}

TEST_CASE("the linearised moduli follow from the paper's E: G_s = E/3 (NH), E/2 (SK)") {
    for (const char* name : {"neo-hookean", "neo-hookean-bb"}) {
        const auto nh = make_law(name, {.E = 3.0});
        CHECK(nh->shear_modulus() == 1.0);
        CHECK(nh->area_modulus() == 3.0);
    }
    const auto sk = make_law("skalak", {.E = 2.0, .C = 100.0});
    CHECK(sk->shear_modulus() == 1.0);
    CHECK(sk->area_modulus() == 201.0);
}

TEST_CASE("the two neo-Hookean forms agree to first order in the strain and part at large strain") {
    // Isotropic stretch l: the tension T = (1 / l) dW/dl1 is E (l^2 - 1 + 4 log l) / (3 l^2) for eq. 1 and
    // (E/3)(1 - l^-6) for Barthes-Biesel's form (docs/membrane.md, "Laws"); both 2 E e + O(e^2) at l = 1 + e.
    const auto eq1 = make_law("neo-hookean", {.E = 1.0});
    const auto bb = make_law("neo-hookean-bb", {.E = 1.0});
    const auto tension = [](const MembraneLaw& m, double l) {
        return m.energy_density(l, l).dW_dlambda1 / l;
    };
    for (const double l : {1.05, 1.3, 0.9}) {
        CHECK(tension(*eq1, l) == Approx((l * l - 1.0 + 4.0 * std::log(l)) / (3.0 * l * l)).epsilon(1e-14));
        CHECK(tension(*bb, l) == Approx((1.0 - std::pow(l, -6.0)) / 3.0).epsilon(1e-14));
    }
    CHECK(tension(*bb, 1.3) == Approx(0.2643).margin(1e-4)); // against eq. 1's 0.3431: softer
    CHECK(tension(*eq1, 1.3) == Approx(0.3431).margin(1e-4));
    // First order: at e = 1e-4 both are 2 e within O(e^2) (the two forms' second-order terms differ).
    const double e = 1e-4;
    CHECK(tension(*eq1, 1.0 + e) == Approx(2.0 * e).epsilon(5.0 * e));
    CHECK(tension(*bb, 1.0 + e) == Approx(2.0 * e).epsilon(5.0 * e));
}

TEST_CASE("Barthes-Biesel's form keeps its relative accuracy at small strain and vanishes at rest") {
    // At l = 1 + u both forms are W = (2E/3)(u1^2 + u1 u2 + u2^2) + O(u^3). Written as l1^2 + l2^2 - 3 +
    // 1/J^2 the O(1) terms would cancel to an absolute error of about eps E, 1e-4 of W at u ~ 1e-6; the form
    // in u = l - 1 keeps W to O(u) = 1e-6 relative, which the 1e-5 tolerance asks for.
    const auto bb = make_law("neo-hookean-bb", {.E = 1.5});
    const double u1 = 1e-6, u2 = -4e-7;
    const StrainEnergyDensity w = bb->energy_density(1.0 + u1, 1.0 + u2);
    CHECK(w.W == Approx(2.0 * 1.5 / 3.0 * (u1 * u1 + u1 * u2 + u2 * u2)).epsilon(1e-5));
    CHECK(w.dW_dlambda1 == Approx(2.0 * 1.5 / 3.0 * (2.0 * u1 + u2)).epsilon(1e-5));
    const StrainEnergyDensity rest = bb->energy_density(1.0, 1.0);
    CHECK(rest.W == 0.0);
    CHECK(rest.dW_dlambda1 == 0.0);
}

TEST_CASE("unknown law names and bad parameters are refused naming the key") {
    CHECK_THROWS_WITH(make_law("skalac", {.E = 1.0}),
                      Contains("unknown membrane law 'skalac'; did you mean 'skalak'? allowed: neo-hookean, "
                               "neo-hookean-bb, skalak"));
    CHECK_THROWS_WITH(make_law("mooney", {.E = 1.0}), Contains("unknown membrane law 'mooney'; allowed:"));
    CHECK_THROWS_WITH(make_law("neo-hookean", {.E = -1.0}),
                      Contains("modulus 'E' must be finite and > 0, got -1"));
    CHECK_THROWS_WITH(make_law("skalak", {.E = 0.0}), Contains("'E'"));
    CHECK_THROWS_WITH(make_law("skalak", {.E = NAN}), Contains("'E'"));
    CHECK_THROWS_WITH(make_law("skalak", {.E = 1.0, .C = -2.0}),
                      Contains("area ratio 'C' must be finite and >= 0"));
    CHECK_THROWS_WITH(make_law("neo-hookean", {.E = 1.0, .C = 10.0}), Contains("'C' must be 0"));
}

TEST_CASE("a law's values for many pairs at once are its values pair by pair") {
    // energy_densities is what the finite elements call, a block of elements at a time; the laws give it
    // a vectorised loop. The same operations on the same values: equal to a few ulps (FMA contraction may
    // differ between the loops), 1e-15 relative. 37 pairs: whole vectors and a tail.
    const auto law = GENERATE(as<std::string>{}, "neo-hookean", "neo-hookean-bb", "skalak");
    const auto m = make_law(law, {.E = 1.3, .C = law == "skalak" ? 5.0 : 0.0});
    constexpr int n = 37;
    double l1[n], l2[n], W[n], dW1[n], dW2[n];
    for (int i = 0; i < n; ++i) {
        l1[i] = 0.6 + 0.037 * i;
        l2[i] = 1.5 - 0.021 * i;
    }
    m->energy_densities(n, l1, l2, W, dW1, dW2);
    for (int i = 0; i < n; ++i) {
        const StrainEnergyDensity w = m->energy_density(l1[i], l2[i]);
        CHECK(W[i] == Approx(w.W).epsilon(1e-15).margin(1e-16));
        CHECK(dW1[i] == Approx(w.dW_dlambda1).epsilon(1e-15));
        CHECK(dW2[i] == Approx(w.dW_dlambda2).epsilon(1e-15));
    }
}
