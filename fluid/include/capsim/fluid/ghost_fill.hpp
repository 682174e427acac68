#pragma once
// What fills a face of a block: one interface for every source of the cells beyond a face
// (docs/architecture.md, "A block's faces and their fills"). A face is either a wall (bounce-back, resolved
// in collide-stream's gather: no fill) or filled by a GhostFill, which serves the two users of the cells
// beyond a face:
//   - the lattice: before the block's step the fill provides the ghost layer's inward populations (or says
//     that the kernel's gather resolves the face itself: the periodic wrap of a whole block), and after the
//     step it takes what its source needs back;
//   - the immersed boundary: a stencil that reaches across the face either lands in a cell of the same block
//     (same_block_cell: the periodic wrap), or in a ghost cell of a GhostFrame, which the fill fills forward
//     (fill_cells: interpolation reads it) or sums back into its owner (sum_cells: spreading wrote it).
//
// Implementations: PeriodicFill (here), the coarse-to-fine interface (TwoLevelLattice's, refinement.hpp).
// A neighbouring block on another MPI rank is filled by fluid_ranks' PopulationHalo, whose immersed boundary
// works on the whole lattice's cells instead of a frame (docs/architecture.md, "The fluid on several ranks").

#include "capsim/fluid/block.hpp"
#include "capsim/fluid/lattice_boltzmann.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <string>

namespace capsim::fluid {

/// What a fill gives the block's next collide_stream (collide_stream(Block&, ...)): values it stores in
/// place of its own on the ghost layer, and nodes whose pulled populations it copies out for the fill.
struct StepFill {
    PopulationCapture* capture = nullptr;
    const PopulationOverlay* overlay = nullptr;
    int overlay_set = 0;
};

class GhostFrame;

class GhostFill {
public:
    virtual ~GhostFill() = default;
    /// For messages: "periodic wrap", "coarse-to-fine interface", ...
    virtual std::string name() const = 0;

    // The lattice.
    /// Before the block's step: fills the ghost layer of the faces it serves, or nothing where the kernel's
    /// gather resolves them (FaceKind::periodic), and says what the step stores and captures for it.
    virtual StepFill before_step(Block& block) = 0;
    /// After the block's step: takes from it what the fill's source needs (a coarser block's restriction,
    /// a rank neighbour's send).
    virtual void after_step(Block& block) = 0;

