#include "run_report.hpp"

#include "capsim/core/angles.hpp"
#include "capsim/coupler/run_summary.hpp"
#include "capsim/io/text_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

namespace capsim::coupler::detail {

namespace fs = std::filesystem;

namespace {

std::string theory_line(const CapsuleConfig& c) {
    const auto D = small_deformation_D(c);
    if (!D) {
        return {};
    }
    char text[256];
    std::snprintf(text, sizeof text,
                  "small-deformation theory (Barthes-Biesel & Rallison): D = %.4f, theta -> 45 deg as G -> 0",
                  *D);
    return text;
}

/// Writes a file of the report; a failure is said and the report goes on.
void write_report_file(const fs::path& path, const std::string& text) {
    try {
        io::write_text_file(path.string(), text);
    } catch (const std::exception& e) {
        std::cerr << "capsim-coupler: " << e.what() << '\n';
    }
}

} // namespace

void write_run_report(const fs::path& run_dir, const CaseConfig& config, const DerivedParameters& derived,
                      const StepTimes& times, const CapsuleSet& capsules,
                      std::span<const DiagnosticRow> last_rows, std::optional<ContactSummary> contact) {
    std::cout << times.report() << '\n';
    write_report_file(run_dir / "timing.txt", times.report() + "\n");
    for (std::size_t c = 0; c < last_rows.size(); ++c) {
        const DiagnosticRow& row = last_rows[c];
        char text[256];
        std::snprintf(text, sizeof text,
                      "final: kt = %.4f, D = %.4f (ellipsoid), %.4f (profile); theta = %.2f deg", row.kt,
                      row.taylor_D, row.profile_D, degrees(row.inclination));
        std::cout << (last_rows.size() > 1 ? capsules.name(c) + " " : std::string()) << text << '\n';
        if (const auto theory = theory_line(config.capsule_list()[c]); !theory.empty()) {
            std::cout << theory << '\n';
        }
    }
    // The motion mode of the run (motion_mode.hpp) to motion.txt, and the run's summary to summary.txt and
    // summary.json (run_summary.hpp); a failure here does not fail the run.
    try {
        RunTiming timing;
        timing.steps = times.steps;
        timing.seconds = times.total();
        timing.membrane_seconds = times.membrane;
        timing.fluid_seconds = times.fluid;
        timing.exchange_seconds = times.exchange;
        timing.coupler_seconds = times.coupler;
        timing.node_updates_per_step = derived.lattice_updates();
        timing.text = times.report();
        RunSummary summary = summarize_run(run_dir / "diagnostics.h5", config, timing);
        summary.contact = contact;
        std::string motion;
        for (const CapsuleSummary& capsule : summary.capsules) {
            motion += (summary.capsules.size() > 1 ? capsule.name + ": " : std::string()) +
                      describe(capsule.motion);
        }
        write_report_file(run_dir / "motion.txt", motion);
        std::cout << "motion " << motion.substr(0, motion.find('\n')) << " (motion.txt)\n";
        write_report_file(run_dir / "summary.txt", describe(summary));
        write_report_file(run_dir / "summary.json", to_json(summary));
    } catch (const std::exception& e) {
        std::cerr << "capsim-coupler: no motion mode or summary: " << e.what() << '\n';
    }
}

} // namespace capsim::coupler::detail
