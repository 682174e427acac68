#include "capsim/coupler/run_summary.hpp"

#include "capsim/core/angles.hpp"
#include "capsim/core/json.hpp"
#include "capsim/coupler/capsule_diagnostics.hpp"
#include "capsim/io/hdf5.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace capsim::coupler {

namespace {

double largest_magnitude(std::span<const double> values) {
    double m = 0.0;
    for (double v : values) {
        m = std::max(m, std::abs(v));
    }
    return m;
}

JsonObject motion_json(const MotionEvidence& e) {
    JsonObject motion;
    motion.text("mode", motion_mode_name(e.mode))
        .numbers("window_kt", {e.kt_from, e.kt_to})
        .integer("rows", e.rows)
        .number("mean_D", e.mean_D)
        .number("amplitude_D", e.amplitude_D)
        .number("mean_theta_deg", degrees(e.mean_theta))
        .number("amplitude_theta_deg", degrees(e.amplitude_theta))
        .integer("flips", e.flips)
        .integer("reversals", e.reversals)
        .number("period_kt", e.period_kt)
        .text("note", e.note);
    return motion;
}

JsonObject mesh_json(const MeshDrift& d) {
    JsonObject mesh;
    mesh.flag("judged", d.judged)
        .flag("distorting", d.distorting)
        .numbers("early_window_kt", {d.early_from, d.early_to})
        .number("early_max_area_change", d.early)
        .numbers("late_window_kt", {d.late_from, d.late_to})
        .number("late_max_area_change", d.late)
        .number("growth_rate_per_kt", d.growth_rate);
    return mesh;
}

JsonObject trend_json(const Trend& t) {
    JsonObject trend;
    trend.flag("judged", t.judged)
        .flag("changing", t.changing)
        .numbers("window_kt", {t.kt_from, t.kt_to})
        .integer("periods", t.periods)
        .number("early_mean", t.early)
        .number("late_mean", t.late)
        .number("rate_per_kt", t.rate)
        .number("rate_limit_per_kt", t.limit)
        .text("note", t.note);
    return trend;
}

JsonObject steadiness_json(const Steadiness& s) {
    JsonObject steadiness;
    steadiness.flag("judged", s.judged)
        .flag("steady", s.steady)
        .object("energy", trend_json(s.energy))
        .object("roughness", trend_json(s.roughness));
    return steadiness;
}

JsonObject timing_json(const RunTiming& t) {
    const double per_step = 1e3 / static_cast<double>(std::max<std::int64_t>(t.steps, 1));
    JsonObject timing;
    timing.integer("steps", t.steps)
        .number("seconds", t.seconds)
        .number("ms_per_step", t.seconds * per_step)
        .number("membrane_ms", t.membrane_seconds * per_step)
        .number("fluid_ms", t.fluid_seconds * per_step)
        .number("exchange_wait_ms", t.exchange_seconds * per_step)
        .number("coupler_ms", t.coupler_seconds * per_step)
        .number("mlups", t.mlups());
    return timing;
}

} // namespace

std::optional<double> small_deformation_D(const CapsuleConfig& c) {
    if (c.shape != "sphere" || c.inflation != 0.0) { // the theory's membrane is unstressed at rest
        return std::nullopt;
    }
    return c.law == "skalak" ? c.G * 2.5 * (2 + 3 * c.C) / (1 + 2 * c.C) : 6.25 * c.G;
}

