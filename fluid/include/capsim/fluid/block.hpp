#pragma once
// One block of the lattice: a box of nx*ny*nz cell-centred nodes with its own spacing, relaxation time and
// a boundary rule per face. The two-grid system of the refinement issue holds two blocks (coarse spacing 2
// everywhere, fine spacing 1 in a sub-box); everything here is per block so that it can.
//
// Coordinates are the common (fine-lattice) coordinates of the run. Node (i, j, k) sits at
//   origin + (i + 1/2, j + 1/2, k + 1/2) * spacing,
// so the block's box is [origin, origin + extent * spacing] and a halfway bounce-back wall lies on the box
// face, half a spacing beyond the first and last node. Inside a block everything is in the block's own
// lattice units (dx = dt = 1 in units of its spacing); velocities are the same numbers on every block.
//
// Cell index of node (i, j, k): i + nx (j + ny k). Fields (force density, velocity) are structure of arrays:
// component c of cell n at [c * cells + n]. Populations are 19 arrays, one per velocity of eq. 9, each with
// rows padded to a multiple of 8 nodes (aligned rows for streaming stores); copy_populations() and
// restore_populations() give them without padding, q-major: [q * cells + n].

#include "capsim/core/state_archive.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace capsim::fluid {

/// The six faces of a block, in the order of BlockFaces.
enum class FaceSide : int { x_low = 0, x_high = 1, y_low = 2, y_high = 3, z_low = 4, z_high = 5 };

/// Name of a face for messages: "x_low", "x_high", ..., "z_high".
std::string face_name(FaceSide side);

/// What happens to the populations that would stream in through a face.
enum class FaceKind {
    periodic,    ///< they come from the opposite face (both faces of the axis must be periodic)
    moving_wall, ///< halfway bounce-back with the moving-wall term (wall on the face plane)
    /// The outermost layer of nodes on this face is a ghost layer: its post-collision populations are
    /// supplied from outside the block before every step (by the coarse block through the refinement
    /// interface, or later by a neighbouring block of a domain decomposition). The step pulls from it like
    /// from any node; what the step itself computes on the ghost layer is overwritten by the next fill.
    interface,
};

struct Face {
    FaceKind kind = FaceKind::periodic;
    /// Velocity of a moving wall (tangential: the normal component must be zero, which keeps mass exact).
    std::array<double, 3> wall_velocity{0.0, 0.0, 0.0};
};

/// Faces indexed by FaceSide.
using BlockFaces = std::array<Face, 6>;

/// A block periodic in every direction.
BlockFaces periodic_faces();

/// Periodic in x and y, moving walls on z_low and z_high with the given velocities.
BlockFaces shear_faces(const std::array<double, 3>& lower_wall_velocity,
                       const std::array<double, 3>& upper_wall_velocity);

struct BlockGeometry {
    std::array<int, 3> extent{0, 0, 0};          ///< nodes along x, y, z
    std::array<double, 3> origin{0.0, 0.0, 0.0}; ///< lower corner of the box
    double spacing = 1.0;                        ///< node spacing in fine-lattice units

    std::int64_t cells() const {
        return static_cast<std::int64_t>(extent[0]) * extent[1] * static_cast<std::int64_t>(extent[2]);
    }
    std::int64_t cell_index(int i, int j, int k) const {
        return i + static_cast<std::int64_t>(extent[0]) * (j + static_cast<std::int64_t>(extent[1]) * k);
    }
    std::array<int, 3> cell_of_index(std::int64_t n) const;
    std::array<double, 3> node_position(int i, int j, int k) const {
        return {origin[0] + (i + 0.5) * spacing, origin[1] + (j + 0.5) * spacing,
                origin[2] + (k + 0.5) * spacing};
    }
};

/// Throws capsim::Error unless the geometry and the faces make a valid block: positive extents and spacing,
/// periodic faces in pairs, wall velocities finite and tangential, at least 3 nodes along an axis with an
/// interface face (a ghost layer and a node that it feeds).
void validate_block(const BlockGeometry& geometry, const BlockFaces& faces);

