// The D3Q19 lattice (eq. 9, weights of eq. 11) and the moments of the equilibrium (eqs. 10-11).

#include "capsim/fluid/lattice.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace capsim::fluid;

namespace {
double kd(int a, int b) {
    return a == b ? 1.0 : 0.0;
}
} // namespace

TEST_CASE("D3Q19 weights and velocities have the isotropic moments up to fourth order") {
    // Sums of 19 terms of size <= 1: round-off is a few 1e-16.
    const double tol = 1e-15;
    double sum = 0.0;
    for (int i = 0; i < d3q19::Q; ++i) {
        sum += d3q19::w[i];
        for (int a = 0; a < 3; ++a) {
            CHECK(d3q19::e[d3q19::opposite[i]][a] == -d3q19::e[i][a]);
        }
    }
    CHECK(sum == Approx(1.0).margin(tol));
    for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) {
            double m1 = 0.0;
            double m2 = 0.0;
            for (int i = 0; i < d3q19::Q; ++i) {
                m1 += d3q19::w[i] * d3q19::e[i][a];
                m2 += d3q19::w[i] * d3q19::e[i][a] * d3q19::e[i][b];
            }
            CHECK(m1 == Approx(0.0).margin(tol));
            CHECK(m2 == Approx(d3q19::cs2 * kd(a, b)).margin(tol));
            for (int c = 0; c < 3; ++c) {
                for (int d = 0; d < 3; ++d) {
                    double m4 = 0.0;
                    for (int i = 0; i < d3q19::Q; ++i) {
                        m4 += d3q19::w[i] * d3q19::e[i][a] * d3q19::e[i][b] * d3q19::e[i][c] * d3q19::e[i][d];
                    }
                    const double iso = d3q19::cs2 * d3q19::cs2 *
                                       (kd(a, b) * kd(c, d) + kd(a, c) * kd(b, d) + kd(a, d) * kd(b, c));
                    CHECK(m4 == Approx(iso).margin(tol));
                }
            }
        }
    }
}

TEST_CASE("Equilibrium has rho, rho u and Pi = rho u u + c_s^2 rho I exactly (to round-off)") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> rho_of(0.8, 1.2);
    std::uniform_real_distribution<double> u_of(-0.15, 0.15);
    // Moments are sums of 19 terms of size ~ w rho <= 0.4: a few ulps of 1.
    const double tol = 2e-15;
    for (int trial = 0; trial < 200; ++trial) {
        const double rho = rho_of(rng);
        const std::array<double, 3> u{u_of(rng), u_of(rng), u_of(rng)};
        const auto feq = d3q19::equilibrium(rho, u);
        double m0 = 0.0;
        std::array<double, 3> m1{};
        std::array<std::array<double, 3>, 3> m2{};
        for (int i = 0; i < d3q19::Q; ++i) {
            m0 += feq[i];
            for (int a = 0; a < 3; ++a) {
                m1[a] += d3q19::e[i][a] * feq[i];
                for (int b = 0; b < 3; ++b) {
                    m2[a][b] += d3q19::e[i][a] * d3q19::e[i][b] * feq[i];
                }
            }
        }
        CHECK(m0 == Approx(rho).margin(tol));
        for (int a = 0; a < 3; ++a) {
            CHECK(m1[a] == Approx(rho * u[a]).margin(tol));
            for (int b = 0; b < 3; ++b) {
                CHECK(m2[a][b] == Approx(rho * u[a] * u[b] + d3q19::cs2 * rho * kd(a, b)).margin(tol));
            }
        }
    }
}
