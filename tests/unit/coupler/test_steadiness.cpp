// The verdict on steadiness (steadiness.hpp) on synthetic runs: a shape that looks steady while the elastic
// energy keeps rising, or while the roughness grows, is "not steady" in the classifier, the summary's text
// and summary.json; a swinging capsule's oscillating energy is steady when its cycles repeat and not when
// they grow; a flat energy and a run too short to judge say so; diagnostics without a roughness are judged
// by the energy and the mesh.

#include "capsim/core/temporary_folder.hpp"
#include "capsim/coupler/capsule_diagnostics.hpp"
#include "capsim/coupler/run_summary.hpp"
#include "capsim/coupler/steadiness.hpp"
#include "capsim/io/hdf5.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

using namespace capsim::coupler;

namespace {

constexpr double pi = std::numbers::pi;
using Curve = std::function<double(double)>;

struct Rows {
    std::vector<double> kt, D, theta, energy, max_area_change, roughness;
};

const Curve flat_roughness = [](double) { return 0.4; };

Rows sample(double kt_end, double dkt, const Curve& D, const Curve& theta, const Curve& energy,
            const Curve& area, const Curve& roughness = flat_roughness) {
    Rows r;
    for (double t = 0.0; t <= kt_end + 1e-12; t += dkt) {
        r.kt.push_back(t);
        r.D.push_back(D(t));
        r.theta.push_back(theta(t));
        r.energy.push_back(energy(t));
        r.max_area_change.push_back(area(t));
        r.roughness.push_back(roughness(t));
    }
    return r;
}

Steadiness verdict(const Rows& r, MotionEvidence* motion_out = nullptr) {
    const MotionEvidence motion = classify_motion(r.kt, r.D, r.theta);
    const Steadiness s = judge_steadiness(r.kt, r.energy, r.max_area_change, r.roughness, motion);
    if (motion_out != nullptr) {
        *motion_out = with_steadiness(motion, s);
    }
    return s;
}

const Curve flat_D = [](double) { return 0.28; };
const Curve flat_theta = [](double) { return 0.5; };
const Curve flat_area = [](double) { return 0.1; };

} // namespace

TEST_CASE("a steady shape whose elastic energy keeps rising is not steady") {
    // The paper's sphere at G = 0.025: D within 0.5% while the energy rises 4% per unit kt.
    const Rows r = sample(
        8, 0.01, [](double t) { return 0.16 * (1 + 0.0005 * t); }, flat_theta,
        [](double t) { return 0.01 * (1 + 0.04 * t); }, flat_area);
    MotionEvidence motion;
    const Steadiness s = verdict(r, &motion);
    REQUIRE(s.judged);
    CHECK(s.energy.kt_from == Approx(6).margin(0.01)); // the last half of the window kt 4 .. 8
    CHECK(s.energy.kt_to == Approx(8));
    // Means over kt 6..7 and 7..8 of a straight line: (E(7.5) - E(6.5)) / mean / 1 kt.
    CHECK(s.energy.rate == Approx(0.04 / (1 + 0.04 * 7)).epsilon(0.01));
    CHECK(s.energy.changing);
    CHECK_FALSE(s.steady);
    CHECK(motion.mode == MotionMode::unsteady_tank_treading);
    CHECK(motion_mode_name(motion.mode) == "tank-treading, not steady");
    CHECK(motion.note.find("elastic energy changes +3.1") != std::string::npos);
    CHECK(describe(s).rfind("steadiness: not steady: the elastic energy changes +3.1", 0) == 0);
}

TEST_CASE("a flat energy is steady, a falling one is not, a short run is not judged") {
    const Rows flat = sample(
        8, 0.01, flat_D, flat_theta, [](double t) { return 0.01 * (1 + 0.002 * std::sin(5 * t)); },
        flat_area);
    MotionEvidence motion;
    const Steadiness s = verdict(flat, &motion);
    CHECK(s.steady);
    CHECK(std::abs(s.energy.rate) < 0.005);
    CHECK(motion.mode == MotionMode::steady_tank_treading);
    CHECK(describe(s).rfind("steadiness: steady:", 0) == 0);

    // A relaxing membrane loses energy: that is not steady either.
    const Rows falling = sample(
        8, 0.01, flat_D, flat_theta, [](double t) { return 0.01 * (1 - 0.02 * t); }, flat_area);
    CHECK(verdict(falling).energy.changing);

    const Rows shortrun = sample(0.05, 0.01, flat_D, flat_theta, flat_D, flat_area);
    const Steadiness none = verdict(shortrun);
    CHECK_FALSE(none.judged);
    CHECK_FALSE(none.steady);
    CHECK(describe(none).rfind("steadiness: not judged", 0) == 0);
}

