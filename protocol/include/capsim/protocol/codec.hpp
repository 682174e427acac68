#pragma once
// The wire form of a Message (PROTOCOL.md §2): frame 0 a little-endian binary header (magic "CPSM",
// version, type, step, time, array descriptors), frame 1 the attributes as "key=value\n" lines, then one
// raw little-endian frame per array. decode() validates every size and type before it trusts any of them.

#include "capsim/protocol/message.hpp"

#include <cstddef>
#include <span>
#include <vector>

namespace capsim::protocol {

using Frame = std::vector<std::byte>;
using FrameView = std::span<const std::byte>;

inline constexpr std::size_t header_fixed_bytes = 40;
inline constexpr std::size_t array_descriptor_bytes = 32;
inline constexpr std::size_t max_arrays_per_message = 64;
inline constexpr std::size_t max_attribute_bytes = 1u << 20;

/// The frames of `message`, ready to send as one ZeroMQ multipart message.
std::vector<Frame> encode(const Message& message);

/// The message in `frames`; throws capsim::Error saying what is malformed (and, for another protocol
/// version, both versions).
Message decode(std::span<const FrameView> frames);

} // namespace capsim::protocol
