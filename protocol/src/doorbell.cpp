#include "doorbell.hpp"

#include "capsim/core/error.hpp"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace capsim::protocol::detail {

namespace {

// The mailbox's fields (doorbell.hpp), as offsets from its start.
constexpr std::size_t bell_offset = 0;
constexpr std::size_t socket_messages_offset = 8;
constexpr std::size_t posted_offset = 16;
constexpr std::size_t record_offset = 64;
constexpr std::size_t record_capacity = doorbell_mailbox_bytes - record_offset;
constexpr std::size_t frame_alignment = 8;

/// The bytes of a record's frame count and sizes for `frames` frames: where its first frame starts.
std::size_t frame_table_bytes(std::size_t frames) {
    return round_up(sizeof(std::uint32_t) * (1 + frames), frame_alignment);
}

SharedDirection other(SharedDirection direction) {
    return direction == SharedDirection::to_participant ? SharedDirection::to_coupler
                                                        : SharedDirection::to_participant;
}

std::byte* mailbox(SharedSegment& segment, SharedDirection direction) {
    const std::span<std::byte> half = segment.half(direction);
    return half.data() + half.size() - doorbell_mailbox_bytes;
}

// The fields are shared with another process through the mapping: each is accessed atomically, in place,
// which is sound between processes only for atomics that need no lock.
static_assert(std::atomic_ref<std::uint32_t>::is_always_lock_free);
static_assert(std::atomic_ref<std::uint64_t>::is_always_lock_free);
template <class T>
std::atomic_ref<T> field(std::byte* box, std::size_t offset) {
    return std::atomic_ref<T>(*reinterpret_cast<T*>(box + offset));
}

std::uint32_t* bell_word(std::byte* box) {
    return reinterpret_cast<std::uint32_t*>(box + bell_offset);
}

void ring(std::byte* box) {
    field<std::uint32_t>(box, bell_offset).fetch_add(1, std::memory_order_release);
    // Not FUTEX_PRIVATE_FLAG: the reader is another process mapping the same file.
    ::syscall(SYS_futex, bell_word(box), FUTEX_WAKE, 1, nullptr, nullptr, 0);
}

} // namespace

void verify_doorbell_room(std::size_t segment_bytes) {
    CAPSIM_VERIFY(segment_bytes / 2 > doorbell_mailbox_bytes,
                  "a shared segment of " << segment_bytes << " bytes has no room for the doorbell's "
                                         << "mailboxes of " << doorbell_mailbox_bytes
                                         << " bytes, one per half");
}

Doorbell::Doorbell(std::shared_ptr<SharedSegment> segment, SharedDirection outgoing)
    : segment_(std::move(segment)) {
    verify_doorbell_room(segment_->size());
    outgoing_box_ = mailbox(*segment_, outgoing);
    incoming_box_ = mailbox(*segment_, other(outgoing));
    // The counts start from the zeros of the segment the coupler made for this run (create() truncates and
    // reserves it), not from what the mailbox holds now: the coupler may post its first step between the
    // participant's ready and the participant's share(), and that step is this end's to read.
}

std::span<std::byte> Doorbell::arrays(SharedDirection direction) const {
    return segment_->half(direction).first(segment_->size() / 2 - doorbell_mailbox_bytes);
}

bool Doorbell::post(const std::vector<OutFrame>& frames) {
    const std::size_t table = frame_table_bytes(frames.size());
    std::size_t bytes = table;
    for (const OutFrame& frame : frames) {
        bytes += round_up(frame.bytes().size(), frame_alignment);
    }
    if (bytes > record_capacity || frames.size() > max_arrays_per_message + 2) {
        return false;
    }
    std::byte* record = outgoing_box_ + record_offset;
    const auto count = static_cast<std::uint32_t>(frames.size());
    std::memcpy(record, &count, sizeof count);
    std::size_t at = table;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const std::span<const std::byte> frame = frames[i].bytes();
        const auto size = static_cast<std::uint32_t>(frame.size());
        std::memcpy(record + sizeof(std::uint32_t) * (1 + i), &size, sizeof size);
        if (!frame.empty()) {
            std::memcpy(record + at, frame.data(), frame.size());
        }
        at += round_up(frame.size(), frame_alignment);
    }
    // The release makes the record (and the arrays written before it) visible to a reader that sees the
    // new count.
    field<std::uint64_t>(outgoing_box_, posted_offset).fetch_add(1, std::memory_order_release);
    ring(outgoing_box_);
    return true;
}

