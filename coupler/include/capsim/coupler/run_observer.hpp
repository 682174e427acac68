#pragma once
// What watches a coupled run (docs/architecture.md, the coupling loop). The coupling loop is one step (the
// exchange with the participants and the integration of the nodes, coupling_step.hpp) plus a list of
// observers, after waLBerla's time loop: diagnostic rows, surfaces, fluid fields, the Mach guard, progress,
// the recording's flushes. The loop knows nothing of what an observer does; adding an output is one new
// observer and one line where the run makes its list (coupler_run.cpp).

#include "capsim/core/state_archive.hpp"
#include "capsim/protocol/step_messages.hpp"

#include <cstdint>
#include <span>

namespace capsim::coupler {

/// The run at step n after the exchange and before the integration: what every observer sees.
struct StepState {
    std::int64_t step = 0;                                 ///< n
    double kt = 0;                                         ///< n k dt
    bool last = false;                                     ///< the run's last step
    std::span<const double> positions;                     ///< X^n, N x 3
    const protocol::MembraneStepReply* membrane = nullptr; ///< the membrane's reply, read
    const protocol::FluidStepReply* fluid = nullptr;       ///< the fluid's reply, read
};

class RunObserver {
public:
    virtual ~RunObserver() = default;
    /// Whether after_step() runs at step n.
    virtual bool due(std::int64_t n) const = 0;
    /// Whether step n must ask the membrane for its element tensions (surfaces write them).
    virtual bool wants_tensions(std::int64_t /*n*/) const { return false; }
    /// Watches step n; a capsim::Error stops the run at this step.
    virtual void after_step(const StepState& state) = 0;
    /// Saves or restores what the observer carries from step to step (checkpoints).
    virtual void serialize(StateArchive& /*archive*/) {}
    /// Puts what was written so far on the disk (before a checkpoint).
    virtual void flush() {}
    /// Ends the observer's outputs; a failure is reported as an incomplete output.
    virtual void close() {}
};

} // namespace capsim::coupler
