#pragma once
// What a finished run prints and leaves beside its outputs (coupler_run.cpp calls it once, after the
// participants have shut down): the time split (timing.txt), the final state against small-deformation
// theory, the motion mode (motion.txt) and the run's summary (summary.txt).

#include "step_times.hpp"

#include "capsim/coupler/capsule_diagnostics.hpp"
#include "capsim/coupler/capsule_set.hpp"
#include "capsim/coupler/case_config.hpp"
#include "capsim/coupler/derived_parameters.hpp"
#include "capsim/coupler/run_summary.hpp"

#include <filesystem>
#include <optional>
#include <span>

namespace capsim::coupler::detail {

/// Prints the report and writes its files into run_dir. A file that cannot be written, or diagnostics that
/// cannot be read back, is said on stderr and does not fail the run: the outputs themselves are complete.
void write_run_report(const std::filesystem::path& run_dir, const CaseConfig& config,
                      const DerivedParameters& derived, const StepTimes& times, const CapsuleSet& capsules,
                      std::span<const DiagnosticRow> last_rows, std::optional<ContactSummary> contact);

} // namespace capsim::coupler::detail
