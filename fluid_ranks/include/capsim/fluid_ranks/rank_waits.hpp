#pragma once
// Waiting for other ranks without waiting for ever (docs/architecture.md, "The fluid on several ranks"): a
// rank that dies or hangs must stop the run within seconds, named. Rank 0 waits for the others' halos and
// results at most rank_silence_limit_s and then names the ranks that sent nothing; the other ranks wait for
// rank 0's next command as long as it takes (the coupler watches rank 0, and mpirun ends the others when it
// goes). Every wait polls with short naps: on an oversubscribed machine a spinning wait takes the core of
// the rank it waits for.

#include <mpi.h>
#include <span>
#include <string>
#include <vector>

namespace capsim::fluid::ranks {

/// How long rank 0 waits for another rank's part of a step before naming it: far longer than the ranks
/// of one step drift apart (they do equal work and meet twice a step), short enough that a hung rank
/// stops the run within 5 s.
inline constexpr double rank_silence_limit_s = 2.0;

/// Message tags of the point-to-point traffic, one per kind (the halos add 2 axis + side).
enum RankTag : int { population_halo = 100, velocity_halo = 200, step_result = 300, state_rows = 400 };

/// Waits for every request, at most rank_silence_limit_s when `limited`. peers[i] is the rank that request
/// i waits for. Throws capsim::Error naming the ranks whose requests did not complete and `what` they were
/// to send ("its halo of step 12").
void wait_for(std::span<MPI_Request> requests, std::span<const int> peers, const std::string& what,
              bool limited = true);

/// Receives the next message of `tag` from rank `from` whatever its size (polled, at most
/// rank_silence_limit_s when `limited`), as bytes. Throws capsim::Error naming the rank and `what` when
/// none comes.
std::vector<unsigned char> receive_from(MPI_Comm comm, int from, int tag, const std::string& what,
                                        bool limited = true);

/// Throws capsim::Error with `what` and MPI's own words unless `code` is MPI_SUCCESS.
void check_mpi(int code, const char* what);

} // namespace capsim::fluid::ranks