TEST_CASE("a steady shape and energy whose roughness grows is not steady; without a roughness, not judged") {
    // The bending-free sphere at a/dx_f = 24: D, the energy and the mesh settled while wrinkles grow, the
    // roughness from 0.44 to 1.0 degrees over kt 2 to 4, +63% per kt over kt 3 to 4 (docs/validation.md,
    // "The grid study with bending"); here +11% per kt, just above the limit.
    const Curve flat_energy = [](double) { return 0.01; };
    const Rows wrinkling = sample(8, 0.01, flat_D, flat_theta, flat_energy, flat_area,
                                  [](double t) { return 0.4 * (1 + 0.5 * t); });
    MotionEvidence motion;
    const Steadiness s = verdict(wrinkling, &motion);
    REQUIRE(s.judged);
    CHECK_FALSE(s.energy.changing);
    CHECK(s.roughness.judged);
    CHECK(s.roughness.rate == Approx(0.5 / (1 + 0.5 * 7)).epsilon(0.01)); // as the energy's straight line
    CHECK(s.roughness.changing);
    CHECK_FALSE(s.steady);
    CHECK(motion.mode == MotionMode::unsteady_tank_treading);
    CHECK(describe(s).rfind("steadiness: not steady: the roughness changes +11.", 0) == 0);
    CHECK(describe(s).find("per unit kt over kt 6 .. 8 (limit 10%)") != std::string::npos);

    // A roughness that creeps 4% per kt (the sphere at a/dx_f = 8 on the paper's mesh measured +3.8%):
    // steady.
    const Rows creeping = sample(8, 0.01, flat_D, flat_theta, flat_energy, flat_area,
                                 [](double t) { return 0.4 * (1 + 0.04 * t); });
    const Steadiness calm = verdict(creeping);
    CHECK(calm.steady);
    CHECK(describe(calm).find("; the roughness changes +3.1") != std::string::npos);

    // Round-off on a rigidly moving shape, 1e-12 degrees doubling each kt, is no roughness.
    const Rows rigid = sample(8, 0.01, flat_D, flat_theta, flat_energy, flat_area,
                              [](double t) { return 1e-12 * std::exp2(t); });
    CHECK(verdict(rigid).roughness.rate == 0.0);
    CHECK(verdict(rigid).steady);

    // Diagnostics written before the roughness existed: judged by the energy and the mesh, and said so.
    const MotionEvidence classified = classify_motion(wrinkling.kt, wrinkling.D, wrinkling.theta);
    const Steadiness old =
        judge_steadiness(wrinkling.kt, wrinkling.energy, wrinkling.max_area_change, {}, classified);
    CHECK(old.steady);
    CHECK_FALSE(old.roughness.judged);
    CHECK(describe(old).find("roughness not judged (no roughness in the diagnostics)") != std::string::npos);
}

TEST_CASE("a swinging capsule's energy is judged over whole periods") {
    // theta swings with period 3 (paper Fig. 8); the energy oscillates by 30% at twice the frequency.
    const Curve theta = [](double t) { return 0.3 + 0.08 * std::sin(2 * pi * t / 3); };
    const Curve D = [](double t) { return 0.1 + 0.02 * std::cos(4 * pi * t / 3); };
    const Curve area = [](double t) { return 0.25 + 0.1 * std::sin(2 * pi * t / 3); };
    // The roughness follows the swing, by a third of itself.
    const Rows repeating = sample(
        40, 0.01, D, theta, [](double t) { return 0.02 * (1 + 0.3 * std::cos(4 * pi * t / 3)); }, area,
        [](double t) { return 0.5 * (1 + 0.3 * std::sin(2 * pi * t / 3)); });
    MotionEvidence motion;
    const Steadiness s = verdict(repeating, &motion);
    REQUIRE(motion.mode == MotionMode::swinging);
    REQUIRE(s.judged);
    CHECK(s.energy.periods == 6); // 20 kt of window hold 6 whole periods of 3
    CHECK(std::abs(s.energy.rate) < 1e-3);
    CHECK(s.steady);
    CHECK(s.roughness.periods == 6);

    // The same swing with an energy growing 2% per unit kt: not steady, and still swinging.
    const Rows growing = sample(
        40, 0.01, D, theta,
        [](double t) { return 0.02 * (1 + 0.02 * t) * (1 + 0.3 * std::cos(4 * pi * t / 3)); }, area);
    const Steadiness g = verdict(growing, &motion);
    CHECK(motion.mode == MotionMode::swinging);
    CHECK(g.energy.rate == Approx(0.02 / (1 + 0.02 * 31)).epsilon(0.05));
    CHECK_FALSE(g.steady);
}

TEST_CASE("the summary of a run whose energy grows says not steady, in its text and summary.json") {
    capsim::TemporaryFolder folder("capsim-steadiness-");
    const std::string path = folder.path() + "/diagnostics.h5";
    {
        capsim::io::Hdf5TimeSeries table(path, DiagnosticRow::columns());
        for (int step = 0; step <= 800; ++step) {
            DiagnosticRow row;
            row.step = step;
            row.kt = 0.01 * step;
            row.taylor_D = 0.16;
            row.inclination = 0.7;
            row.energy = 0.01 * (1 + 0.04 * row.kt);
            row.max_area_change = 0.1;
            row.roughness = 0.4;
            table.append(row.values());
        }
        table.close();
    }
    const RunSummary s = summarize_run(path, CaseConfig{});
    const std::string text = describe(s);
    INFO(text);
    CHECK(text.find("mode: tank-treading, not steady") != std::string::npos);
    CHECK(text.find("steadiness: not steady: the elastic energy changes +3.1") != std::string::npos);
    const std::string json = to_json(s);
    CHECK(json.find("\"steady\": false") != std::string::npos);
    CHECK(json.find("\"mode\": \"tank-treading, not steady\"") != std::string::npos);
    CHECK(json.find("\"roughness\": {\n      \"judged\": true,\n      \"changing\": false") !=
          std::string::npos);
}
