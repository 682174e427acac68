#pragma once
// What the test files of test_fluid_ranks share (one executable; main() is in test_fluid_ranks.cpp): rank 0
// runs the Catch2 cases and makes a team per case; the other ranks serve every team in serve_other_rank.

#include "capsim/fluid/rank_grid.hpp"
#include "capsim/fluid/shear_flow.hpp"
#include "capsim/fluid_ranks/rank_team.hpp"

#include <cstdint>
#include <memory>
#include <mpi.h>
#include <optional>

namespace rank_tests {

inline int world_size() {
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    return size;
}

/// A team of every rank (the other ranks serve it in serve_other_rank, as they serve team after team until
/// main() releases them); a refused setup ends the team on every rank before it throws.
using Team = std::unique_ptr<capsim::fluid::ranks::RankTeam>;

inline Team make_team(const capsim::fluid::ShearFlowConfig& config,
                      std::optional<capsim::fluid::RankGrid> grid = std::nullopt) {
    return std::make_unique<capsim::fluid::ranks::RankTeam>(config, grid, MPI_COMM_WORLD);
}

inline capsim::fluid::ShearFlowConfig box(int nx, int ny, int nz) {
    capsim::fluid::ShearFlowConfig c;
    c.nx = nx;
    c.ny = ny;
    c.nz = nz;
    c.tau = 0.8;
    c.shear_rate = 0.002;
    c.threads = 1;
    return c;
}

} // namespace rank_tests
