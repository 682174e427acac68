#include "observers.hpp"

#include <cmath>

namespace capsim::coupler::detail {

DiagnosticRows::DiagnosticRows(CapsuleDiagnostics diagnostics, RunOutputs& outputs, CouplingStep& step,
                               const DerivedParameters& derived, std::int64_t every)
    : diagnostics_(std::move(diagnostics))
    , outputs_(outputs)
    , step_(step)
    , radius_(derived.radius)
    , modulus_E_(derived.modulus_E)
    , every_(every)
    , steps_(derived.steps) {}

void DiagnosticRows::after_step(const StepState& state) {
    // The state at step n: V(X^n), and the volume budget of the steps before n.
    DiagnosticRow row = diagnostics_.measure(state.step, state.kt, state.positions);
    row.energy = state.membrane->energy.value_or(std::nan(""));
    row.max_mach = state.fluid->max_mach.value_or(std::nan(""));
    row.mass_drift = state.fluid->mass_drift.value_or(std::nan(""));
    VolumeBudget& volume = step_.volume();
    row.volume_flux = volume.flux();
    row.volume_correction = volume.correction();
    // In this order, (P a) / E: the rows of earlier builds to the last bit.
    row.pressure_jump = volume.pressure_jump(state.positions, state.membrane->forces) * radius_ / modulus_E_;
    outputs_.append(row);
    last_row_ = row;
}

} // namespace capsim::coupler::detail
