#pragma once
// The recording's writes off the coupler's time loop: a thread of its own owns the StepWriter (and so
// exchange.h5) and works through a bounded queue of copied steps, so that a recorded step costs the loop
// the copy of its arrays, not the compression and the writes (docs/performance.md, "bench_io").
//
// What stays as it was when the loop wrote itself:
//   - the file's content and order: one thread writes every task in the order posted;
//   - flush() means "on disk": it waits until the writer has written every step posted before it and
//     flushed the file (the checkpoint that follows may rely on it);
//   - close() writes what is queued and closes; a killed run keeps what the writer last flushed (the
//     writer lags the loop by at most the queue);
//   - a failure of the writer is not lost: the next post, flush or close throws capsim::Error with its
//     message, and every one after it too; the writer writes nothing more, and closes the file at close()
//     (it keeps what its last flush wrote).
// Memory: the queue holds at most `capacity_bytes` of arrays (one task more when it is empty); a post
// that finds it full waits for the writer, and that wait is the loop's.
//
// Where the HDF5 library is not thread-safe, two threads must not call it even on different files (the
// coupler writes diagnostics.h5 and the checkpoints itself): the queue then writes each task in the
// caller's thread, as before.

#include "step_writer.hpp"

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <variant>

namespace capsim::recording::detail {

class WriterQueue {
public:
    WriterQueue(std::unique_ptr<StepWriter> writer, std::size_t capacity_bytes, bool threaded);
    /// close(), reporting a failure on stderr.
    ~WriterQueue();
    WriterQueue(const WriterQueue&) = delete;
    WriterQueue& operator=(const WriterQueue&) = delete;

    /// The arguments are the queue's from here on (copies the caller made: owned_copy).
    void handshake(std::string role, std::string name, protocol::Message message);
    void write(RecordedStep step);
    /// Throws the writer's error, if it failed.
    void check();
    void flush();
    void close();

    bool threaded() const { return thread_.joinable(); }

private:
    struct Handshake {
        std::string role;
        std::string name;
        protocol::Message message;
    };
    struct Flush {};
    struct Close {};
    using Task = std::variant<Handshake, RecordedStep, Flush, Close>;
    struct Queued {
        Task task;
        std::size_t bytes = 0;
        std::uint64_t ticket = 0;
    };

    /// Queues `task` (waiting while the queue is full) and returns its ticket; throws the writer's error.
    std::uint64_t post(Task task, std::size_t bytes);
    /// Waits until the task of `ticket` is done; throws the writer's error.
    void wait_for(std::uint64_t ticket);
    void run();
    void perform(Task& task);
    /// What the writer's failure says, with the task it was on.
    static std::string failure_text(const Task& task, const std::string& what);
    void throw_if_failed() const;

    std::unique_ptr<StepWriter> writer_;
    std::size_t capacity_bytes_;
    bool closed_ = false;

    std::mutex mutex_;
    std::condition_variable work_;    ///< the writer waits for tasks
    std::condition_variable changed_; ///< the caller waits for room, a finished task or a failure
    std::deque<Queued> queue_;
    std::size_t queued_bytes_ = 0;
    std::uint64_t posted_ = 0; ///< tickets handed out
    std::uint64_t done_ = 0;   ///< tasks finished (in ticket order)
    std::optional<std::string> error_;
    std::thread thread_;
};

} // namespace capsim::recording::detail
