#pragma once
// The coupler's whole run (docs/architecture.md, the coupling loop): a link per participant from a
// LinkFactory, their setups, then for each fine time step n the coupling step (coupling_step.hpp)
//   1. membrane <- X^n;  F^n, energy -> coupler
//   2. fluid <- X^n, F^n;  U^n, health -> coupler
//   3. the observers (run_observer.hpp): diagnostics, outputs, guards;  X^{n+1} = X^n + dt U^n (eq. 4)
// and stop everything cleanly at the end, on a signal, or when anything fails. Checkpoints of all three
// processes on the case's schedule and before a stop by a signal; a restart goes on from the newest.

#include "capsim/coupler/case_config.hpp"
#include "capsim/coupler/participant_links.hpp"

#include <filesystem>
#include <memory>

namespace capsim::coupler {

class CouplerRun {
public:
    /// Prepares the run of `config` in `run_dir` (which must exist): derives the numbers, builds the mesh.
    /// With `restart`, the run goes on from the newest complete checkpoint in run_dir/checkpoint
    /// (checkpoints.hpp), which must belong to this case file and this build. The participants are reached
    /// through `links`; none: sockets for the processes the launcher starts. Throws capsim::Error for a
    /// case that cannot run or a checkpoint that cannot be restored.
    CouplerRun(CaseConfig config, std::filesystem::path run_dir, bool restart = false,
               std::unique_ptr<LinkFactory> links = nullptr);
    ~CouplerRun();
    CouplerRun(const CouplerRun&) = delete;
    CouplerRun& operator=(const CouplerRun&) = delete;

    /// Runs to kt_end. Returns the process exit status: 0 when done, 2 after a failure (reported on
    /// stderr, the participants aborted), 128 + signal after SIGINT/SIGTERM. Outputs are flushed in
    /// every case.
    int run();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace capsim::coupler
