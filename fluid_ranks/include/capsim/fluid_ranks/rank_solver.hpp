#pragma once
// One rank's share of the shear-flow solver of shear_flow.hpp on one grid split over ranks
// (docs/architecture.md, "The fluid on several ranks"). Every rank gets the positions and forces of the
// nodes whose stencils reach its velocity frame (its owned box and 2 cells beyond every shared face),
// computes their stencils on the whole lattice exactly as the one-process solver does, and then:
//   - spreads, in node order, each force into the cells it owns: a cell gets the same additions in the same
//     order as on one process, so the force field is the same to the bit, and no partial sums travel;
//   - steps its block (the ghost layers filled by PopulationHalo), which gives the same populations;
//   - interpolates the velocity of the nodes it owns (the node's cell below it, the stencil's second, is
//     an owned cell) from its VelocityFrame, the same values summed in the same order.
// So R ranks give the node velocities of one process bit for bit; only the mass, a sum over the cells
// taken in another order, differs in its last bits.

#include "capsim/fluid/block.hpp"
#include "capsim/fluid/immersed_boundary.hpp"
#include "capsim/fluid/rank_grid.hpp"
#include "capsim/fluid/shear_flow.hpp"
#include "capsim/fluid_ranks/rank_halos.hpp"

#include <cstdint>
#include <mpi.h>
#include <span>
#include <string>
#include <vector>

namespace capsim::fluid::ranks {

/// What a rank's step gives rank 0 besides its nodes' velocities: its share of the health and any error.
struct RankStepReport {
    double max_speed2 = -1.0;        ///< the step's largest |u|^2 over the owned rows (the summary's)
    std::int64_t max_speed_row = -1; ///< its row, global (j + ny k of the whole lattice)
    FastestNode fastest;             ///< the fastest node of that row, its cell global
    /// Of a step: the mass of each owned row as the step summed it, the owned rows in order (k, then j,
    /// ascending); of the setup: the density of each owned cell, row by row. Rank 0 sums the rows of all
    /// ranks in the one-process solver's order (RankTeam), which gives its mass to the bit.
    std::vector<double> row_values;
    std::string error;         ///< what went wrong on this rank in the step, "" if nothing
    long pid = 0;              ///< of the setup: the rank's process
    std::uint32_t machine = 0; ///< of the setup: machine_number() of its machine
};

class RankSolver {
public:
    /// Validates `config` (one grid only) and `grid`, and starts this rank's block from the linear shear as
    /// ShearFlowSolver does.
    RankSolver(const ShearFlowConfig& config, const RankGrid& grid, MPI_Comm comm);

    /// One coupling step on every rank, with the nodes `nodes` (their numbers in the whole mesh, ascending:
    /// every node whose stencil reaches this rank's velocity frame, RankTeam::advance) and their positions X
    /// and forces F (3 each). The nodes have been checked on rank 0 (in place, finite forces). What goes
    /// wrong in the step itself (a diverged cell) is returned in the report, so that every rank still meets
    /// its neighbours.
    RankStepReport advance(std::span<const std::int64_t> nodes, std::span<const double> X,
                           std::span<const double> F);
    /// The nodes this rank owns (their stencil's second cell is its own), ascending, and their velocities
    /// of the last advance() (3 each).
    const std::vector<std::int64_t>& owned_nodes() const { return owned_nodes_; }
    const std::vector<double>& owned_velocities() const { return owned_velocities_; }

    /// What rank 0 needs of this rank's initial state, as one process's summarize() takes it: the density of
    /// every owned cell (the owned rows in order, each along x) and the largest |u|^2 of the velocity field
    /// over the owned cells (the first in cell order), its global row and that row's fastest node.
    RankStepReport initial_report() const;
    const RankBox& box() const { return box_; }
    const ShearFlowConfig& config() const { return config_; }
    Block& block() { return block_; }
    const Block& block() const { return block_; }
    std::int64_t step() const { return step_; }
    void set_step(std::int64_t step) { step_ = step; }
    /// After a restore: the next advance() clears the whole force field (the last stencils are not saved).
    void forget_stencils() { force_field_dirty_ = true; }
    /// Seconds of the last advance(): immersed boundary, lattice, halos.
    const FluidStepTimes& last_step_times() const { return times_; }
    /// Whether the last advance() got as far as its first message to a neighbour: an error after that
    /// leaves the ranks out of step (an error before it comes to every rank alike).
    bool met_neighbours() const { return met_neighbours_; }
    /// Bytes this rank sent its neighbours in the last advance() (both halos).
    std::size_t halo_bytes() const { return halo_bytes_; }

private:
    void map_stencils(std::span<const std::int64_t> nodes, std::span<const double> F);

    ShearFlowConfig config_;
    BlockGeometry lattice_;
    BlockFaces lattice_faces_;
    RankBox box_;
    MPI_Comm comm_;
    Block block_;
    PopulationHalo population_halo_;
    VelocityFrame frame_;
    std::vector<std::uint8_t> owned_rows_;
    std::vector<double> row_masses_;          // per row of the block, written for the owned rows
    std::vector<NodeStencil> stencils_;       // every node's, on the whole lattice
    std::vector<NodeStencil> local_stencils_; // the nodes with an owned cell, in the block's cells
    std::vector<NodeStencil> previous_local_; // last step's, for clearing
    std::vector<NodeStencil> frame_stencils_; // the owned nodes, in the frame's cells
    std::vector<double> local_forces_;        // the forces of local_stencils_' nodes
    std::vector<double> owned_velocities_;    // the velocities of owned_nodes_
    std::vector<std::int64_t> owned_nodes_;
    std::vector<std::uint8_t> forced_rows_;
    std::vector<std::uint8_t> reached_rows_; // the whole lattice's rows the given nodes' stencils reach
    bool force_field_dirty_ = false;
    bool met_neighbours_ = false;
    std::int64_t step_ = 0;
    FluidStepTimes times_;
    std::size_t halo_bytes_ = 0;
};

} // namespace capsim::fluid::ranks
