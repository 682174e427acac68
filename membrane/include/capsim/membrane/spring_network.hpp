#pragma once
// A spring-network membrane with bending resistance, the second membrane solver (docs/membrane.md), after
// Fedosov, Caswell & Karniadakis (2010, "A multiscale red blood cell model with accurate mechanics, rheology,
// and dynamics", Biophys. J. 98; here "FCK") in its stress-free form: every mesh edge is a spring whose rest
// length is its length in the reference mesh. The energy of positions x is
//
//   U = sum_springs [U_WLC(l) + U_POW(l)]                     in-plane elasticity (FCK eqs. 3-4, m = 2)
//     + sum_edges k_b [1 - cos(phi - phi0)]                   bending (FCK eq. 5), phi the dihedral angle
//     + sum_triangles k_d (A_j - A0_j)^2 / (2 A0_j)           local area (FCK eq. 6)
//     + k_a (A - A0)^2 / (2 A0) + k_v (V - V0)^2 / (2 V0)     global area and volume (FCK eq. 6)
//
//   U_WLC = (kT l_m / 4p) (3x^2 - 2x^3) / (1 - x),  x = l / l_m,  l_m = l0 / x0   (worm-like chain)
//   U_POW = k_p / l,  k_p = (kT l0^2 / p) [1/(4 (1 - x0)^2) - 1/4 + x0]           (zero force at l0)
//
// Mapping from a continuum membrane (documented in docs/membrane.md, "Spring network"):
//  - the linear shear modulus of a regular network is (FCK eq. 9, m = 2)
//      mu0 = sqrt(3) (kT/p) c(x0) / (4 l0),  c = x0/(2(1-x0)^3) - 1/(4(1-x0)^2) + 1/4 + 3 [1/(4(1-x0)^2) -
//      1/4 + x0],
//    so each spring gets kT/p = 4 mu0 l0 / (sqrt(3) c(x0)) for its own l0, with mu0 = G_s of the case's law;
//  - the area modulus is K = 2 mu0 + k_a + k_d (FCK eq. 10): k_d = K_s - 2 G_s (K_s of the case's law:
//    3 G_s neo-Hookean, (1 + 2C) G_s Skalak), the global k_a on top of it as the case says;
//  - bending: k_b = 2 kappa / sqrt(3) for a bending modulus kappa (FCK, after Gompper & Kroll).
// Forces are F = -dU/dx (the force on the fluid, as the finite-element membrane's); tested against finite
// differences of U.

#include "capsim/membrane/mesh.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace capsim::membrane {

struct SpringNetworkParameters {
    double shear_modulus = 0.0;       ///< mu0 = G_s, force per length
    double area_modulus = 0.0;        ///< K = 2 mu0 + k_a + k_d of the network with its local constraint
    double x0 = 0.45;                 ///< l0 / l_m of every spring (FCK use 1/2.2), in (0, 1)
    double bending_modulus = 0.0;     ///< kappa (energy); k_b = 2 kappa / sqrt(3)
    double global_area_modulus = 0.0; ///< k_a (force per length)
    double volume_modulus = 0.0;      ///< k_v (force per area)
};

/// c(x0) of the linear shear modulus: mu0 = sqrt(3) (kT/p) c(x0) / (4 l0).
double wlc_pow_shear_factor(double x0);

class SpringNetworkMembrane {
public:
    /// Springs on the edges of `reference` (a closed surface) with their reference lengths, bending on the
    /// edges shared by two triangles. Throws capsim::Error for parameters out of range (x0 not in (0, 1),
    /// a negative modulus, an area modulus below 2 mu0).
    SpringNetworkMembrane(const TriangleMesh& reference, const SpringNetworkParameters& parameters);

    /// Writes F = -dU/dx into `forces` (3N) and returns U. Throws capsim::Error naming the spring that is
    /// stretched to its maximum length l_m, or the first non-finite position.
    double compute_forces(std::span<const double> positions, std::span<double> forces) const;
    /// U alone.
    double energy(std::span<const double> positions) const;

    std::size_t node_count() const { return reference_.node_count(); }
    std::size_t spring_count() const { return springs_.size(); }
    const SpringNetworkParameters& parameters() const { return parameters_; }
    /// k_d = K - 2 mu0 - k_a, the local area modulus the mapping gives.
    double local_area_modulus() const { return local_area_modulus_; }

private:
    struct Spring {
        std::int32_t a, b;
        double l0;
        double kT_per_p; ///< kT / p of this spring
        double l_max;    ///< l_m = l0 / x0
        double k_p;
    };
    /// Two triangles (i, j, k) and (j, i, l) that share the edge j-i; phi0 its reference dihedral angle.
    struct Hinge {
        std::int32_t i, j, k, l;
        double phi0;
    };
    double evaluate(std::span<const double> x, std::span<double> forces, bool with_forces) const;

    TriangleMesh reference_;
    SpringNetworkParameters parameters_;
    double local_area_modulus_ = 0.0;
    double hinge_modulus_ = 0.0; ///< k_b
    std::vector<Spring> springs_;
    std::vector<Hinge> hinges_;
    std::vector<double> reference_area_; ///< per triangle
    double total_area0_ = 0.0;
    double volume0_ = 0.0;
};

} // namespace capsim::membrane