    // The immersed boundary.
    /// Whether a stencil may reach across the face. If not, nodes keep kernel_half_width spacings from the
    /// plane at ghost_depth() spacings inside the block face: the ghost layer the fill overwrites.
    virtual bool stencils_cross() const = 0;
    virtual double ghost_depth() const { return 0.5; }
    /// For the cell at `index` along the face's axis, beyond the face (index < 0 or >= extent, at most
    /// kernel_half_width away): the index of the cell of this same block that it is, or -1 when another
    /// block owns it (its values then live in a GhostFrame's ghost cells).
    virtual int same_block_cell(int index, int extent) const = 0;
    /// Forward: the ghost cells beyond `side` of `field` (a frame field, SoA, 3 components) from their owner.
    virtual void fill_cells(const GhostFrame& frame, FaceSide side, std::span<double> field) const = 0;
    /// Reverse, summing: adds the ghost cells beyond `side` of `field` into their owner's cells and zeroes
    /// them (the force spread into them).
    virtual void sum_cells(const GhostFrame& frame, FaceSide side, std::span<double> field) const = 0;
};

/// The fill of each face of a block, indexed by FaceSide; nullptr for a wall. A fill may serve several
/// faces of the same block (the coarse-to-fine interface serves all six in one pass); it is then called
/// once per step, at its first face.
using FaceFills = std::array<GhostFill*, 6>;

/// How a periodic fill reaches the lattice.
enum class PeriodicLayout {
    /// The kernel's gather wraps by index arithmetic (the face is FaceKind::periodic): no ghost layer, no
    /// copy. What every solver uses: a ghost layer costs more than the 5% bench_lbm allows
    /// (docs/performance.md, "The periodic wrap as a ghost layer").
    in_kernel,
    /// The block carries a ghost layer on the face (FaceKind::interface; one more node on each side of the
    /// axis than the period): before each step the 5 populations that point into the block, of the owned
    /// layer at the other end of the period, are copied into it over the block's whole extent in the other
    /// axes (with the faces taken in FaceSide order, edges and corners come through too).
    ghost_layer,
};

/// The periodic wrap of one face as a fill: the cells beyond it are the block's own at the other end of
/// the axis.
class PeriodicFill final : public GhostFill {
public:
    PeriodicFill(FaceSide side, PeriodicLayout layout);
    std::string name() const override { return "periodic wrap"; }
    StepFill before_step(Block& block) override;
    void after_step(Block&) override {}
    bool stencils_cross() const override { return true; }
    int same_block_cell(int index, int extent) const override { return (index % extent + extent) % extent; }
    void fill_cells(const GhostFrame& frame, FaceSide side, std::span<double> field) const override;
    void sum_cells(const GhostFrame& frame, FaceSide side, std::span<double> field) const override;
    PeriodicLayout layout() const { return layout_; }

private:
    FaceSide side_;
    PeriodicLayout layout_;
};

/// The fills of a block with these faces whose periodic faces wrap in the kernel: a PeriodicFill
/// (in_kernel) for each periodic face, `interface` (may be nullptr) for each interface face, nullptr for a
/// wall. The periodic fills are shared, stateless objects.
FaceFills default_fills(const BlockFaces& faces, GhostFill* interface = nullptr);

/// Calls before_step of every distinct fill of `fills` once, in face order, and merges what they give
/// (at most one may give a capture, at most one an overlay: checked).
StepFill fill_before_step(const FaceFills& fills, Block& block);
/// Calls after_step of every distinct fill once, in face order.
void fill_after_step(const FaceFills& fills, Block& block);

/// The cells of a block grown by kernel_half_width ghost cells beyond every face whose fill lets
/// stencils cross: the index space in which the immersed boundary spreads into and interpolates from ghost
/// cells (compute_stencils with a frame). A frame field is SoA like a block field, over geometry()'s cells.
class GhostFrame {
public:
    GhostFrame(const BlockGeometry& block, const FaceFills& fills);

    /// The block's geometry grown by the margins (origin moved down by the low margins).
    const BlockGeometry& geometry() const { return frame_; }
    const BlockGeometry& block() const { return block_; }
    /// Ghost cells beyond face `side`: kernel_half_width or 0.
    int margin(FaceSide side) const { return margin_[static_cast<int>(side)]; }
    std::int64_t cells() const { return frame_.cells(); }
    /// The frame index of block cell (i, j, k) (indices beyond the block reach the ghost cells).
    std::int64_t frame_cell(int i, int j, int k) const {
        return frame_.cell_index(i + margin_[0], j + margin_[2], k + margin_[4]);
    }

    /// Block field (SoA, 3 * block cells) into the owned cells of a frame field; the ghost cells are zeroed.
    void copy_in(std::span<const double> block_field, std::span<double> frame_field) const;
    /// The owned cells of a frame field back into a block field.
    void copy_out(std::span<const double> frame_field, std::span<double> block_field) const;
    /// Every face's fill_cells, x faces first (so that the y and z fills carry the x ghost cells to the
    /// edges and corners), then y, then z.
    void fill(const FaceFills& fills, std::span<double> frame_field) const;
    /// Every face's sum_cells in the reverse order: z, then y, then x.
    void sum(const FaceFills& fills, std::span<double> frame_field) const;

private:
    BlockGeometry block_;
    BlockGeometry frame_;
    std::array<int, 6> margin_{};
};

} // namespace capsim::fluid
