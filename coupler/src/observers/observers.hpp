#pragma once
// The observers of a coupled run (run_observer.hpp), each in a file of its own in this folder; the run makes
// its list in coupler_run.cpp. Their order there is the order in which they see a step.

#include "../coupling_step.hpp"

#include "capsim/coupler/capsule_diagnostics.hpp"
#include "capsim/coupler/capsule_set.hpp"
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
/// (capsule_diagnostics.hpp), the membrane's energy, the fluid's health and the volume budget, each at the
/// state X^n at the start of step n. A run that reaches its end adds one row more, step `steps` at kt_end:
/// the state after the last node update, which no participant has seen (its energy, pressure_jump,
/// max_mach and mass_drift are NaN).
class DiagnosticRows final : public RunObserver {
public:
    /// The rows of the capsules `capsules` (which must outlive the observer), one line of every capsule's
    /// figures per row (diagnostic_columns()).
    DiagnosticRows(const CapsuleSet& capsules, RunOutputs& outputs, CouplingStep& step,
                   const DerivedParameters& derived, std::int64_t every);
    ~DiagnosticRows() override;
    DiagnosticRows(const DiagnosticRows&) = delete;
    DiagnosticRows& operator=(const DiagnosticRows&) = delete;
    bool due(std::int64_t n) const override { return n % every_ == 0 || n + 1 == steps_; }
    void after_step(const StepState& state) override;
    void serialize(StateArchive& archive) override;
    /// The newest row of each capsule (empty before the first row).
    const std::vector<DiagnosticRow>& last_rows() const { return last_rows_; }

private:
    /// The row after the last step, when the last step's nodes were moved (the outputs call it first thing
    /// when they close).
    void final_row();
    /// Every capsule's geometric figures and volume budget at the state `positions` of step n.
    std::vector<DiagnosticRow> measure(std::int64_t n, double kt, std::span<const double> positions);
    /// What the capsules do to each other and to the flow at `positions`: the contact's `stats`, the overlap
    /// and the stress of the nodal `forces` on the fluid (none: not known).
    SuspensionRow suspension_row(std::span<const double> positions, std::span<const double> forces,
                                 const membrane::ContactStats& stats) const;

    const CapsuleSet& capsules_;
    std::vector<CapsuleDiagnostics> diagnostics_; ///< one per capsule
    RunOutputs& outputs_;
    CouplingStep& step_;
    double radius_;                 ///< a, with E the pressure jump's unit a / E
    std::vector<double> modulus_E_; ///< each capsule's
    double shear_rate_;
    double viscosity_;  ///< nu of the fluid
    double box_volume_; ///< of the fluid, for the particle stress
    std::int64_t every_;
    std::int64_t steps_;
    std::vector<DiagnosticRow> last_rows_;
    std::vector<double> last_positions_; ///< X^n of the last step, to tell whether the nodes moved after it
};

/// Flushes the run's outputs every `every` steps and before checkpoints, and closes them at the end.
std::unique_ptr<RunObserver> make_output_flushes(RunOutputs& outputs, std::int64_t every);

/// The membrane surface of every capsule (vtk/membrane_<step>.vtp, one data set) every `every` steps (0:
/// never) and at the last.
std::unique_ptr<RunObserver> make_surfaces(RunOutputs& outputs, const CapsuleSet& capsules,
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
