#pragma once
// What both sides of the session (session.cpp: the coupler's link; serve.cpp: the participant's server)
// share.

#include "capsim/protocol/message.hpp"
#include "capsim/protocol/session.hpp"

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

namespace capsim::protocol::detail {

// A participant waits at most this long, after its last ack, for the coupler to hang up
// (Endpoint::await_peer_gone): the ack leaves in microseconds, and the coupler closes at its exit, usually
// within a few hundred milliseconds of reading it; a coupler that stays longer costs its participants this.
inline constexpr std::chrono::milliseconds last_ack_wait{500};

/// The size of the shared segment a setup asks for (shared_memory_bytes), range-checked.
inline std::size_t requested_segment_bytes(const Message& setup) {
    return static_cast<std::size_t>(setup.integer_in(shared_memory_bytes_key, 128, std::int64_t{1} << 40));
}

inline Message error_message(const Message& about, const std::string& code, const std::string& text) {
    Message reply(MessageType::error, about.step(), about.time());
    reply.set("code", code).set("text", text);
    return reply;
}

} // namespace capsim::protocol::detail
