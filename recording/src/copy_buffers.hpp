#pragma once
// The buffers of the recording's copies (owned_copy, step_writer.hpp), kept when the writer is done with
// them and lent again to the next recorded step. A step at the paper's size copies about 0.5 MB; memory
// fresh from the allocator faults every page in on the copy, ten times the copy itself (docs/performance.md,
// "The copies' page faults"), while a buffer used before has its pages already.

#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

namespace capsim::recording::detail {

class CopyBuffers : public std::enable_shared_from_this<CopyBuffers> {
public:
    /// Keeps at most `kept_bytes` of returned buffers (the queue's bound: no more are in use at once), and
    /// starts with up to `count` of `typical_bytes` (a step's N x 3 array) within that bound, their pages
    /// touched now, before the time loop: in the first recorded steps the writer has returned none yet.
    static std::shared_ptr<CopyBuffers> make(std::size_t kept_bytes, std::size_t typical_bytes,
                                             std::size_t count) {
        std::shared_ptr<CopyBuffers> buffers(new CopyBuffers(kept_bytes));
        for (std::size_t held = 0;
             typical_bytes > 0 && held + typical_bytes <= kept_bytes && buffers->free_.size() < count;
             held += typical_bytes) {
            buffers->free_.push_back(std::make_unique<std::vector<std::byte>>(typical_bytes));
            buffers->free_bytes_ += buffers->free_.back()->capacity();
        }
        return buffers;
    }

    /// A buffer of `bytes` bytes (aligned as operator new aligns, enough for doubles); when its last owner
    /// lets it go it comes back here, from whichever thread, instead of to the allocator.
    std::shared_ptr<std::vector<std::byte>> take(std::size_t bytes) {
        std::unique_ptr<std::vector<std::byte>> buffer;
        {
            const std::lock_guard lock(mutex_);
            for (std::size_t i = free_.size(); i-- > 0;) {
                if (free_[i]->capacity() >= bytes) {
                    buffer = std::move(free_[i]);
                    free_.erase(free_.begin() + static_cast<std::ptrdiff_t>(i));
                    free_bytes_ -= buffer->capacity();
                    break;
                }
            }
        }
        if (!buffer) {
            buffer = std::make_unique<std::vector<std::byte>>();
        }
        buffer->resize(bytes);
        return {buffer.release(),
                [self = shared_from_this()](std::vector<std::byte>* b) { self->give_back(b); }};
    }

    /// How many buffers wait to be lent.
    std::size_t kept() {
        const std::lock_guard lock(mutex_);
        return free_.size();
    }

private:
    explicit CopyBuffers(std::size_t kept_bytes)
        : kept_bytes_(kept_bytes) {}

    void give_back(std::vector<std::byte>* raw) noexcept {
        std::unique_ptr<std::vector<std::byte>> buffer(raw);
        const std::lock_guard lock(mutex_);
        if (free_bytes_ + buffer->capacity() <= kept_bytes_) {
            free_bytes_ += buffer->capacity();
            free_.push_back(std::move(buffer));
        }
    }

    std::mutex mutex_;
    std::vector<std::unique_ptr<std::vector<std::byte>>> free_;
    std::size_t free_bytes_ = 0;
    std::size_t kept_bytes_;
};

} // namespace capsim::recording::detail
