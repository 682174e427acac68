#pragma once
// The doorbell of a shared segment (PROTOCOL.md §2.5). Once it is agreed, a step and its reply travel whole
// through the segment: the writer puts the message's frames in the mailbox at the end of its half, bumps a
// futex word there and wakes the reader, which sleeps on that word instead of waiting for ZeroMQ's I/O
// threads to pass the message along (on one host a futex round trip costs a fifth of a ZeroMQ one:
// docs/performance.md, "What the exchange wait is"). Every other message still goes over ZeroMQ, and its
// sender bumps the word after it too, so that one wait serves both ways in.
//
// A mailbox (doorbell_mailbox_bytes, the last bytes of the half) is written by the half's writer only:
//   offset  0  uint32  bell: bumped after every message to the reader but heartbeats (the futex word)
//   offset  8  uint64  socket_messages: the messages other than heartbeats it sent over ZeroMQ
//   offset 16  uint64  posted: the messages it posted in the mailbox
//   offset 64  the last message posted: uint32 frame count n, n uint32 frame sizes, then the n frames,
//              each at an 8-byte boundary
// A message is posted only after the reader answered the one before it (steps and replies alternate), so
// the reader copies a record out while nobody writes it.

#include "capsim/protocol/codec.hpp"
#include "capsim/protocol/shared_segment.hpp"

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace capsim::protocol::detail {

/// A message's frames copied out of a mailbox, and the storage they view.
struct PostedFrames {
    std::shared_ptr<const std::vector<std::byte>> storage;
    std::vector<FrameView> frames;
};

/// Throws capsim::Error unless each half of a segment of `segment_bytes` holds a mailbox.
void verify_doorbell_room(std::size_t segment_bytes);

class Doorbell {
public:
    /// The doorbell of `segment` for the end that writes the `outgoing` half.
    Doorbell(std::shared_ptr<SharedSegment> segment, SharedDirection outgoing);

    /// The part of `direction`'s half that carries arrays: all of it but its mailbox.
    std::span<std::byte> arrays(SharedDirection direction) const;

    /// Posts `frames` in the outgoing mailbox and rings. False, with nothing written, when they do not fit.
    bool post(const std::vector<OutFrame>& frames);
    /// Counts a message just sent over ZeroMQ and rings, so that a reader asleep on the bell wakes for it.
    void ring_for_socket_message();

    /// The incoming bell, read before looking for a message; wait() sleeps only while it still holds this.
    std::uint32_t bell() const;
    /// The message posted since the last call, if one was. Throws capsim::Error when the record is
    /// malformed or more than one message was posted without an answer.
    std::optional<PostedFrames> take();
    /// Counts a message (not a heartbeat) received over ZeroMQ.
    void count_socket_message() { ++socket_messages_read_; }
    /// Whether the peer has sent more messages over ZeroMQ than were counted: one is on its way there.
    bool socket_message_due() const;
    /// Takes every message the peer counts as sent over ZeroMQ as read: after a whole wait in which none
    /// came, its count is not to be trusted.
    void forget_socket_messages();
    /// Sleeps until the incoming bell differs from `seen`, `timeout` passes, or a signal arrives.
    void wait(std::uint32_t seen, std::chrono::nanoseconds timeout) const;

private:
    std::shared_ptr<SharedSegment> segment_; // keeps the mailboxes mapped
    std::byte* outgoing_box_ = nullptr;      // the mailbox this end writes
    std::byte* incoming_box_ = nullptr;      // the mailbox its peer writes
    std::uint64_t posted_taken_ = 0;
    std::uint64_t socket_messages_read_ = 0;
};

} // namespace capsim::protocol::detail
