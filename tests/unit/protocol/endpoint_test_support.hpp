#pragma once
// What the endpoint tests (test_endpoint.cpp) and the doorbell's (test_doorbell.cpp) share: short deadlines,
// a clock, and a step message (their private folders are capsim::TemporaryFolder's).
#include "capsim/protocol/endpoint.hpp"
#include "capsim/protocol/message.hpp"

#include <chrono>
#include <cstdint>
#include <vector>

namespace capsim::protocol::testing {

using namespace std::chrono_literals;

inline EndpointOptions quick(std::chrono::milliseconds timeout) {
    EndpointOptions options;
    options.receive_timeout = timeout;
    options.heartbeat_interval = 100ms;
    options.connection_timeout = 1000ms;
    return options;
}

inline double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

inline Message positions_message(std::int64_t step) {
    Message m(MessageType::step, step, static_cast<double>(step));
    const std::vector<double> x{0.0, 1.0, 2.0};
    m.add_f64("positions", x, 3);
    return m;
}

} // namespace capsim::protocol::testing
