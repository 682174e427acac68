#include "capsim/coupler/capsule_diagnostics.hpp"

#include "capsim/core/angles.hpp"
#include "capsim/membrane/diagnostics.hpp"
#include "capsim/membrane/roughness.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>

namespace capsim::coupler {

std::vector<std::string> DiagnosticRow::columns() {
    return {"step",
            "kt",
            "D",
            "theta",
            "D_profile",
            "theta_profile",
            "area_change",
            "max_area_change",
            "volume_change",
            "volume_flux",
            "volume_correction",
            "pressure_jump",
            "energy",
            "max_stretch",
            "roughness",
            "centroid_x",
            "centroid_y",
            "centroid_z",
            "max_mach",
            "mass_drift"};
}

std::vector<std::string> DiagnosticRow::units() {
    const std::string ratio = "1";
    const std::string length = "dx (fine lattice spacings)";
    return {"steps (coupling steps, fine time steps dt)",
            ratio + " (k t)",
            ratio,
            "rad (unwrapped)",
            ratio,
            "rad (unwrapped)",
            ratio,
            ratio,
            ratio,
            ratio + " (of V0)",
            ratio + " (of V0)",
            "E/a",
            "rho0 dx^5/dt^2 (lattice units)",
            ratio,
            "deg (rms over the edges)",
            length,
            length,
            length,
            ratio + " (|u|/c_s)",
            ratio};
}

std::vector<double> DiagnosticRow::values() const {
    return {static_cast<double>(step),
            kt,
            taylor_D,
            inclination,
            profile_D,
            profile_inclination,
            area_change,
            max_area_change,
            volume_change,
            volume_flux,
            volume_correction,
            pressure_jump,
            energy,
            max_stretch,
            roughness,
            centroid[0],
            centroid[1],
            centroid[2],
            max_mach,
            mass_drift};
}

namespace {

/// The columns that describe the run rather than a capsule, in DiagnosticRow::columns().
bool run_column(const std::string& column) {
    return column == "step" || column == "kt" || column == "max_mach" || column == "mass_drift";
}

/// The one-capsule list `one` (columns(), units() or values()) laid out for `count` capsules: the run's
/// columns, then `together` (several capsules only), then each capsule's (of_capsule(c), renamed by
/// suffix).
template <class T, class Suffix>
std::vector<T> per_capsule(std::size_t count, const std::vector<T>& one, const std::vector<T>& together,
                           Suffix&& suffix, const std::function<std::vector<T>(std::size_t)>& of_capsule) {
    if (count == 1) {
        return one;
    }
    const auto columns = DiagnosticRow::columns();
    std::vector<T> out;
    for (std::size_t k = 0; k < columns.size(); ++k) {
        if (run_column(columns[k])) {
            out.push_back(one[k]);
        }
    }
    out.insert(out.end(), together.begin(), together.end());
    for (std::size_t c = 0; c < count; ++c) {
        const std::vector<T> values = of_capsule(c);
        for (std::size_t k = 0; k < columns.size(); ++k) {
            if (!run_column(columns[k])) {
                out.push_back(suffix(values[k], c));
            }
        }
    }
    return out;
}

} // namespace

std::vector<std::string> SuspensionRow::columns() {
    return {"contact_pairs",
            "contact_wall_contacts",
            "contact_max_force",
            "contact_min_distance",
            "overlapping_nodes",
            "relative_viscosity",
            "N1",
            "N2"};
}

std::vector<std::string> SuspensionRow::units() {
    return {"node pairs",
            "nodes",
            "rho0 dx^4/dt^2 (a nodal force)",
            "dx (inf: no pair in reach)",
            "nodes",
            "1 (mu_eff / mu, from the stresslets)",
            "mu k",
            "mu k"};
}

std::vector<double> SuspensionRow::values() const {
    return {pairs, wall_contacts, max_force, min_distance, overlapping_nodes, relative_viscosity, N1, N2};
}

std::array<double, 9> particle_stress(std::span<const double> positions, std::span<const double> forces,
                                      std::span<const std::size_t> node_offsets, double volume) {
    std::array<double, 9> sigma{};
    for (std::size_t c = 0; c + 1 < node_offsets.size(); ++c) {
        const std::size_t first = node_offsets[c], last = node_offsets[c + 1];
        double centre[3] = {0, 0, 0};
        for (std::size_t i = first; i < last; ++i) {
            for (int a = 0; a < 3; ++a) {
                centre[a] += positions[3 * i + a] / static_cast<double>(last - first);
            }
        }
        for (std::size_t i = first; i < last; ++i) {
            for (int a = 0; a < 3; ++a) {
                for (int b = 0; b < 3; ++b) {
                    const double r_a = positions[3 * i + a] - centre[a],
                                 r_b = positions[3 * i + b] - centre[b];
                    sigma[3 * a + b] -= 0.5 * (r_a * forces[3 * i + b] + r_b * forces[3 * i + a]) / volume;
                }
            }
        }
    }
    return sigma;
}

std::string diagnostic_column_name(const std::string& column, const std::string& capsule, std::size_t count) {
    std::string name = column;
    return count == 1 ? name : name.append("@").append(capsule);
}

std::vector<std::string> diagnostic_columns(std::span<const std::string> names) {
    return per_capsule<std::string>(
        names.size(), DiagnosticRow::columns(), SuspensionRow::columns(),
        [&](const std::string& column, std::size_t c) {
            return diagnostic_column_name(column, names[c], names.size());
        },
        [](std::size_t) { return DiagnosticRow::columns(); });
}

std::vector<std::string> diagnostic_units(std::span<const std::string> names) {
    return per_capsule<std::string>(
        names.size(), DiagnosticRow::units(), SuspensionRow::units(),
        [](const std::string& unit, std::size_t) { return unit; },
        [](std::size_t) { return DiagnosticRow::units(); });
}

std::vector<double> diagnostic_values(std::span<const DiagnosticRow> rows, const SuspensionRow& contact) {
    return per_capsule<double>(
        rows.size(), rows.front().values(), contact.values(), [](double value, std::size_t) { return value; },
        [&](std::size_t c) { return rows[c].values(); });
}

double unwrap_inclination(double theta, double previous) {
    return theta + std::numbers::pi * std::round((previous - theta) / std::numbers::pi);
}

CapsuleDiagnostics::CapsuleDiagnostics(const membrane::TriangleMesh& reference)
    : reference_(reference)
    , element_change_(reference.triangle_count())
    , hinges_(membrane::mesh_hinges(reference))
    , reference_angles_(hinges_.size() / 4)
    , angles_(hinges_.size() / 4) {
    const auto& mesh = reference;
    reference_area_ = membrane::surface_area(mesh.nodes, mesh.triangles);
    reference_volume_ = membrane::enclosed_volume(mesh.nodes, mesh.triangles);
    membrane::dihedral_angles(mesh.nodes, hinges_, reference_angles_);
}

DiagnosticRow CapsuleDiagnostics::measure(std::int64_t step, double kt, std::span<const double> x) {
    const auto& mesh = reference_;
    DiagnosticRow row;
    row.step = step;
    row.kt = kt;
    const auto ellipsoid = membrane::deformation_from_ellipsoid(x, mesh.triangles);
    const auto profile = membrane::deformation_from_profile(x, mesh.triangles);
    row.taylor_D = ellipsoid.taylor_D;
    row.profile_D = profile.taylor_D;
    // Before the first row there is no history: a capsule starts near pi/4 in shear, so unwrap from there.
    const double start = std::numbers::pi / 4;
    row.inclination = unwrap_inclination(ellipsoid.inclination, first_ ? start : last_inclination_);
    row.profile_inclination =
        unwrap_inclination(profile.inclination, first_ ? start : last_profile_inclination_);
    first_ = false;
    last_inclination_ = row.inclination;
    last_profile_inclination_ = row.profile_inclination;
    row.area_change = membrane::surface_area(x, mesh.triangles) / reference_area_ - 1.0;
    row.volume_change = membrane::enclosed_volume(x, mesh.triangles) / reference_volume_ - 1.0;
    membrane::element_area_changes(mesh.nodes, x, mesh.triangles, element_change_);
    row.max_area_change = 0.0;
    for (double c : element_change_) {
        row.max_area_change = std::max(row.max_area_change, std::abs(c));
    }
    row.max_stretch = membrane::max_principal_stretch(reference_, x);
    membrane::dihedral_angles(x, hinges_, angles_);
    row.roughness = degrees(membrane::rms_angle_change(angles_, reference_angles_));
    row.centroid = membrane::centroid(x, mesh.triangles);
    return row;
}

} // namespace capsim::coupler
