#include "observers.hpp"

#include <algorithm>
#include <cmath>

namespace capsim::coupler::detail {

DiagnosticRows::DiagnosticRows(const CapsuleSet& capsules, RunOutputs& outputs, CouplingStep& step,
                               const DerivedParameters& derived, std::int64_t every)
    : capsules_(capsules)
    , outputs_(outputs)
    , step_(step)
    , radius_(derived.radius)
    , shear_rate_(derived.shear_rate)
    , viscosity_(derived.nu)
    , box_volume_(static_cast<double>(derived.nx) * derived.ny * derived.nz)
    , every_(every)
    , steps_(derived.steps) {
    for (std::size_t c = 0; c < capsules.size(); ++c) {
        diagnostics_.emplace_back(capsules.mesh(c));
        modulus_E_.push_back(derived.capsules.at(c).modulus_E);
    }
    outputs_.set_before_close([this] { final_row(); });
}

DiagnosticRows::~DiagnosticRows() {
    outputs_.set_before_close({});
}

std::vector<DiagnosticRow> DiagnosticRows::measure(std::int64_t n, double kt,
                                                   std::span<const double> positions) {
    std::vector<DiagnosticRow> rows;
    for (std::size_t c = 0; c < capsules_.size(); ++c) {
        DiagnosticRow row = diagnostics_[c].measure(n, kt, capsules_.of_nodes(c, positions));
        const VolumeBudget& volume = step_.volume(c);
        row.volume_flux = volume.flux();
        row.volume_correction = volume.correction();
        rows.push_back(row);
    }
    return rows;
}

void DiagnosticRows::after_step(const StepState& state) {
    // The state at step n: V(X^n), and the volume budget of the steps before n.
    std::vector<DiagnosticRow> rows = measure(state.step, state.kt, state.positions);
    const auto& energies = state.membrane->energies;
    for (std::size_t c = 0; c < rows.size(); ++c) {
        DiagnosticRow& row = rows[c];
        // One capsule's energy is the reply's energy; several capsules' are its energies, if it sends them.
        row.energy = rows.size() == 1      ? state.membrane->energy.value_or(std::nan(""))
                     : c < energies.size() ? energies[c]
                                           : std::nan("");
        row.max_mach = state.fluid->max_mach.value_or(std::nan(""));
        row.mass_drift = state.fluid->mass_drift.value_or(std::nan(""));
        // In this order, (P a) / E: the rows of earlier builds to the last bit.
        row.pressure_jump = step_.volume(c).pressure_jump(capsules_.of_nodes(c, state.positions),
                                                          capsules_.of_nodes(c, state.membrane->forces)) *
                            radius_ / modulus_E_[c];
    }
    outputs_.append(rows, suspension_row(state.positions, step_.fluid_forces(), step_.last_contact()));
    last_rows_ = rows;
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
    std::vector<DiagnosticRow> rows = measure(steps_, static_cast<double>(steps_) * shear_rate_, positions);
    for (DiagnosticRow& row : rows) {
        row.energy = row.max_mach = row.mass_drift = row.pressure_jump = std::nan("");
    }
    SuspensionRow contact = suspension_row(positions, {}, {});
    contact.pairs = contact.wall_contacts = contact.max_force = contact.min_distance = std::nan("");
    contact.relative_viscosity = contact.N1 = contact.N2 = std::nan("");
    outputs_.append(rows, contact); // the contact of a state no exchange saw: unknown, but not the overlap
    last_rows_ = rows;
}

SuspensionRow DiagnosticRows::suspension_row(std::span<const double> positions,
                                             std::span<const double> forces,
                                             const membrane::ContactStats& stats) const {
    SuspensionRow row;
    if (capsules_.size() == 1) {
        return row; // not written
    }
    row.pairs = static_cast<double>(stats.pairs);
    row.wall_contacts = static_cast<double>(stats.wall_contacts);
    row.max_force = stats.max_force;
    row.min_distance = stats.min_distance;
    std::vector<membrane::CapsuleSurface> surfaces;
    for (std::size_t c = 0; c < capsules_.size(); ++c) {
        surfaces.push_back({capsules_.of_nodes(c, positions), capsules_.mesh(c).triangles});
    }
    for (const std::int64_t count : membrane::nodes_inside_other_capsules(surfaces)) {
        row.overlapping_nodes += static_cast<double>(count);
    }
    if (!forces.empty()) {
        const std::array<double, 9> sigma =
            particle_stress(positions, forces, capsules_.node_offsets(), box_volume_);
        const double mu_k = viscosity_ * shear_rate_; // mu = rho0 nu, rho0 = 1
        row.relative_viscosity = 1.0 + sigma[3 * 0 + 2] / mu_k;
        row.N1 = (sigma[3 * 0 + 0] - sigma[3 * 2 + 2]) / mu_k;
        row.N2 = (sigma[3 * 2 + 2] - sigma[3 * 1 + 1]) / mu_k;
    }
    return row;
}

void DiagnosticRows::serialize(StateArchive& archive) {
    // One capsule keeps the names of the runs before several capsules, so that their checkpoints restore.
    for (std::size_t c = 0; c < diagnostics_.size(); ++c) {
        diagnostics_[c].serialize(archive, diagnostics_.size() == 1 ? std::string("diagnostics")
                                                                    : "diagnostics/" + capsules_.name(c));
    }
}

} // namespace capsim::coupler::detail
