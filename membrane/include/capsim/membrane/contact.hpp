#pragma once
// Short-range contact between capsules and with the walls (docs/contact.md): a repulsion between nodes of
// different capsules and between a node and the planes z = z_lower, z = z_upper, the exact negative
// gradient of the pair energy
//
//     U(r) = eps (r_c - r)^2 / r   for r < r_c,   0 beyond,
//     F(r) = -dU/dr = eps (r_c^2 / r^2 - 1),
//
// which vanishes with its derivative at the cut-off r_c and grows as 1/r^2 below it (the power law of
// exponent 2 that HemoCell's PowerLawForce offers). Everything is in lattice units: r_c a length, eps a
// force. Kernels: no state, no I/O; node arrays of 3N doubles, node-major.
//
// Also here: whether a point lies inside a closed surface (winding number), and how many nodes of each
// capsule lie inside each other capsule, for tests and diagnostics of overlap.

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace capsim::membrane {

/// The contact law's parameters, in lattice units.
struct ContactParameters {
    double cutoff = 1.0;   ///< r_c: nodes (or a node and a wall) closer than this repel; > 0
    double strength = 0.0; ///< eps: the force scale, F(r_c / 2) = 3 eps; >= 0
    bool walls = false;    ///< whether the planes z = z_lower and z = z_upper repel the nodes
    double z_lower = 0.0;  ///< the lower wall (walls only); z_lower < z_upper
    double z_upper = 0.0;  ///< the upper wall (walls only)
    double period_x = 0.0; ///< periodic length along x, 0: not periodic; else >= 2 r_c
    double period_y = 0.0; ///< periodic length along y, 0: not periodic; else >= 2 r_c
};

/// What one call of add_contact_forces found. Every figure is a function of the input arrays alone.
struct ContactStats {
    std::int64_t pairs = 0;         ///< unordered pairs of nodes of different capsules closer than r_c
    std::int64_t wall_contacts = 0; ///< (node, wall) pairs closer than r_c
    double max_force = 0.0;         ///< the largest |F| of one pair or one wall contact
    double energy = 0.0;            ///< the sum of U over those pairs and wall contacts
    double min_distance = std::numeric_limits<double>::infinity(); ///< the smallest such pair distance
    std::int64_t candidate_pairs = 0; ///< ordered (i, j) pairs the cell lists handed over: the cost
};

/// d moved by whole periods to its nearest image, |d| <= period / 2; d itself where period is 0 (not
/// periodic).
double minimum_image(double d, double period);

/// U(r) of the law above (0 for r >= cutoff).
double contact_energy(double distance, double cutoff, double strength);

/// F(r) = -dU/dr of the law above, positive: repulsive (0 for r >= cutoff).
double contact_force(double distance, double cutoff, double strength);

/// One interaction: the force on the first node (the other node, or the wall, takes its negative), U,
/// and the distance it was evaluated at (the minimum image for a pair; the gap for a wall).
struct ContactInteraction {
    std::array<double, 3> force{};
    double energy = 0.0;
    double distance = 0.0;
};

/// The pair interaction of nodes at xi and xj (minimum image along the periodic axes). The interaction
/// of node j with node i is the exact negative: the difference xj - xi is the negative of xi - xj in
/// floating point too, so pair forces cancel to the last bit.
ContactInteraction contact_pair(const std::array<double, 3>& xi, const std::array<double, 3>& xj,
                                const ContactParameters& parameters);

/// The interaction of a node at height z with the walls (both, added; zero unless parameters.walls).
/// `contacts` receives how many of the two walls lie closer than r_c; `distance` is the smaller gap.
ContactInteraction contact_walls(double z, const ContactParameters& parameters, int& contacts);

/// Adds the contact forces to `forces` (3N, node-major) for the nodes at `positions` (3N) whose capsules
/// are `capsule_ids` (N): every pair of nodes of different capsules closer than r_c, and every node closer
/// than r_c to a wall. Pairs are found with cell lists (bins no smaller than r_c; at most 8N + 27 of them,
/// so memory and cost stay linear in N). Each node's contact force is summed over its partners in
/// ascending node index, then the walls, and added once: the result is bit for bit that of the same sums
/// over all N^2 pairs (contact_pair, contact_walls), whatever the binning. Serial by design (see
/// docs/contact.md). Refuses (capsim::Error, with the nodes and values) arrays of the wrong size,
/// non-finite positions, invalid parameters, a node on or beyond a wall, and two nodes of different
/// capsules at the same place.
ContactStats add_contact_forces(std::span<const double> positions, std::span<const std::int32_t> capsule_ids,
                                const ContactParameters& parameters, std::span<double> forces);

/// Winding number of the closed surface (x: 3N, triangles: 3T counter-clockwise seen from outside) about
/// `point`: the sum of the triangles' signed solid angles over 4 pi (Van Oosterom & Strackee, IEEE Trans.
/// Biomed. Eng. 1983). 1 inside, 0 outside, up to round-off of about T * 1e-16 for a point farther than
/// about 1e-8 of the surface's size from it; undefined on the surface itself.
double winding_number(const std::array<double, 3>& point, std::span<const double> x,
                      std::span<const std::int32_t> triangles);

/// Whether `point` lies inside the closed surface: winding_number > 0.5, the threshold furthest from both
/// exact values.
bool inside_surface(const std::array<double, 3>& point, std::span<const double> x,
                    std::span<const std::int32_t> triangles);

/// One capsule's surface: its node positions (3N, unwrapped: one periodic image) and triangles.
struct CapsuleSurface {
    std::span<const double> nodes;
    std::span<const std::int32_t> triangles;
};

/// C x C counts, row-major: entry [a * C + b] is the number of nodes of capsule a inside the surface of
/// capsule b (the diagonal is 0). Nonzero off the diagonal means the capsules overlap.
std::vector<std::int64_t> nodes_inside_other_capsules(std::span<const CapsuleSurface> capsules);

} // namespace capsim::membrane