namespace detail {
struct FreeAligned {
    void operator()(double* p) const noexcept;
};
using AlignedArray = std::unique_ptr<double[], FreeAligned>;
} // namespace detail

/// The state of one block: two population sets (current and scratch for the pull-scheme collide-stream),
/// the force density f of eq. 13 and the velocity of eq. 14. Memory is first touched by the same OpenMP
/// split of the rows among the threads that collide_stream uses.
class Block {
public:
    /// `threads` = 0: the OpenMP default. Throws capsim::Error for an invalid block or tau <= 1/2.
    Block(const BlockGeometry& geometry, const BlockFaces& faces, double tau, int threads = 0);

    const BlockGeometry& geometry() const { return geometry_; }
    const BlockFaces& faces() const { return faces_; }
    double tau() const { return tau_; }
    int threads() const { return threads_; }
    std::int64_t cells() const { return geometry_.cells(); }

    /// Padded row length of the population arrays (a multiple of 8 nodes).
    int population_row() const { return population_row_; }
    /// Distance between the arrays of two successive velocities.
    std::int64_t population_stride() const { return population_stride_; }
    /// Index of node (i, j, k) inside one population array.
    std::int64_t population_index(int i, int j, int k) const {
        return i + static_cast<std::int64_t>(population_row_) *
                       (j + static_cast<std::int64_t>(geometry_.extent[1]) * k);
    }

    /// Current (post-collision) populations: velocity q of node p at [q * population_stride() + p].
    const double* populations() const { return current_; }
    double* populations() { return current_; }
    /// Scratch set that collide_stream writes into before swap_populations().
    double* next_populations() { return next_; }
    /// After a step, the scratch set still holds the populations that step pulled from, f*(t - 1) (until the
    /// next step overwrites it): the pre-collision state of time t is their pull (the refinement interface
    /// takes its non-equilibrium parts from there, which works for every tau, tau = 1 included).
    const double* previous_populations() const { return next_; }
    void swap_populations();
    /// Copies the current set into the scratch set, so that previous_populations() holds a steady start.
    void duplicate_populations();

    /// Force density f (eq. 5, 13), SoA, 3 * cells.
    std::span<double> force() { return {force_.get(), static_cast<std::size_t>(3 * cells())}; }
    std::span<const double> force() const { return {force_.get(), static_cast<std::size_t>(3 * cells())}; }
    /// Velocity of eq. 14 (with the half force) from the last collide_stream or initialisation, SoA.
    std::span<double> velocity() { return {velocity_.get(), static_cast<std::size_t>(3 * cells())}; }
    std::span<const double> velocity() const {
        return {velocity_.get(), static_cast<std::size_t>(3 * cells())};
    }

    /// Populations without padding, q-major: [q * cells + cell_index].
    std::vector<double> copy_populations() const;
    /// Inverse of copy_populations (size 19 * cells, checked).
    void restore_populations(std::span<const double> populations);

    /// Density of eq. 14 per cell, sum_i f_i of the current populations.
    std::vector<double> density() const;

    /// Saves or restores (StateArchive) everything the next steps read, as it is in memory: both population
    /// sets (the scratch set holds the previous step's populations, which the refinement interface reads),
    /// the force and the velocity fields, under "<prefix>/...". A restored block steps on exactly as the
    /// saved one. The geometry is not saved: the reader's block must have the same (sizes are checked).
    void serialize(StateArchive& archive, const std::string& prefix);

private:
    BlockGeometry geometry_;
    BlockFaces faces_;
    double tau_;
    int threads_;
    int population_row_;
    std::int64_t population_stride_;
    detail::AlignedArray population_storage_;
    double* current_ = nullptr;
    double* next_ = nullptr;
    detail::AlignedArray force_;
    detail::AlignedArray velocity_;
};

} // namespace capsim::fluid
