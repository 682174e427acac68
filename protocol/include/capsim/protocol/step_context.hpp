#pragma once
// What a participant's work may ask of whatever serves it (PROTOCOL.md §8): a heartbeat while a long step
// computes, and a task to run while it waits for the next request. An Endpoint serves a participant process
// over a socket; protocol::InProcessLink serves one in the coupler's own process (in_process_link.hpp).

#include <cstdint>
#include <functional>

namespace capsim::protocol {

class StepContext {
public:
    virtual ~StepContext() = default;
    /// Tells the coupler that the participant is alive at `step` (a heartbeat when one is due).
    virtual void keep_alive(std::int64_t step) = 0;
    /// A task to run while the participant waits for its next request (the fluid's work ahead).
    virtual void set_idle_task(std::function<void()> task) = 0;
};

} // namespace capsim::protocol
