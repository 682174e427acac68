#pragma once
// The shared-memory data path of a same-host participant (PROTOCOL.md §2.4): a file in
// the run folder that the coupler and one participant both map. It has two halves, one per direction; the
// arrays of a step and of its reply are written into the sender's half, and the ZeroMQ message carries
// only the header, the attributes and each array's offset. Step and reply alternate (the coupler sends the
// next step only after the reply, PROTOCOL.md §4), so a half is never written while its reader reads it.
//
// With the doorbell agreed (PROTOCOL.md §2.5) each half ends with a mailbox of doorbell_mailbox_bytes,
// through which a step and its reply travel whole; the arrays fill the rest of the half.
//
// The file holds nothing the run needs afterwards: the coupler, which creates it, removes it when the run
// ends.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <span>
#include <string>

namespace capsim::protocol {

/// The mailbox at the end of each half when the doorbell is agreed: a step's or a reply's header, attributes
/// and array offsets fit in it many times over.
inline constexpr std::size_t doorbell_mailbox_bytes = 16384;

/// The two halves of a segment, by the direction of the messages written into them.
enum class SharedDirection { to_participant = 0, to_coupler = 1 };

class SharedSegment {
public:
    /// Coupler side: creates (or truncates) `path`, mode 0600, with `bytes` reserved on the disk (a full
    /// disk fails here, not later inside a step), and maps it. The file is removed with this object.
    /// Throws capsim::Error naming the file and the system's reason.
    static std::shared_ptr<SharedSegment> create(const std::filesystem::path& path, std::size_t bytes);
    /// Participant side: maps the file the coupler created, which must have exactly `bytes`.
    static std::shared_ptr<SharedSegment> open(const std::filesystem::path& path, std::size_t bytes);

    SharedSegment(const SharedSegment&) = delete;
    SharedSegment& operator=(const SharedSegment&) = delete;
    ~SharedSegment();

    const std::filesystem::path& path() const { return path_; }
    std::size_t size() const { return bytes_; }

    /// The half written by the sender of `direction`'s messages (each half is size() / 2 bytes).
    std::span<std::byte> half(SharedDirection direction);

    /// The smallest segment size (a multiple of 128, so that both halves are 64-byte aligned) whose halves
    /// each hold `payload_bytes` of arrays, each array at a 64-byte boundary, and, with `doorbell`, a
    /// mailbox after them.
    static std::size_t size_for(std::size_t payload_bytes, std::size_t arrays, bool doorbell = false);

private:
    SharedSegment(std::filesystem::path path, std::size_t bytes, void* base, bool owner);

    std::filesystem::path path_;
    std::size_t bytes_;
    void* base_;
    bool owner_;
};

} // namespace capsim::protocol
