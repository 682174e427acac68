#pragma once
// Shape diagnostics of a closed membrane, computed from node positions x (3N, node-major) and the
// triangles (3T, counter-clockwise seen from outside). Kernels: no state, no I/O.
//
// Volume integrals are sums over the tetrahedra that join each triangle to a fixed point (the mean of the
// nodes, which keeps the sums free of cancellation wherever the capsule is), so they are exact for the
// polyhedron. Everything "of the enclosed volume" treats the capsule as a homogeneous solid of unit
// density.

#include "capsim/membrane/element_kinematics.hpp"
#include "capsim/membrane/mesh.hpp"

#include <array>
#include <cstdint>
#include <span>

namespace capsim::membrane {

/// Volume enclosed by the surface (positive for outward-oriented triangles).
double enclosed_volume(std::span<const double> x, std::span<const std::int32_t> triangles);

/// The gradient of enclosed_volume with respect to every node position, dV/dX_n (3N, node-major): the
/// area-weighted normal that the node carries, (1/6) sum over its triangles (b x c) with b, c the triangle's
/// other corners in order. dV/dt = sum_n dV/dX_n . dX_n/dt is then exactly the flux of the velocity field
/// interpolated linearly over the flat triangles; the gradients sum to zero and have no moment, since V
/// is invariant under translations and rotations.
void volume_gradient(std::span<const double> x, std::span<const std::int32_t> triangles,
                     std::span<double> gradient);
/// enclosed_volume and volume_gradient from one pass over the triangles, the same values to the bit.
double volume_with_gradient(std::span<const double> x, std::span<const std::int32_t> triangles,
                            std::span<double> gradient);

/// dV/dt = sum_n dV/dX_n . U_n for node velocities U (3N, node-major): the flux of U interpolated linearly
/// over the flat triangles, from one pass that never forms the gradient (the coupler's volume budget takes it
/// every step). The sum with volume_gradient up to round-off.
double volume_rate(std::span<const double> x, std::span<const std::int32_t> triangles,
                   std::span<const double> velocities);

/// Total area of the flat triangles.
double surface_area(std::span<const double> x, std::span<const std::int32_t> triangles);

/// Centroid of the ENCLOSED VOLUME (not of the surface nodes or area): insensitive to how nodes crowd
/// on the surface, which tank-treading keeps changing.
std::array<double, 3> centroid(std::span<const double> x, std::span<const std::int32_t> triangles);

/// Second-moment tensor M_ij = integral over the enclosed volume of r_i r_j dV, r from the centroid;
/// row-major 3x3. A solid ellipsoid of semi-axes a_k has M = (V/5) diag(a_k^2) in its axes.
std::array<double, 9> second_moment_tensor(std::span<const double> x,
                                           std::span<const std::int32_t> triangles);

/// Inertia tensor of the enclosed volume about its centroid, I = tr(M) 1 - M (unit density); row-major.
std::array<double, 9> inertia_tensor(std::span<const double> x, std::span<const std::int32_t> triangles);

/// The ellipsoid with the volume's inertia tensor: semi-axes a_k = sqrt(5 m_k / V) from the eigenvalues
/// m_k of M. semi_axes descending; axes[k] is the unit direction of semi_axes[k], its largest-magnitude
/// component positive.
struct EquivalentEllipsoid {
    std::array<double, 3> semi_axes;
    std::array<std::array<double, 3>, 3> axes;
};
EquivalentEllipsoid equivalent_ellipsoid(std::span<const double> x, std::span<const std::int32_t> triangles);

/// Deformation in the shear plane x-z: Taylor parameter D_xz = (L - B)/(L + B) from the long and short
/// half-axes L, B, and the inclination of the long axis to +x, measured towards +z, in (-pi/2, pi/2]
/// (the coupler unwraps it in time). Undefined (returned as 0) when L = B exactly, as for a sphere.
struct ShearPlaneDeformation {
    double taylor_D;
    double inclination;
};

/// L, B and the inclination of the equivalent ellipsoid in the shear plane, from the x-z block of M.
/// That block holds the two in-plane axes of the ellipsoid whenever y is one of its axes, which the
/// symmetry of the shear flow u = (kz, 0, 0) under y -> -y keeps true for a capsule symmetric about y = 0.
ShearPlaneDeformation deformation_from_ellipsoid(std::span<const double> x,
                                                 std::span<const std::int32_t> triangles);

/// L, B and the inclination of the cross-section by the plane y = y_centroid: the section polygon is cut
/// from the triangles and replaced by the ellipse with the same area second moments (J = (A/4) diag(L^2,
/// B^2) in its axes). Nodes exactly on the plane count as above it, so the section is always closed.
ShearPlaneDeformation deformation_from_profile(std::span<const double> x,
                                               std::span<const std::int32_t> triangles);

/// Area change of each element, deformed area / reference area - 1, into `area_change` (T values).
void element_area_changes(std::span<const double> reference_nodes, std::span<const double> x,
                          std::span<const std::int32_t> triangles, std::span<double> area_change);

/// Largest principal stretch lambda1 over the triangles of `reference` at positions x (principal_stretches:
/// the finite elements' stretches to the last bit, without a law).
double max_principal_stretch(const TriangleMesh& reference, std::span<const double> x);

} // namespace capsim::membrane
