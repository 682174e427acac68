#pragma once
// The blocks of a fluid, coarsest first, each with the fills of its faces (ghost_fill.hpp), advanced
// together one fine step at a time: what ShearFlowSolver holds, whatever the number of blocks
// (docs/architecture.md, "A block's faces and their fills"). The last block is the finest, where the
// immersed boundary works. Two implementations today: one block, and the two-level lattice (its levels are
// the refinement code's own, refinement.hpp). One block split over MPI ranks is fluid_ranks' RankSolver.

#include "capsim/core/state_archive.hpp"
#include "capsim/fluid/block.hpp"
#include "capsim/fluid/ghost_fill.hpp"
#include "capsim/fluid/lattice_boltzmann.hpp"
#include "capsim/fluid/refinement.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace capsim::fluid {

/// Where one fine step of a block set spent its time, in seconds (ShearFlowSolver's FluidStepTimes).
struct BlockSetTimes {
    double lattice = 0.0;   ///< collide-stream of every block that stepped
    double interface = 0.0; ///< the fills that are more than the kernel's own wrap (the coarse-to-fine one)
    double ahead = 0.0;     ///< done by prepare_next_step() for this step
};

class BlockSet {
public:
    virtual ~BlockSet() = default;

    /// Every block, coarsest first; the last is the finest.
    const std::vector<Block*>& blocks() const { return blocks_; }
    Block& finest() const { return *blocks_.back(); }
    /// The fills of the finest block's faces: the immersed boundary's stencils cross them or keep off them.
    virtual FaceFills finest_fills() = 0;
    /// Block b as a message names it: "" for a lone block, "coarse block ", "fine block ".
    virtual std::string block_name(std::size_t b) const = 0;
    /// Where the finest block lies, appended to a refused immersed-boundary node: "" or " (the fine block of
    /// the refinement box ...)".
    virtual std::string finest_context() const = 0;

    /// Sets every block to the post-collision state of the flow (initialize_flow).
    virtual void initialize(const std::function<FlowState(const std::array<double, 3>&)>& state) = 0;
    /// One fine step: every block that is due steps through its fills, the finest with its force field
    /// (forced_rows: sparse forcing, CollideStreamArrays::forced_rows). Returns the finest block's summary;
    /// `times` gets the step's split.
    virtual StepSummary advance(const std::uint8_t* forced_rows, BlockSetTimes& times) = 0;
    /// The latest step's summary of every block, coarsest first, the finest's being `finest`.
    virtual std::vector<const StepSummary*> summaries(const StepSummary& finest) const = 0;
    /// Does ahead what the next advance() would do first without the finest block's force (the coarse step
    /// and the interface, TwoLevelLattice::prepare_even_step); nothing on one block.
    virtual void prepare_next_step() {}
    /// Gives every block all it holds for output (TwoLevelLattice::complete); the velocity of the finest
    /// block is the caller's (compute_velocity).
    virtual void complete() {}
    /// The mass when the steps' own sums do not give it: on two levels the sweep over both blocks
    /// (TwoLevelLattice::totals, about a step's memory traffic, so taken now and then); nothing on one block,
    /// whose step sums its mass as it goes (StepSummary::mass).
    virtual std::optional<double> swept_mass() const { return std::nullopt; }
    /// Saves or restores every block (and the interface's history) under the names the solver's checkpoints
    /// have always had: "block/..." for one block, TwoLevelLattice::serialize's for two.
    virtual void serialize(StateArchive& archive) = 0;

protected:
    std::vector<Block*> blocks_;
};

/// One block: the solver's box, its periodic faces wrapped in the kernel, its walls bounce-back.
class SingleBlockSet final : public BlockSet {
public:
    SingleBlockSet(const BlockGeometry& geometry, const BlockFaces& faces, double tau, int threads,
                   PopulationPrecision precision);
    FaceFills finest_fills() override { return fills_; }
    std::string block_name(std::size_t) const override { return ""; }
    std::string finest_context() const override { return ""; }
    void initialize(const std::function<FlowState(const std::array<double, 3>&)>& state) override;
    StepSummary advance(const std::uint8_t* forced_rows, BlockSetTimes& times) override;
    std::vector<const StepSummary*> summaries(const StepSummary& finest) const override { return {&finest}; }
    void serialize(StateArchive& archive) override { block_.serialize(archive, "block"); }

private:
    Block block_;
    FaceFills fills_;
};

/// The two-level lattice: the coarse block and the fine block of the refinement box.
class TwoLevelBlockSet final : public BlockSet {
public:
    TwoLevelBlockSet(const BlockGeometry& coarse, const BlockFaces& coarse_faces, double tau_fine,
                     const RefinementBox& box, int threads, PopulationPrecision precision);
    FaceFills finest_fills() override { return lattice_.fine_fills(); }
    std::string block_name(std::size_t b) const override { return b == 0 ? "coarse block " : "fine block "; }
    std::string finest_context() const override;
    void initialize(const std::function<FlowState(const std::array<double, 3>&)>& state) override;
    StepSummary advance(const std::uint8_t* forced_rows, BlockSetTimes& times) override;
    std::vector<const StepSummary*> summaries(const StepSummary& finest) const override {
        return {&lattice_.coarse_summary(), &finest};
    }
    void prepare_next_step() override { lattice_.prepare_even_step(); }
    void complete() override { lattice_.complete(); }
    std::optional<double> swept_mass() const override { return lattice_.totals().mass; }
    void serialize(StateArchive& archive) override { lattice_.serialize(archive); }
    const TwoLevelLattice& lattice() const { return lattice_; }

private:
    TwoLevelLattice lattice_;
    double ahead_counted_ = 0.0; // InterfaceTimes::ahead at the end of the last advance()
};

} // namespace capsim::fluid