namespace {

CapsuleSummary summarize_capsule(const io::TimeSeriesTable& table, const CapsuleConfig& capsule,
                                 const std::string& name, std::size_t count) {
    const auto column = [&](const char* key) {
        return table.column(diagnostic_column_name(key, name, count));
    };
    CapsuleSummary s;
    s.name = name;
    const auto kt = table.column("kt");
    const MotionEvidence motion = classify_motion(kt, column("D"), column("theta"));
    // Diagnostics written before the roughness existed have none: judged by the energy and the mesh.
    s.steadiness =
        judge_steadiness(kt, column("energy"), column("max_area_change"),
                         table.optional_column(diagnostic_column_name("roughness", name, count)), motion);
    s.motion = with_steadiness(motion, s.steadiness);
    s.largest_area_change = largest_magnitude(column("area_change"));
    s.largest_element_area_change = largest_magnitude(column("max_area_change"));
    s.largest_volume_change = largest_magnitude(column("volume_change"));
    if (!kt.empty()) {
        const std::size_t last = kt.size() - 1;
        s.final_kt = kt[last];
        s.final_D = column("D")[last];
        s.final_profile_D = column("D_profile")[last];
        s.final_theta = column("theta")[last];
    }
    s.theory_D = small_deformation_D(capsule);
    return s;
}

} // namespace

namespace {

/// The fluid's ranks of diagnostics.h5's attributes (a file of before they were recorded: one process).
void read_fluid_ranks(const io::Hdf5Reader& file, RunSummary& s) {
    const auto numbers = file.number_attributes();
    const auto texts = file.string_attributes();
    if (numbers.contains("fluid_ranks")) {
        s.fluid_ranks = static_cast<std::int64_t>(numbers.at("fluid_ranks"));
    }
    if (texts.contains("fluid_rank_grid")) {
        long long x = 0, y = 0, z = 0; // "2 x 1 x 1", or "none"
        if (std::sscanf(texts.at("fluid_rank_grid").c_str(), "%lld x %lld x %lld", &x, &y, &z) == 3) {
            s.fluid_rank_grid = std::array<std::int64_t, 3>{x, y, z};
        } else {
            s.fluid_rank_grid.reset();
        }
    }
}

} // namespace

RunSummary summarize_run(const std::filesystem::path& diagnostics_h5, const CaseConfig& config,
                         std::optional<RunTiming> timing) {
    const io::TimeSeriesTable table = io::read_hdf5_time_series(diagnostics_h5.string());
    RunSummary s;
    // The case's name as the run had it (a run folder's case.toml is a copy, named for the folder).
    const auto texts = io::Hdf5Reader(diagnostics_h5.string()).string_attributes();
    s.case_name = texts.contains("case") ? texts.at("case") : config.name;
    const auto list = config.capsule_list();
    for (std::size_t c = 0; c < list.size(); ++c) {
        const std::string name = capsule_name(list[c], c);
        s.capsules.push_back(summarize_capsule(table, list[c], name, list.size()));
    }
    s.largest_mass_drift = largest_magnitude(table.column("mass_drift"));
    s.timing = std::move(timing);
    read_fluid_ranks(io::Hdf5Reader(diagnostics_h5.string()), s);
    return s;
}

std::string describe(const RunSummary& s) {
    std::string out = "case: " + s.case_name + "\n";
    char text[512];
    for (const CapsuleSummary& c : s.capsules) {
        if (s.capsules.size() > 1) {
            out += "capsule " + c.name + ":\n";
        }
        out += describe(c.motion);
        std::snprintf(text, sizeof text,
                      "largest area change: %.4g (whole membrane), %.4g (one element)\n"
                      "largest |volume change|: %.3g\n",
                      c.largest_area_change, c.largest_element_area_change, c.largest_volume_change);
        out += text;
        if (s.capsules.size() > 1) {
            out += describe(c.steadiness) + "\n" + describe(c.steadiness.mesh) + "\n";
        }
    }
    std::snprintf(text, sizeof text, "largest mass drift of the fluid: %.3g\n", s.largest_mass_drift);
    out += text;
    if (s.fluid_ranks > 1) {
        out += "the fluid on " + std::to_string(s.fluid_ranks) + " MPI ranks, rank grid ";
        if (const auto& g = s.fluid_rank_grid) {
            out +=
                std::to_string((*g)[0]) + " x " + std::to_string((*g)[1]) + " x " + std::to_string((*g)[2]);
        } else {
            out += "not reported";
        }
        out += "\n";
    }
    if (s.timing) {
        std::snprintf(text, sizeof text,
                      "wall time of the steps: %.1f s, %.1f MLUPS (%.0f node updates per step)\n",
                      s.timing->seconds, s.timing->mlups(), s.timing->node_updates_per_step);
        out += text;
    }
    if (s.contact) {
        const ContactSummary& c = *s.contact;
        std::snprintf(
            text, sizeof text,
            "contact: acted in %lld steps (%lld node pairs, %lld wall contacts in all), largest force "
            "%.3g, nearest pair %.3g spacings\n",
            static_cast<long long>(c.steps_acting), static_cast<long long>(c.pair_contacts),
            static_cast<long long>(c.wall_contacts), c.max_force, c.min_distance);
        out += text;
    }
    if (s.capsules.size() == 1) {
        const Steadiness& verdict = s.capsules.front().steadiness;
        out += describe(verdict) + "\n" + describe(verdict.mesh) + "\n";
    }
    if (s.timing) {
        out += s.timing->text + "\n";
    }
    return out;
}

