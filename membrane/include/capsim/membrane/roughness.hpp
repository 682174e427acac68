#pragma once
// The node-scale roughness of a membrane: the rms, over the edges of the mesh, of the change of the dihedral
// angle between each edge's two triangles since a reference shape (the shape at the start). A smooth change
// of shape turns the angles by a few tenths of a degree on meshes of a few thousand nodes and then holds
// them; wrinkles a few edges wide turn them by degrees and keep growing while D and the elastic energy
// hardly move (docs/validation.md, "The grid study with bending"). The coupler writes it as the diagnostics'
// roughness column and judges its growth (coupler/steadiness.hpp). Kernels: no state, no I/O.

#include "capsim/membrane/mesh.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace capsim::membrane {

/// Every edge of the closed `mesh` once, as 4 nodes i, j, k, l: the edge j-k and its triangles (j, k, i)
/// and (k, j, l). Throws capsim::Error for an edge with one triangle.
std::vector<std::int32_t> mesh_hinges(const TriangleMesh& mesh);

/// The dihedral angle of each hinge of `hinges` at positions x (3N, node-major), in radians, +-pi for a flat
/// hinge, into `angles` (one per hinge).
void dihedral_angles(std::span<const double> x, std::span<const std::int32_t> hinges,
                     std::span<double> angles);

/// The rms over the hinges of angles - reference, each difference wrapped to (-pi, pi] (an angle near the
/// flat +-pi may cross it), in radians.
double rms_angle_change(std::span<const double> angles, std::span<const double> reference);

} // namespace capsim::membrane
