// The motion-mode classifier on synthetic D(kt), theta(kt): steady, swinging with noise, a Jeffery orbit
// (tumbling), intermittent, and runs too short or still drifting, which must say so instead of guessing.

#include "capsim/coupler/motion_mode.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

using namespace capsim::coupler;

namespace {

constexpr double pi = std::numbers::pi;

struct Signal {
    std::vector<double> kt, D, theta;
};

/// Rows every dkt from 0 to kt_end of the given D and theta, plus uniform noise of +-noise on both.
Signal sample(double kt_end, double dkt, const std::function<double(double)>& D,
              const std::function<double(double)>& theta, double noise = 0.0) {
    Signal s;
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> n(-noise, noise);
    for (double t = 0.0; t <= kt_end + 1e-12; t += dkt) {
        s.kt.push_back(t);
        s.D.push_back(D(t) + n(rng));
        s.theta.push_back(theta(t) + n(rng));
    }
    return s;
}

MotionEvidence classify(const Signal& s) {
    return classify_motion(s.kt, s.D, s.theta);
}

} // namespace

TEST_CASE("A steady capsule is steady tank-treading") {
    const Signal s = sample(
        10.0, 0.01, [](double) { return 0.28; }, [](double) { return 0.54; }, 1e-4);
    const MotionEvidence ev = classify(s);
    INFO(ev.note);
    CHECK(ev.mode == MotionMode::steady_tank_treading);
    CHECK(ev.mean_D == Approx(0.28).margin(1e-4));
    CHECK(ev.mean_theta == Approx(0.54).margin(1e-4));
    CHECK(ev.flips == 0);
    CHECK(ev.kt_from == Approx(5.0).margin(0.01)); // the second half
}

TEST_CASE("A swinging capsule is swinging, with its period and amplitudes") {
    // theta about 0.3 rad with amplitude 0.08 rad and period 3; D at twice the frequency (paper Fig. 8);
    // noise of 0.002 rad, four times below the hysteresis.
    const Signal s = sample(
        30.0, 0.01, [](double t) { return 0.1 + 0.02 * std::cos(4 * pi * t / 3); },
        [](double t) { return 0.3 + 0.08 * std::sin(2 * pi * t / 3); }, 0.002);
    const MotionEvidence ev = classify(s);
    INFO(ev.note);
    CHECK(ev.mode == MotionMode::swinging);
    CHECK(ev.period_kt == Approx(3.0).epsilon(0.02));
    CHECK(ev.amplitude_theta == Approx(0.08).margin(0.003));
    CHECK(ev.amplitude_D == Approx(0.02).margin(0.003));
    CHECK(ev.mean_theta == Approx(0.3).margin(0.01));
    CHECK(ev.flips == 0);
}

TEST_CASE("A Jeffery orbit is tumbling, a half turn per half Jeffery period") {
    // A rigid spheroid of aspect ratio r in shear (k = 1): d phi / dt = -(r^2 sin^2 phi + cos^2 phi) / (r^2
    // + 1), period T = 2 pi (r + 1/r); theta turns by pi in T / 2.
    const double r = 1.5;
    Signal s;
    double phi = 0.0;
    const double dt = 1e-3;
    for (int i = 0; i <= 60000; ++i) {
        if (i % 10 == 0) {
            s.kt.push_back(i * dt);
            s.theta.push_back(phi);
            s.D.push_back(0.2 * std::abs(std::cos(phi)));
        }
        phi -= dt * (r * r * std::sin(phi) * std::sin(phi) + std::cos(phi) * std::cos(phi)) / (r * r + 1);
    }
    const MotionEvidence ev = classify(s);
    INFO(ev.note);
    CHECK(ev.mode == MotionMode::tumbling);
    CHECK(ev.flips >= 4);
    CHECK(ev.period_kt == Approx(pi * (r + 1 / r)).epsilon(0.01));
    CHECK(ev.reversals == 0);
}

TEST_CASE("Swinging and flips in one window are intermittent") {
    // Swings about 0 (amplitude 0.4 rad, period 2) until kt = 30, then theta runs down at 0.5 per unit kt:
    // two flips by kt = 40.
    const auto swing = [](double t) { return 0.4 * std::sin(pi * t); };
    const Signal s = sample(
        40.0, 0.01, [](double) { return 0.2; },
        [&](double t) { return t < 30 ? swing(t) : swing(30) - 0.5 * (t - 30); });
    const MotionEvidence ev = classify(s);
    INFO(ev.note);
    CHECK(ev.mode == MotionMode::intermittent);
    CHECK(ev.flips == 2);
    CHECK(ev.reversals >= 2);
}

TEST_CASE("Too short a run, one flip, or a drifting shape says so instead of guessing") {
    SECTION("a handful of rows") {
        const Signal s = sample(
            0.05, 0.01, [](double) { return 0.1; }, [](double) { return 0.7; });
        const MotionEvidence ev = classify(s);
        CHECK(ev.mode == MotionMode::undetermined);
        CHECK_THAT(ev.note, Catch::Contains("diagnostics rows after the transient"));
    }
    SECTION("a single flip") {
        const Signal s = sample(
            10.0, 0.01, [](double) { return 0.1; }, [](double t) { return 0.2 - 0.3 * t; });
        const MotionEvidence ev = classify(s);
        CHECK(ev.flips == 1);
        CHECK(ev.mode == MotionMode::undetermined);
        CHECK_THAT(ev.note, Catch::Contains("one flip"));
    }
    SECTION("a shape still relaxing, less than two oscillations") {
        const Signal s = sample(
            4.0, 0.01, [](double t) { return 0.2 + 0.01 * t; }, [](double t) { return 0.6 - 0.05 * t; });
        const MotionEvidence ev = classify(s);
        CHECK(ev.mode == MotionMode::undetermined);
        CHECK_THAT(ev.note, Catch::Contains("run longer"));
    }
    SECTION("no rows at all") {
        const MotionEvidence ev = classify(Signal{});
        CHECK(ev.mode == MotionMode::undetermined);
    }
}

TEST_CASE("Mode names") {
    CHECK(motion_mode_name(MotionMode::steady_tank_treading) == "steady tank-treading");
    CHECK(motion_mode_name(MotionMode::swinging) == "swinging");
    CHECK(motion_mode_name(MotionMode::tumbling) == "tumbling");
    CHECK(motion_mode_name(MotionMode::intermittent) == "intermittent");
    CHECK(motion_mode_name(MotionMode::undetermined) == "undetermined");
}
