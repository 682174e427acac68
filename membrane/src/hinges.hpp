#pragma once
// The hinges of a closed triangle mesh and their dihedral angles, shared by the two bending energies of the
// membrane library: the spring network's (spring_network.hpp, FCK eq. 5) and the Helfrich bending of the
// finite elements (bending.hpp, Juelicher 1996), and the roughness of the diagnostics (roughness.hpp).
// Internal to the libraries.

#include "capsim/membrane/mesh.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

namespace capsim::membrane::detail {

using Vec = std::array<double, 3>;

inline Vec at(std::span<const double> x, std::int32_t n) {
    const auto i = static_cast<std::size_t>(3 * n);
    return {x[i], x[i + 1], x[i + 2]};
}
inline Vec sub(const Vec& a, const Vec& b) {
    return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
inline Vec cross(const Vec& a, const Vec& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double dot(const Vec& a, const Vec& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline double norm(const Vec& a) {
    return std::sqrt(dot(a, a));
}
/// f[node] += scale * v.
inline void add(std::span<double> f, std::int32_t n, const Vec& v, double scale) {
    const auto i = static_cast<std::size_t>(3 * n);
    f[i] += scale * v[0];
    f[i + 1] += scale * v[1];
    f[i + 2] += scale * v[2];
}

/// The dihedral angle of the hinge i-(j, k)-l (j-k the shared edge) and its gradient with respect to the
/// four positions, in the singularity-free form of Blondel & Karplus (1996, J. Comput. Chem. 17): with
/// F = x_i - x_j, G = x_j - x_k, H = x_l - x_k, A = F x G, B = H x G,
///   cos phi = A.B / (|A||B|),  sin phi = (B x A).G / (|A||B||G|),
///   dphi/dx_i = -|G| A / A^2,  dphi/dx_l = |G| B / B^2,
///   dphi/dx_j = |G| A / A^2 + (F.G) A / (A^2 |G|) - (H.G) B / (B^2 |G|),
///   dphi/dx_k = (H.G) B / (B^2 |G|) - (F.G) A / (A^2 |G|) - |G| B / B^2.
/// A flat hinge has phi = +-pi.
struct Dihedral {
    double phi;
    Vec d_i, d_j, d_k, d_l;
};

/// phi of the hinge from its vectors A = F x G, B = H x G and G, |G| = g.
inline double dihedral_phi(const Vec& A, const Vec& B, const Vec& G, double g) {
    return std::atan2(dot(cross(B, A), G) / g, dot(A, B));
}

/// The dihedral angle alone, as dihedral's phi (the same formula; the compiler may contract the two into
/// fused multiply-adds differently, so the two can differ in their last bits).
inline double dihedral_angle(const Vec& xi, const Vec& xj, const Vec& xk, const Vec& xl) {
    const Vec F = sub(xi, xj), G = sub(xj, xk), H = sub(xl, xk);
    return dihedral_phi(cross(F, G), cross(H, G), G, norm(G));
}

/// dihedral_angle of the hinge h = (i, j, k, l), 4 node indices, at positions x.
inline double hinge_angle(std::span<const double> x, const std::int32_t* h) {
    return dihedral_angle(at(x, h[0]), at(x, h[1]), at(x, h[2]), at(x, h[3]));
}

inline Dihedral dihedral(const Vec& xi, const Vec& xj, const Vec& xk, const Vec& xl) {
    const Vec F = sub(xi, xj), G = sub(xj, xk), H = sub(xl, xk);
    const Vec A = cross(F, G), B = cross(H, G);
    const double g = norm(G), aa = dot(A, A), bb = dot(B, B);
    Dihedral d;
    d.phi = dihedral_phi(A, B, G, g);
    const double fg = dot(F, G) / (aa * g), hg = dot(H, G) / (bb * g);
    for (int c = 0; c < 3; ++c) {
        d.d_i[c] = -g / aa * A[c];
        d.d_l[c] = g / bb * B[c];
        d.d_j[c] = g / aa * A[c] + fg * A[c] - hg * B[c];
        d.d_k[c] = hg * B[c] - fg * A[c] - g / bb * B[c];
    }
    return d;
}

/// One edge of a closed mesh with its two triangles (j, k, i) and (k, j, l), as the mesh orients them: the
/// hinge i-(j, k)-l of `dihedral`.
struct EdgeHinge {
    std::int32_t i, j, k, l;
};

/// Every edge of `mesh` once, ordered by its (lower, higher) node pair. Throws capsim::Error for an edge with
/// one triangle (the mesh is not closed).
std::vector<EdgeHinge> edge_hinges(const TriangleMesh& mesh);

/// The gradient of a triangle's area with respect to its corner a, (1/2) n x (x_c - x_b), n the unit
/// normal of the triangle (a, b, c).
inline Vec area_gradient(const Vec& unit_normal, const Vec& xb, const Vec& xc) {
    const Vec g = cross(unit_normal, sub(xc, xb));
    return {0.5 * g[0], 0.5 * g[1], 0.5 * g[2]};
}

} // namespace capsim::membrane::detail
