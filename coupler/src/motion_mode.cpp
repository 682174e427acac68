// The motion-mode classifier (motion_mode.hpp): window after the transient, flips counted as downward
// crossings of -pi/2 - m pi, turning points of theta with a hysteresis, then the decision table of the
// header.

#include "capsim/coupler/motion_mode.hpp"

#include "capsim/core/angles.hpp"
#include "capsim/core/error.hpp"
#include "capsim/coupler/steadiness.hpp"
#include "capsim/io/hdf5.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <tuple>
#include <vector>

namespace capsim::coupler {

namespace {

constexpr double pi = std::numbers::pi;

/// theta modulo pi in [-pi/2, pi/2).
double reduced(double theta) {
    return theta - pi * std::floor((theta + 0.5 * pi) / pi);
}

/// Mean and half the range of values[first..].
std::pair<double, double> mean_and_amplitude(std::span<const double> values) {
    double sum = 0.0;
    for (double v : values) {
        sum += v;
    }
    const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
    return {sum / static_cast<double>(values.size()), 0.5 * (*hi - *lo)};
}

struct TurningPoint {
    double kt;
    bool maximum;
};

/// Turning points of theta: a running extreme becomes one when theta has come back from it by more than
/// `hysteresis` (so that noise below it makes none).
std::vector<TurningPoint> turning_points(std::span<const double> kt, std::span<const double> theta,
                                         double hysteresis) {
    std::vector<TurningPoint> points;
    int direction = 0;
    double extreme = theta[0];
    std::size_t at = 0;
    for (std::size_t i = 1; i < theta.size(); ++i) {
        const double t = theta[i];
        if (direction == 0) {
            if (std::abs(t - extreme) > hysteresis) {
                direction = t > extreme ? 1 : -1;
                extreme = t;
                at = i;
            }
        } else if ((direction > 0 && t > extreme) || (direction < 0 && t < extreme)) {
            extreme = t;
            at = i;
        } else if (std::abs(t - extreme) > hysteresis) {
            points.push_back({kt[at], direction > 0});
            direction = -direction;
            extreme = t;
            at = i;
        }
    }
    return points;
}

/// Mean spacing in kt of successive maxima (or minima, whichever there are more of); 0 below two.
double oscillation_period(const std::vector<TurningPoint>& points) {
    double best = 0.0;
    int best_count = 0;
    for (bool maximum : {true, false}) {
        std::vector<double> at;
        for (const TurningPoint& p : points) {
            if (p.maximum == maximum) {
                at.push_back(p.kt);
            }
        }
        const int count = static_cast<int>(at.size());
        if (count >= 2 && count > best_count) {
            best = (at.back() - at.front()) / (count - 1);
            best_count = count;
        }
    }
    return best;
}

} // namespace

std::string motion_mode_name(MotionMode mode) {
    switch (mode) {
    case MotionMode::steady_tank_treading:
        return "steady tank-treading";
    case MotionMode::swinging:
        return "swinging";
    case MotionMode::tumbling:
        return "tumbling";
    case MotionMode::intermittent:
        return "intermittent";
    case MotionMode::unsteady_tank_treading:
        return "tank-treading, not steady";
    case MotionMode::undetermined:
        break;
    }
    return "undetermined";
}

MotionEvidence classify_motion(std::span<const double> kt, std::span<const double> D,
                               std::span<const double> theta, const MotionSettings& settings) {
    CAPSIM_VERIFY(kt.size() == D.size() && kt.size() == theta.size(),
                  "classify_motion got " << kt.size() << " kt, " << D.size() << " D and " << theta.size()
                                         << " theta values; they are rows of one table");
    MotionEvidence ev;
    std::ostringstream note;
    if (kt.size() < 2) {
        ev.note = "fewer than two diagnostics rows";
        return ev;
    }
    const double start = kt.front() + settings.transient_fraction * (kt.back() - kt.front());
    const auto first = static_cast<std::size_t>(std::lower_bound(kt.begin(), kt.end(), start) - kt.begin());
    const auto w_kt = kt.subspan(first);
    const auto w_D = D.subspan(first);
    const auto w_theta = theta.subspan(first);
    ev.rows = static_cast<int>(w_kt.size());
    ev.kt_from = w_kt.empty() ? kt.back() : w_kt.front();
    ev.kt_to = kt.back();
    constexpr int min_rows = 8;
    if (ev.rows < min_rows) {
        note << "only " << ev.rows << " diagnostics rows after the transient (kt >= " << start
             << "); at least " << min_rows << " are needed";
        ev.note = note.str();
        return ev;
    }
    std::tie(ev.mean_D, ev.amplitude_D) = mean_and_amplitude(w_D);

    // Flips: theta passing the next level -pi/2 - m pi below its start by more than the hysteresis.
    const double h = settings.steady_theta_amplitude;
    double boundary = pi * std::floor((w_theta[0] + 0.5 * pi) / pi) - 0.5 * pi;
    std::vector<double> flip_kt;
    for (std::size_t i = 0; i < w_theta.size(); ++i) {
        while (w_theta[i] < boundary - h) {
            flip_kt.push_back(w_kt[i]);
            boundary -= pi;
        }
    }
    ev.flips = static_cast<int>(flip_kt.size());
    std::vector<double> modulo(w_theta.begin(), w_theta.end());
    if (ev.flips > 0) {
        std::transform(modulo.begin(), modulo.end(), modulo.begin(), reduced);
    }
    std::tie(ev.mean_theta, ev.amplitude_theta) = mean_and_amplitude(modulo);
    const std::vector<TurningPoint> points = turning_points(w_kt, w_theta, h);
    ev.reversals = static_cast<int>(points.size());

    const double window = ev.kt_to - ev.kt_from;
    if (ev.flips >= 1 && ev.reversals >= 2) {
        ev.mode = MotionMode::intermittent;
        note << ev.flips << " flips and " << ev.reversals << " turning points of theta in kt " << ev.kt_from
             << " .. " << ev.kt_to;
    } else if (ev.flips >= 2) {
        ev.mode = MotionMode::tumbling;
        ev.period_kt = (flip_kt.back() - flip_kt.front()) / (ev.flips - 1);
        note << ev.flips << " flips in kt " << ev.kt_from << " .. " << ev.kt_to
             << ", theta never turning back";
    } else if (ev.flips == 1) {
        note << "one flip in kt " << ev.kt_from << " .. " << ev.kt_to
             << ": run longer to tell tumbling from intermittent motion";
    } else if (ev.amplitude_theta <= h &&
               ev.amplitude_D <= settings.steady_D_amplitude * std::abs(ev.mean_D)) {
        ev.mode = MotionMode::steady_tank_treading;
        note << "theta within +-" << degrees(ev.amplitude_theta) << " deg and D within +-"
             << 100.0 * ev.amplitude_D / std::abs(ev.mean_D) << "% over kt " << ev.kt_from << " .. "
             << ev.kt_to;
    } else {
        ev.period_kt = oscillation_period(points);
        const double cycles = ev.period_kt > 0.0 ? window / ev.period_kt : 0.0;
        if (ev.period_kt > 0.0 && cycles >= settings.min_cycles) {
            ev.mode = MotionMode::swinging;
            note << cycles << " oscillations of theta (+-" << degrees(ev.amplitude_theta) << " deg) in kt "
                 << ev.kt_from << " .. " << ev.kt_to;
        } else {
            ev.period_kt = 0.0;
            note << "theta varies by +-" << degrees(ev.amplitude_theta) << " deg and D by +-"
                 << 100.0 * ev.amplitude_D / std::abs(ev.mean_D) << "% with " << ev.reversals
                 << " turning points in kt " << ev.kt_from << " .. " << ev.kt_to << ": fewer than "
                 << settings.min_cycles << " oscillations, or still drifting; run longer";
        }
    }
    ev.note = note.str();
    return ev;
}

std::string describe(const MotionEvidence& ev) {
    std::ostringstream out;
    out << "mode: " << motion_mode_name(ev.mode) << "\n"
        << "window: kt " << ev.kt_from << " .. " << ev.kt_to << " (" << ev.rows << " rows)\n"
        << "D: mean " << ev.mean_D << ", amplitude " << ev.amplitude_D << "\n"
        << "theta: mean " << degrees(ev.mean_theta) << " deg, amplitude " << degrees(ev.amplitude_theta)
        << " deg\n"
        << "flips: " << ev.flips << "\n"
        << "turning points: " << ev.reversals << "\n"
        << "period (kt): " << ev.period_kt << "\n"
        << "note: " << ev.note << "\n";
    return out.str();
}

MotionEvidence classify_run(const std::string& diagnostics_h5, const MotionSettings& settings) {
    const io::TimeSeriesTable table = io::read_hdf5_time_series(diagnostics_h5);
    const auto kt = table.column("kt");
    const MotionEvidence motion = classify_motion(kt, table.column("D"), table.column("theta"), settings);
    // A file of the four columns alone (another program's, or a run that wrote nothing else) is classified
    // by its shape; capsim's own diagnostics always hold the membrane's columns too.
    if (!table.has_column("energy") || !table.has_column("max_area_change")) {
        return motion;
    }
    // Diagnostics written before the roughness existed have none: judged by the energy and the mesh.
    return with_steadiness(motion,
                           judge_steadiness(kt, table.column("energy"), table.column("max_area_change"),
                                            table.optional_column("roughness"), motion));
}

} // namespace capsim::coupler
