#include "capsim/coupler/derived_parameters.hpp"

#include <catch2/catch.hpp>

using namespace capsim::coupler;

TEST_CASE("derived numbers follow DESIGN section 3 for the paper's geometry") {
    CaseConfig c;
    c.numerics.radius = 12;
    c.numerics.tau = 1.0;
    c.flow.Re = 0.05;
    c.flow.box = 10;
    c.flow.kt_end = 2.0;
    c.capsule.G = 0.05;
    const auto d = derive_parameters(c, 4098, 8192);
    CHECK(d.nx == 120);
    CHECK(d.nz == 120);
    CHECK(d.nu == Approx(1.0 / 6.0));
    CHECK(d.shear_rate == Approx(0.05 / 6.0 / 144.0));
    CHECK(d.modulus_E == Approx(d.nu * d.shear_rate * 12.0 / 0.05));
    CHECK(d.wall_speed == Approx(d.shear_rate * 60.0));
    CHECK(d.max_mach == Approx(d.wall_speed * std::sqrt(3.0)));
    CHECK(d.steps == std::llround(2.0 / d.shear_rate));
    // 8192 equilateral triangles tiling 4 pi 12^2: h = sqrt(4/sqrt(3) * 4 pi 144 / 8192) = 0.7142
    CHECK(d.mean_edge == Approx(0.7142).epsilon(1e-3));
    CHECK(d.warnings.empty());
}

TEST_CASE("risky combinations are warned about") {
    CaseConfig c;
    c.numerics.radius = 4;
    c.numerics.tau = 0.52;
    c.flow.Re = 0.5;
    c.flow.box = 5;
    const auto d = derive_parameters(c, 162, 320);
    const auto has = [&](const std::string& text) {
        for (const auto& w : d.warnings) {
            if (w.find(text) != std::string::npos) {
                return true;
            }
        }
        return false;
    };
    CHECK(has("close to 1/2"));
    CHECK(has("inertia is no longer negligible"));
    CHECK(has("confine it"));
    CHECK(has("expect errors of several per cent"));
    CHECK(has("leaks through the membrane"));
}
