#include "observers.hpp"

#include <algorithm>
#include <cmath>

namespace capsim::coupler::detail {

DiagnosticRows::DiagnosticRows(CapsuleDiagnostics diagnostics, RunOutputs& outputs, CouplingStep& step,
                               const DerivedParameters& derived, std::int64_t every)
    : diagnostics_(std::move(diagnostics))
    , outputs_(outputs)
    , step_(step)
    , radius_(derived.radius)
    , modulus_E_(derived.modulus_E)
    , shear_rate_(derived.shear_rate)
    , every_(every)
    , steps_(derived.steps) {
    outputs_.set_before_close([this] { final_row(); });
}

DiagnosticRows::~DiagnosticRows() {
    outputs_.set_before_close({});
}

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
    if (state.last) {
        last_positions_.assign(state.positions.begin(), state.positions.end());
    }
}

void DiagnosticRows::final_row() {
    const std::span<const double> positions = step_.positions();
    // Only after the last step's node update: a run stopped earlier, or one that failed in its last step
    // before the nodes moved, ends with the row of its last state seen.
    if (last_positions_.empty() ||
        std::equal(positions.begin(), positions.end(), last_positions_.begin(), last_positions_.end()) ||
        !std::all_of(positions.begin(), positions.end(), [](double x) { return std::isfinite(x); })) {
        return;
    }
    last_positions_.clear();
    DiagnosticRow row = diagnostics_.measure(steps_, static_cast<double>(steps_) * shear_rate_, positions);
    row.energy = row.max_mach = row.mass_drift = row.pressure_jump = std::nan("");
    VolumeBudget& volume = step_.volume();
    row.volume_flux = volume.flux();
    row.volume_correction = volume.correction();
    outputs_.append(row);
    last_row_ = row;
}

} // namespace capsim::coupler::detail
