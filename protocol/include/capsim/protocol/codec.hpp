#pragma once
// The wire form of a Message (PROTOCOL.md §2): frame 0 a little-endian binary header (magic "CPSM",
// version, type, step, time, array descriptors), frame 1 the attributes as "key=value\n" lines, then one
// raw little-endian frame per array. decode() validates every size and type before it trusts any of them.
// With a shared segment (shared_segment.hpp, PROTOCOL.md §2.4) an array's values may lie in the sender's
// half of the segment instead: its descriptor says so, and its frame holds the 8-byte offset.
// Neither side copies an inline array's values: encode() hands out views of the arrays' own storage, and
// decode() given the frames' storage makes arrays that view the received frames.

#include "capsim/protocol/message.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace capsim::protocol {

using Frame = std::vector<std::byte>;
using FrameView = std::span<const std::byte>;

inline constexpr std::size_t header_fixed_bytes = 40;
inline constexpr std::size_t array_descriptor_bytes = 32;
inline constexpr std::size_t max_arrays_per_message = 64;
inline constexpr std::size_t max_attribute_bytes = 1u << 20;

/// Arrays in a shared half start at multiples of this (PROTOCOL.md §2.4); SharedSegment::size_for sizes a
/// segment for the same layout.
inline constexpr std::size_t shared_array_alignment = 64;

/// `value` rounded up to a multiple of `multiple`.
constexpr std::size_t round_up(std::size_t value, std::size_t multiple) {
    return (value + multiple - 1) / multiple * multiple;
}

/// Where an array's values travel (the descriptor's field at 28: PROTOCOL.md §2.1).
enum class ArrayPlacement : std::uint32_t { inline_frame = 0, shared_segment = 1 };

/// One frame of an encoded message: bytes the encoder wrote (the header, the attributes, an offset into a
/// shared segment), or an inline array's values where its Array keeps them.
struct OutFrame {
    Frame written;
    std::span<const std::byte> viewed;
    std::shared_ptr<const void> storage; ///< keeps `viewed` alive; null for a written frame

    std::span<const std::byte> bytes() const {
        return storage ? viewed : std::span<const std::byte>(written);
    }
};

/// The frames of `message`, ready to send as one ZeroMQ multipart message. With a non-empty `shared`
/// (the sender's half of a shared segment) the arrays are written there, each at a 64-byte boundary, when
/// all of them fit; otherwise they go inline, as views of the arrays (no copy).
std::vector<OutFrame> encode(const Message& message, std::span<std::byte> shared = {});

/// The message in `frames`; throws capsim::Error saying what is malformed (and, for another protocol
/// version, both versions). `shared`: the sender's half of the agreed shared segment, if there is one;
/// an array placed there without one, or reaching past its end, is malformed, and an array read from it
/// is copied (the peer writes its half again after the reply). `frames_storage`: what keeps the frames'
/// bytes alive; given, an inline array whose frame is aligned for its values views the frame instead of
/// being copied.
Message decode(std::span<const FrameView> frames, std::span<const std::byte> shared = {},
               std::shared_ptr<const void> frames_storage = {});

} // namespace capsim::protocol
