#pragma once
// The lattice of one block split over ranks (docs/architecture.md, "The fluid on several ranks"): a
// Cartesian grid of ranks over y and z, each rank owning a box of whole rows of the block. No rank ever cuts
// a row along x: a row is the unit the collide-stream kernel vectorises, streams and splits among threads
// (collide_stream.cpp), so the split keeps every rank's rows full length and its halos whole rows.
//
// A rank's block is its owned box plus one ghost layer of nodes beyond every face shared with another rank
// (FaceKind::interface: filled before each step with the neighbour's outermost owned layer, RankFill).
// Along an axis kept whole the block's faces are the whole lattice's (the periodic wrap in the kernel, the
// walls). Cell indices here are global (the whole block's) unless a name says local.

#include "capsim/fluid/block.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace capsim::fluid {

/// Ranks along x, y and z; the rank of coordinates (cx, cy, cz) is cx + px (cy + py cz).
struct RankGrid {
    std::array<int, 3> ranks{1, 1, 1};
    int size() const { return ranks[0] * ranks[1] * ranks[2]; }
};

/// "1 x 2 x 2" for messages.
std::string describe(const RankGrid& grid);

/// Fewest nodes a rank may own along a split axis: the immersed boundary's stencils reach 2 cells beyond a
/// rank's box (kernel_half_width), which must be cells of its neighbours alone, and a periodic axis's images
/// of a cell must be distinct in that reach.
inline constexpr int min_rank_extent = 4;

/// Throws capsim::Error, naming the grid, the box and what is allowed, unless `grid` splits a block of
/// `extent` nodes over `ranks` ranks: its product is `ranks`, x is not split, and every rank owns at least
/// min_rank_extent nodes along a split axis.
void validate_rank_grid(const RankGrid& grid, int ranks, const std::array<int, 3>& extent);

/// The grid of `ranks` ranks over y and z that gives the largest rank the fewest halo cells (ties: fewer
/// ranks along z); throws capsim::Error when no split of the box into parts of min_rank_extent exists.
RankGrid choose_rank_grid(int ranks, const std::array<int, 3>& extent);

/// Nodes [first, end) of part `part` of `parts` along an axis of n nodes: contiguous, the first n % parts
/// one longer (as the threads split rows, row_partition.hpp).
std::array<int, 2> part_range(int n, int parts, int part);

/// The part of `parts` along an axis of n nodes that owns node g (the inverse of part_range).
int part_of(int n, int parts, int g);

/// The bytes the fluid of `lattice` (its box, tau, precision; one grid) on `grid`'s ranks allocates at its
/// peak, all ranks together: every rank's block (its owned box and ghost layers) and velocity frame, and,
/// while rank 0 writes or reads a checkpoint or writes an output, the whole lattice's block there and a
/// rank's share of it as it travels, twice (packed and received). What the coupler's memory check compares
/// with the machine's when every rank runs on it.
double ranks_peak_bytes(const std::array<int, 3>& extent, PopulationPrecision precision,
                        const RankGrid& grid);

/// Rank `rank`'s share of a block of `extent` nodes and `faces` split over `grid`.
class RankBox {
public:
    RankBox(const std::array<int, 3>& extent, const BlockFaces& faces, const RankGrid& grid, int rank);

    int rank() const { return rank_; }
    const RankGrid& grid() const { return grid_; }
    const std::array<int, 3>& coordinates() const { return coordinates_; }
    /// Owned nodes [lower, upper) along each axis (global indices).
    const std::array<int, 3>& lower() const { return lower_; }
    const std::array<int, 3>& upper() const { return upper_; }
    int owned(int axis) const { return upper_[axis] - lower_[axis]; }
    /// The whole lattice's nodes along each axis, and whether an axis is periodic there.
    const std::array<int, 3>& lattice_extent() const { return extent_; }
    bool periodic(int axis) const { return lattice_faces_[2 * axis].kind == FaceKind::periodic; }
    /// Whether the axis is split (its faces here are ghost layers, or walls at the lattice's ends).
    bool split(int axis) const { return grid_.ranks[axis] > 1; }
    /// The rank beyond face `side`, or -1 at a wall of the lattice (along an axis kept whole: -1, the
    /// kernel's wrap or wall).
    int neighbour(FaceSide side) const { return neighbours_[static_cast<int>(side)]; }

    /// The rank's block: its owned box and one ghost layer beyond every face with a neighbour, at the global
    /// coordinates (node positions equal the whole block's to the bit: the origin is a whole number).
    const BlockGeometry& geometry() const { return geometry_; }
    const BlockFaces& faces() const { return faces_; }
    /// Along each axis, the global index of the block's node 0 (lower - 1 with a ghost layer below, else
    /// lower): global node g is local node g - first(axis).
    int first(int axis) const { return first_[axis]; }
    /// Whether global node index `g` along `axis` is owned here.
    bool owns(int axis, int g) const { return g >= lower_[axis] && g < upper_[axis]; }
    /// The rank that owns global cell (y, z) (any x).
    int owner_of(int y, int z) const;
    /// Rows (j + ny k, local) of the owned box: the ones a step steps (CollideStreamArrays::stepped_rows).
    std::vector<std::uint8_t> owned_rows() const;

private:
    int rank_;
    RankGrid grid_;
    std::array<int, 3> extent_;
    BlockFaces lattice_faces_;
    std::array<int, 3> coordinates_{};
    std::array<int, 3> lower_{}, upper_{};
    std::array<int, 6> neighbours_{};
    std::array<int, 3> first_{};
    BlockGeometry geometry_;
    BlockFaces faces_{};
};

} // namespace capsim::fluid
