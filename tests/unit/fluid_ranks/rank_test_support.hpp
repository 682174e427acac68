#pragma once
// What the test files of test_fluid_ranks share (one executable; main() is in test_fluid_ranks.cpp): rank 0
// runs the Catch2 cases and makes a team per case; the other ranks serve each team in serve_other_rank.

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

/// Rank 0 tells the others whether another team follows (1) or the tests are done (0).
inline void announce(std::int64_t more) {
    MPI_Bcast(&more, 1, MPI_INT64_T, 0, MPI_COMM_WORLD);
}

/// Whether the other ranks are in serve_other_rank, waiting for rank 0's next command: from a team's
/// making until its end (its stop command), and after a refused setup too (nothing told them to stop),
/// when the next team must not announce itself again.
inline bool& others_serving() {
    static bool serving = false;
    return serving;
}

/// Ends a team (its destructor stops the other ranks' serve_other_rank).
struct EndTeam {
    void operator()(capsim::fluid::ranks::RankTeam* team) const {
        delete team;
        others_serving() = false;
    }
};
using Team = std::unique_ptr<capsim::fluid::ranks::RankTeam, EndTeam>;

inline Team make_team(const capsim::fluid::ShearFlowConfig& config,
                      std::optional<capsim::fluid::RankGrid> grid = std::nullopt) {
    if (!others_serving()) {
        announce(1);
        others_serving() = true;
    }
    return Team(new capsim::fluid::ranks::RankTeam(config, grid, MPI_COMM_WORLD));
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

/// Rank 0, before it announces the end: if a refused setup left the other ranks serving, a last team
/// stops them.
inline void stop_serving_ranks() {
    if (others_serving()) {
        const int size = world_size();
        Team last = make_team(box(8, 4 * size, 8), capsim::fluid::RankGrid{{1, size, 1}});
    }
}

} // namespace rank_tests
