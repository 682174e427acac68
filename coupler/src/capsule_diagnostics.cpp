#include "capsim/coupler/capsule_diagnostics.hpp"

#include "capsim/membrane/diagnostics.hpp"

#include <algorithm>
#include <cmath>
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
            centroid[0],
            centroid[1],
            centroid[2],
            max_mach,
            mass_drift};
}

double unwrap_inclination(double theta, double previous) {
    return theta + std::numbers::pi * std::round((previous - theta) / std::numbers::pi);
}

CapsuleDiagnostics::CapsuleDiagnostics(const membrane::TriangleMesh& reference)
    : reference_(reference)
    , element_change_(reference.triangle_count()) {
    const auto& mesh = reference;
    reference_area_ = membrane::surface_area(mesh.nodes, mesh.triangles);
    reference_volume_ = membrane::enclosed_volume(mesh.nodes, mesh.triangles);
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
    row.centroid = membrane::centroid(x, mesh.triangles);
    return row;
}

} // namespace capsim::coupler
