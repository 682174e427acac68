#pragma once
// The observers of a coupled run (run_observer.hpp), each in a file of its own in this folder; the run makes
// its list in coupler_run.cpp. Their order there is the order in which they see a step.

#include "../coupling_step.hpp"

#include "capsim/coupler/capsule_diagnostics.hpp"
#include "capsim/coupler/derived_parameters.hpp"
#include "capsim/coupler/progress.hpp"
#include "capsim/coupler/run_observer.hpp"
#include "capsim/coupler/run_outputs.hpp"
#include "capsim/membrane/mesh.hpp"
#include "capsim/protocol/session.hpp"
#include "capsim/recording/exchange_recording.hpp"

#include <memory>
#include <optional>

namespace capsim::coupler::detail {

/// Stops the run when the fluid's Mach number passes max_mach_allowed: BGK's compressibility error grows as
/// Ma^2 (docs/fluid.md). `wall_mach` is the walls' Mach number, which the message compares it with.
std::unique_ptr<RunObserver> make_mach_guard(double wall_mach);

/// The rows of diagnostics.h5 and diagnostics.csv, every `every` steps and at the last: the capsule's shape
/// (capsule_diagnostics.hpp), the membrane's energy, the fluid's health and the volume budget.
class DiagnosticRows final : public RunObserver {
public:
    DiagnosticRows(CapsuleDiagnostics diagnostics, RunOutputs& outputs, CouplingStep& step,
                   const DerivedParameters& derived, std::int64_t every);
    bool due(std::int64_t n) const override { return n % every_ == 0 || n + 1 == steps_; }
    void after_step(const StepState& state) override;
    void serialize(StateArchive& archive) override { diagnostics_.serialize(archive); }
    /// The newest row, if any was written.
    const std::optional<DiagnosticRow>& last_row() const { return last_row_; }

private:
    CapsuleDiagnostics diagnostics_;
    RunOutputs& outputs_;
    CouplingStep& step_;
    double radius_; ///< a, with E the pressure jump's unit a / E
    double modulus_E_;
    std::int64_t every_;
    std::int64_t steps_;
    std::optional<DiagnosticRow> last_row_;
};

/// Flushes the run's outputs every `every` steps and before checkpoints, and closes them at the end.
std::unique_ptr<RunObserver> make_output_flushes(RunOutputs& outputs, std::int64_t every);

/// The membrane surface (vtk/membrane_<step>.vtp) every `every` steps (0: never) and at the last.
std::unique_ptr<RunObserver> make_surfaces(RunOutputs& outputs, const membrane::TriangleMesh& reference,
                                           std::int64_t every, std::int64_t steps);

/// The fluid's fields after every `every`-th step and the last (an `output` request to the fluid), each
/// file added to the .pvd series at its kt.
std::unique_ptr<RunObserver> make_fluid_fields(RunOutputs& outputs, protocol::ParticipantLink& fluid,
                                               std::int64_t every, std::int64_t steps, double shear_rate);

/// The progress line, from the newest diagnostic row.
std::unique_ptr<RunObserver> make_progress(Progress progress, const DiagnosticRows& rows);

/// The exchange recording's flushes before checkpoints and its close at the end.
std::unique_ptr<RunObserver> make_recording_flushes(recording::ExchangeRecording& recording);

} // namespace capsim::coupler::detail