namespace {

/// One capsule's figures in summary.json: `root` for a run of one, or an object of its own.
void capsule_json(const CapsuleSummary& s, double mass_drift, JsonObject& root) {
    root.object("motion", motion_json(s.motion));
    JsonObject steady; // the run's steady values: the means over the motion classifier's window
    steady.number("D", s.motion.mean_D).number("theta_deg", degrees(s.motion.mean_theta));
    steady.numbers("window_kt", {s.motion.kt_from, s.motion.kt_to});
    root.object("steady", steady);
    JsonObject last;
    last.number("kt", s.final_kt).number("D", s.final_D).number("profile_D", s.final_profile_D);
    last.number("theta_deg", degrees(s.final_theta));
    root.object("final", last);
    if (s.theory_D) {
        root.number("small_deformation_D", *s.theory_D);
    } else {
        root.null("small_deformation_D");
    }
    JsonObject largest;
    largest.number("area_change", s.largest_area_change)
        .number("element_area_change", s.largest_element_area_change)
        .number("volume_change", s.largest_volume_change)
        .number("mass_drift", mass_drift);
    root.object("largest", largest).object("mesh", mesh_json(s.steadiness.mesh));
    root.object("steadiness", steadiness_json(s.steadiness));
}

} // namespace

std::string to_json(const RunSummary& s) {
    JsonObject root;
    root.integer("format_version", 1).text("case", s.case_name);
    if (s.capsules.size() == 1) {
        capsule_json(s.capsules.front(), s.largest_mass_drift, root);
    } else {
        JsonObject capsules;
        for (const CapsuleSummary& c : s.capsules) {
            JsonObject one;
            capsule_json(c, s.largest_mass_drift, one);
            capsules.object(c.name, one);
        }
        root.object("capsules", capsules);
    }
    JsonObject fluid;
    fluid.integer("ranks", s.fluid_ranks);
    if (const auto& g = s.fluid_rank_grid) {
        fluid.numbers("rank_grid", {static_cast<double>((*g)[0]), static_cast<double>((*g)[1]),
                                    static_cast<double>((*g)[2])});
    } else {
        fluid.null("rank_grid");
    }
    root.object("fluid", fluid);
    if (s.timing) {
        root.object("timing", timing_json(*s.timing));
    } else {
        root.null("timing");
    }
    if (s.contact) {
        JsonObject contact;
        contact.integer("steps_acting", s.contact->steps_acting)
            .integer("pair_contacts", s.contact->pair_contacts)
            .integer("wall_contacts", s.contact->wall_contacts)
            .number("max_force", s.contact->max_force);
        if (std::isfinite(s.contact->min_distance)) {
            contact.number("min_distance", s.contact->min_distance);
        } else {
            contact.null("min_distance");
        }
        root.object("contact", contact);
    }
    return root.str() + "\n";
}

} // namespace capsim::coupler
