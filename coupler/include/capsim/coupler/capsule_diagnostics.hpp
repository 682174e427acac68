#pragma once
// The per-step figures of the capsule (docs/membrane.md, Diagnostics): Taylor deformation D_xz and
// inclination theta in the shear plane, from the equivalent ellipsoid and from the profile y = y_centroid;
// area and volume change; energy; maximum stretch; the node-scale roughness (membrane/roughness.hpp);
// centroid. theta is unwrapped in time so that a tumbling capsule's angle keeps decreasing past -pi/2 instead
// of jumping by pi.

#include "capsim/core/state_archive.hpp"
#include "capsim/membrane/mesh.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace capsim::coupler {

struct DiagnosticRow {
    std::int64_t step = 0;
    double kt = 0;
    double taylor_D = 0;    ///< from the equivalent ellipsoid
    double inclination = 0; ///< theta of the ellipsoid's long axis to +x, unwrapped, radians
    double profile_D = 0;   ///< from the shear-plane cross-section
    double profile_inclination = 0;
    double area_change = 0;           ///< A / A0 - 1 of the whole membrane
    double max_area_change = 0;       ///< largest |element area change|
    double volume_change = 0;         ///< V / V0 - 1
    double volume_flux = 0;           ///< flux of the node velocities so far / V0 (volume_budget.hpp)
    double volume_correction = 0;     ///< volume restored by keep_volume so far / V0
    double pressure_jump = 0;         ///< Delta p a / E that the membrane forces hold up (volume_budget.hpp)
    double energy = 0;                ///< W_total from the membrane, lattice units
    double max_stretch = 0;           ///< largest principal stretch of any element
    double roughness = 0;             ///< rms change of the dihedral angles since the start, degrees
    std::array<double, 3> centroid{}; ///< of the enclosed volume, lattice units
    double max_mach = 0;              ///< from the fluid
    double mass_drift = 0;            ///< from the fluid

    /// Column names in the order of values().
    static std::vector<std::string> columns();
    /// The unit of each column, in the order of columns(): "1" for a ratio, "rad", "steps", or lattice units.
    static std::vector<std::string> units();
    std::vector<double> values() const;
};

/// What several capsules do to each other and to the flow at one step: the contact's figures
/// (docs/contact.md), the nodes of one capsule found inside another's surface (none while the contact holds
/// them apart), and the suspension's rheology from the capsules' stresslets (docs/membrane.md, "Several
/// capsules").
struct SuspensionRow {
    double pairs = 0;              ///< node pairs of different capsules within the contact's cut-off
    double wall_contacts = 0;      ///< nodes within the cut-off of a wall
    double max_force = 0;          ///< the largest force of one pair or wall contact
    double min_distance = 0;       ///< the nearest pair within the cut-off (inf: none)
    double overlapping_nodes = 0;  ///< nodes inside another capsule's surface (winding number)
    double relative_viscosity = 0; ///< 1 + sigma_xz / (mu k): the effective over the fluid's viscosity
    double N1 = 0;                 ///< (sigma_xx - sigma_zz) / (mu k), first normal-stress difference
    double N2 = 0;                 ///< (sigma_zz - sigma_yy) / (mu k), second normal-stress difference

    static std::vector<std::string> columns();
    static std::vector<std::string> units();
    std::vector<double> values() const;
};

/// The columns of diagnostics.h5 and .csv for capsules `names`: DiagnosticRow::columns() for one capsule;
/// for several, the run's own (step, kt, max_mach, mass_drift), SuspensionRow's, then every other column once
/// per capsule, named "<column>@<capsule name>" (docs/running.md).
std::vector<std::string> diagnostic_columns(std::span<const std::string> names);
/// The name of the per-capsule `column` of capsule `capsule` in a run of `count` capsules: the column itself
/// for one, "<column>@<capsule>" for several.
std::string diagnostic_column_name(const std::string& column, const std::string& capsule, std::size_t count);
/// The unit of each of diagnostic_columns(names).
std::vector<std::string> diagnostic_units(std::span<const std::string> names);
/// The particle stress of capsules in a fluid of volume `volume` (Batchelor, J. Fluid Mech. 41, 1970):
/// sigma = (1/V) sum over capsules of the stresslet S_c = -sum_i (x_i - x_c) (x) F_i (symmetric part; x_c
/// the mean of the capsule's nodes, F_i the force node i exerts on the fluid), returned as 9 values
/// row-major. Contact forces between capsules are in F_i; the virial of their pairs is not added.
std::array<double, 9> particle_stress(std::span<const double> positions, std::span<const double> forces,
                                      std::span<const std::size_t> node_offsets, double volume);

/// One line of those columns from each capsule's row (the run's columns from the first) and, for several,
/// `contact`.
std::vector<double> diagnostic_values(std::span<const DiagnosticRow> rows, const SuspensionRow& contact = {});

/// Keeps the reference shape and the unwrapping state between rows.
class CapsuleDiagnostics {
public:
    /// `reference` (the mesh at the start: a pre-inflated capsule's inflated shape) must outlive the
    /// diagnostics.
    explicit CapsuleDiagnostics(const membrane::TriangleMesh& reference);

    /// The geometric figures at positions x (energy, max_mach and mass_drift are left for the caller).
    DiagnosticRow measure(std::int64_t step, double kt, std::span<const double> x);
    /// Saves or restores the unwrapping state of the inclinations (checkpoints) under `prefix`.
    void serialize(StateArchive& archive, const std::string& prefix = "diagnostics") {
        archive.flag(prefix + "/first", first_);
        archive.number(prefix + "/last_inclination", last_inclination_);
        archive.number(prefix + "/last_profile_inclination", last_profile_inclination_);
    }

private:
    const membrane::TriangleMesh& reference_;
    double reference_area_;
    double reference_volume_;
    std::vector<double> element_change_;
    std::vector<std::int32_t> hinges_;     ///< of the reference mesh, for the roughness
    std::vector<double> reference_angles_; ///< the dihedral angles of the reference shape
    std::vector<double> angles_;
    bool first_ = true;
    double last_inclination_ = 0;
    double last_profile_inclination_ = 0;
};

/// The angle theta + m pi nearest to `previous` (an inclination is defined modulo pi).
double unwrap_inclination(double theta, double previous);

} // namespace capsim::coupler
