#include "capsim/coupler/steadiness.hpp"

#include <cmath>
#include <cstdio>

namespace capsim::coupler {

namespace {

struct HalfMeans {
    double early = 0.0, late = 0.0;
    int early_rows = 0, late_rows = 0;
};

/// Means of the finite values over [from, middle) and [middle, to].
HalfMeans half_means(std::span<const double> kt, std::span<const double> values, double from, double middle,
                     double to) {
    HalfMeans m;
    const std::size_t n = std::min(kt.size(), values.size());
    for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(values[i]) || kt[i] < from || kt[i] > to) {
            continue;
        }
        if (kt[i] < middle) {
            m.early += values[i];
            ++m.early_rows;
        } else {
            m.late += values[i];
            ++m.late_rows;
        }
    }
    m.early = m.early_rows > 0 ? m.early / m.early_rows : 0.0;
    m.late = m.late_rows > 0 ? m.late / m.late_rows : 0.0;
    return m;
}

std::string percent(double fraction) {
    char text[32];
    std::snprintf(text, sizeof text, "%+.3g%%", 100.0 * fraction);
    return text;
}

} // namespace

Trend measure_trend(std::span<const double> kt, std::span<const double> values, const MotionEvidence& motion,
                    const TrendSettings& settings) {
    Trend t;
    t.limit = settings.rate_limit;
    const double window = motion.kt_to - motion.kt_from;
    if (!(window > 0.0)) {
        t.note = "no window after the transient";
        return t;
    }
    t.kt_to = motion.kt_to;
    if (motion.period_kt > 0.0) {
        t.periods = 2 * static_cast<int>(std::floor(window / motion.period_kt / 2.0));
        if (t.periods < 2) {
            t.note = "the window holds fewer than two of the motion's periods";
            return t;
        }
        t.kt_from = t.kt_to - t.periods * motion.period_kt;
    } else {
        t.kt_from = t.kt_to - 0.5 * window;
    }
    const double middle = 0.5 * (t.kt_from + t.kt_to);
    const HalfMeans m = half_means(kt, values, t.kt_from, middle, t.kt_to);
    if (m.early_rows < settings.min_rows || m.late_rows < settings.min_rows) {
        char text[160];
        std::snprintf(text, sizeof text, "%d and %d rows with a value in the halves of kt %.4g .. %.4g",
                      m.early_rows, m.late_rows, t.kt_from, t.kt_to);
        t.note = text;
        return t;
    }
    t.judged = true;
    t.early = m.early;
    t.late = m.late;
    const double mean = 0.5 * (std::abs(m.early) + std::abs(m.late));
    const double centres = middle - t.kt_from;
    // A membrane without forces (a replayed zero-force stand-in) has no energy, a rigid one no roughness:
    // nothing changes.
    t.rate = mean > settings.negligible ? (m.late - m.early) / (mean * centres) : 0.0;
    t.changing = !(std::abs(t.rate) <= settings.rate_limit);
    return t;
}

Steadiness judge_steadiness(std::span<const double> kt, std::span<const double> energy,
                            std::span<const double> max_area_change, std::span<const double> roughness,
                            const MotionEvidence& motion) {
    Steadiness s;
    s.energy = measure_trend(kt, energy, motion, energy_trend_settings);
    if (roughness.empty()) {
        s.roughness.limit = roughness_trend_settings.rate_limit;
        s.roughness.note = "no roughness in the diagnostics";
    } else {
        s.roughness = measure_trend(kt, roughness, motion, roughness_trend_settings);
    }
    s.mesh = measure_mesh_drift(kt, max_area_change);
    s.judged = s.energy.judged;
    s.steady = s.judged && !s.energy.changing && !s.roughness.changing && !s.mesh.distorting;
    return s;
}

namespace {

/// A trend's figure: "the elastic energy changes +1.0% per unit kt over kt a .. b (limit 0.5%)".
std::string trend_text(const char* what, const Trend& t) {
    const std::string periods = t.periods > 0 ? ", " + std::to_string(t.periods) + " periods" : "";
    char text[256];
    std::snprintf(text, sizeof text, "%s changes %s per unit kt over kt %.4g .. %.4g (limit %s%s)", what,
                  percent(t.rate).c_str(), t.kt_from, t.kt_to, percent(t.limit).substr(1).c_str(),
                  periods.c_str());
    return text;
}

constexpr const char* energy_name = "the elastic energy";
constexpr const char* roughness_name = "the roughness";

/// Why a judged run is not steady: the energy's figure, the roughness's, the mesh's distortion, or several.
std::string unsteady_reasons(const Steadiness& s) {
    std::string out;
    const auto add = [&out](const std::string& reason) { out += (out.empty() ? "" : "; ") + reason; };
    if (s.energy.changing) {
        add(trend_text(energy_name, s.energy));
    }
    if (s.roughness.changing) {
        add(trend_text(roughness_name, s.roughness));
    }
    if (s.mesh.distorting) {
        add("the mesh distorts");
    }
    return out;
}

} // namespace

MotionEvidence with_steadiness(MotionEvidence motion, const Steadiness& s) {
    if (motion.mode == MotionMode::steady_tank_treading && s.judged && !s.steady) {
        motion.mode = MotionMode::unsteady_tank_treading;
        motion.note += "; but " + unsteady_reasons(s);
    }
    return motion;
}

std::string describe(const Steadiness& s) {
    if (!s.judged) {
        return "steadiness: not judged (" + s.energy.note + ")";
    }
    if (s.steady) {
        const std::string roughness = s.roughness.judged ? trend_text(roughness_name, s.roughness)
                                                         : "roughness not judged (" + s.roughness.note + ")";
        return "steadiness: steady: " + trend_text(energy_name, s.energy) + "; " + roughness +
               "; the mesh does not distort";
    }
    return "steadiness: not steady: " + unsteady_reasons(s);
}

} // namespace capsim::coupler
