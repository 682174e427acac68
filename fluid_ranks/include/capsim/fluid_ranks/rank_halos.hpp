#pragma once
// The two halos of a rank's block (docs/architecture.md, "The fluid on several ranks"), exchanged with the
// neighbours of rank_grid.hpp's RankBox, y faces first, then z faces over the whole y extent (so that edges
// reach the diagonal neighbours through the faces):
//   - the lattice's: before each step, the ghost layer beyond a shared face gets the neighbour's outermost
//     owned layer, the 5 populations that point into this block, as stored (float or double: exact);
//   - the immersed boundary's: after the step, the velocity of eq. 14 in 2 layers beyond every shared face
//     (kernel_half_width), so that a node's whole stencil is at hand on the rank that owns it.

#include "capsim/fluid/block.hpp"
#include "capsim/fluid/rank_grid.hpp"

#include <cstdint>
#include <mpi.h>
#include <span>
#include <vector>

namespace capsim::fluid::ranks {

/// The ghost layers of a rank's block.
class PopulationHalo {
public:
    PopulationHalo(const RankBox& box, MPI_Comm comm);
    /// Fills every ghost layer of `block` (the rank's block of `box`) from the neighbours' current set:
    /// before the step that pulls from it. `step` names the step in a message about a silent neighbour.
    void exchange(Block& block, std::int64_t step);
    /// Bytes sent per exchange (both axes).
    std::size_t bytes_per_exchange(const Block& block) const;

private:
    void exchange_axis(Block& block, int axis, std::int64_t step);

    const RankBox* box_;
    MPI_Comm comm_;
    std::vector<unsigned char> send_[2], receive_[2];
};

/// The velocity field of a rank's owned box grown by 2 cells beyond every face shared with another rank:
/// the cells a stencil of an owned node reaches. SoA over geometry()'s cells, like a block field.
class VelocityFrame {
public:
    static constexpr int margin = 2;

    VelocityFrame(const RankBox& box, MPI_Comm comm);
    const BlockGeometry& geometry() const { return geometry_; }
    std::span<const double> field() const { return field_; }
    /// The frame index along `axis` of global cell `g` (wrapped into the lattice, as a stencil holds it)
    /// seen from this rank: its image within the margins. -1 if none is.
    int frame_index(int axis, int g) const;
    /// Copies the owned cells of the rows flagged in `rows` (the block's rows, local) from the block's
    /// velocity, then fills the margins from the neighbours (their owned cells of the same rows).
    void fill(const Block& block, std::span<const std::uint8_t> rows, std::int64_t step);

private:
    void exchange_axis(int axis, std::int64_t step);

    const RankBox* box_;
    MPI_Comm comm_;
    BlockGeometry geometry_;
    std::array<int, 3> lower_{}; // global index of frame cell 0 along each axis
    std::vector<double> field_;
    std::vector<double> send_[2], receive_[2];
};

} // namespace capsim::fluid::ranks