void Doorbell::ring_for_socket_message() {
    field<std::uint64_t>(outgoing_box_, socket_messages_offset).fetch_add(1, std::memory_order_release);
    ring(outgoing_box_);
}

std::uint32_t Doorbell::bell() const {
    return field<std::uint32_t>(incoming_box_, bell_offset).load(std::memory_order_acquire);
}

std::optional<PostedFrames> Doorbell::take() {
    const std::uint64_t posted =
        field<std::uint64_t>(incoming_box_, posted_offset).load(std::memory_order_acquire);
    if (posted == posted_taken_) {
        return std::nullopt;
    }
    CAPSIM_VERIFY(posted == posted_taken_ + 1, "its doorbell's mailbox counts "
                                                   << posted - posted_taken_
                                                   << " messages posted since the last one read; steps and "
                                                      "replies alternate, so one at a time is allowed");
    posted_taken_ = posted;
    const std::byte* record = incoming_box_ + record_offset;
    std::uint32_t count = 0;
    std::memcpy(&count, record, sizeof count);
    CAPSIM_VERIFY(count >= 2 && count <= max_arrays_per_message + 2,
                  "its doorbell's mailbox holds a message of " << count << " frames");
    const std::size_t at = frame_table_bytes(count);
    std::vector<std::uint32_t> sizes(count);
    std::memcpy(sizes.data(), record + sizeof(std::uint32_t), sizeof(std::uint32_t) * count);
    std::size_t end = at;
    for (const std::uint32_t size : sizes) {
        end += round_up(size, frame_alignment);
        CAPSIM_VERIFY(end <= record_capacity, "its doorbell's mailbox holds frames that reach past its "
                                                  << doorbell_mailbox_bytes << " bytes");
    }
    // Copied out: the peer writes its mailbox again once this end has answered.
    auto storage = std::make_shared<std::vector<std::byte>>(record + at, record + end);
    PostedFrames posted_frames{storage, {}};
    posted_frames.frames.reserve(count);
    std::size_t offset = 0;
    for (const std::uint32_t size : sizes) {
        posted_frames.frames.emplace_back(storage->data() + offset, size);
        offset += round_up(size, frame_alignment);
    }
    return posted_frames;
}

bool Doorbell::socket_message_due() const {
    return field<std::uint64_t>(incoming_box_, socket_messages_offset).load(std::memory_order_acquire) >
           socket_messages_read_;
}

void Doorbell::forget_socket_messages() {
    socket_messages_read_ =
        field<std::uint64_t>(incoming_box_, socket_messages_offset).load(std::memory_order_acquire);
}

void Doorbell::wait(std::uint32_t seen, std::chrono::nanoseconds timeout) const {
    const auto nanoseconds = std::max<std::int64_t>(timeout.count(), 0);
    const timespec relative{static_cast<time_t>(nanoseconds / 1'000'000'000),
                            static_cast<long>(nanoseconds % 1'000'000'000)};
    // Returns at once when the bell has moved from `seen` (EAGAIN), when woken, at the timeout (ETIMEDOUT)
    // or on a signal (EINTR): the caller looks at everything again in each case. Any other error (a system
    // without futexes, a filter that forbids them) would turn the caller's wait into a spin: refused.
    if (::syscall(SYS_futex, bell_word(incoming_box_), FUTEX_WAIT, seen, &relative, nullptr, 0) != 0) {
        const int error = errno;
        CAPSIM_VERIFY(error == EAGAIN || error == ETIMEDOUT || error == EINTR,
                      "cannot wait on the shared segment's doorbell: " << std::strerror(error));
    }
}

} // namespace capsim::protocol::detail
