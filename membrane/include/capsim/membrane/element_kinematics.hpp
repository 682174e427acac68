#pragma once
// The kinematics of flat triangles (paper Sect. II B; fem.hpp has the formulation): each element's reference
// shape in its own plane, and the deformation gradient, the right Cauchy-Green tensor and the principal
// stretches of a deformed triangle. Geometry only, no material law: the finite elements compute their
// forces from it, and the coupler's diagnostics their largest stretch from two meshes (diagnostics.hpp).

#include "capsim/membrane/mesh.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

namespace capsim::membrane {

namespace detail {

/// Reference data of one element: its index in the mesh, its nodes, its area, and the inverse of the
/// matrix of its reference edge vectors [x'_1 - x'_0, x'_2 - x'_0] = [[l, p], [0, q]] (upper triangular),
/// whose rows are the shape-function gradients grad N_1 and grad N_2.
struct ReferenceElement {
    std::int32_t index;
    std::int32_t node[3];
    double area;
    double inv00, inv01, inv11;
};

/// The reference element of triangle t of `mesh`; throws capsim::Error for a degenerate triangle.
ReferenceElement reference_element(const TriangleMesh& mesh, std::size_t t);

/// The deformation of one element: the columns of F (3x2), C = F^T F, and the principal stretches.
struct Kinematics {
    double f0[3], f1[3];
    double c00, c01, c11;
    double half_difference, radius; ///< d = (c00 - c11)/2, r = sqrt(d^2 + c01^2) = (lambda1^2 - lambda2^2)/2
    double lambda1, lambda2;
    bool valid; ///< false for a collapsed (lambda2 <= 1e-10 lambda1) or non-finite deformed triangle
};

/// The deformation of an element with deformed edges x1 - x0 = edge1 and x2 - x0 = edge2.
inline Kinematics kinematics_of_edges(const double (&edge1)[3], const double (&edge2)[3], double inv00,
                                      double inv01, double inv11) {
    Kinematics k;
    for (int d = 0; d < 3; ++d) {
        k.f0[d] = edge1[d] * inv00;
        k.f1[d] = edge1[d] * inv01 + edge2[d] * inv11;
    }
    k.c00 = k.f0[0] * k.f0[0] + k.f0[1] * k.f0[1] + k.f0[2] * k.f0[2];
    k.c01 = k.f0[0] * k.f1[0] + k.f0[1] * k.f1[1] + k.f0[2] * k.f1[2];
    k.c11 = k.f1[0] * k.f1[0] + k.f1[1] * k.f1[1] + k.f1[2] * k.f1[2];
    // J = lambda1 lambda2 = |F0 x F1| (the area ratio), free of the cancellation in c00 c11 - c01^2.
    const double n0 = k.f0[1] * k.f1[2] - k.f0[2] * k.f1[1];
    const double n1 = k.f0[2] * k.f1[0] - k.f0[0] * k.f1[2];
    const double n2 = k.f0[0] * k.f1[1] - k.f0[1] * k.f1[0];
    const double j = std::sqrt(n0 * n0 + n1 * n1 + n2 * n2);
    k.half_difference = 0.5 * (k.c00 - k.c11);
    k.radius = std::sqrt(k.half_difference * k.half_difference + k.c01 * k.c01);
    const double lambda1_squared = 0.5 * (k.c00 + k.c11) + k.radius;
    k.lambda1 = std::sqrt(lambda1_squared);
    k.lambda2 = j / k.lambda1;
    // J carries a round-off of a few eps lambda1^2: below 1e-10 lambda1^2 (lambda2 / lambda1 < 1e-10) the
    // triangle has collapsed onto a segment or a point and its stretches are noise. NaN fails too.
    // (& rather than &&: no branch, so that the element loop vectorises.)
    k.valid = (j > 1e-10 * lambda1_squared) & (lambda1_squared < std::numeric_limits<double>::infinity());
    return k;
}

inline Kinematics kinematics(const ReferenceElement& e, const double* x) {
    double edge1[3], edge2[3];
    for (int d = 0; d < 3; ++d) {
        edge1[d] = x[3 * e.node[1] + d] - x[3 * e.node[0] + d];
        edge2[d] = x[3 * e.node[2] + d] - x[3 * e.node[0] + d];
    }
    return kinematics_of_edges(edge1, edge2, e.inv00, e.inv01, e.inv11);
}

} // namespace detail

/// Principal stretches lambda1 >= lambda2 of every triangle of `reference` at the positions x (3N), the same
/// values, to the last bit, as FiniteElementMembrane::element_stretches.
void principal_stretches(const TriangleMesh& reference, std::span<const double> x, std::span<double> lambda1,
                         std::span<double> lambda2);

} // namespace capsim::membrane
