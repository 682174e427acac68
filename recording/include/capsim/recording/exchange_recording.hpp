#pragma once
// The exchange recording: what the coupler and its participants said to each other, to
// exchange.h5 in the run folder, so that one participant can later be driven, or stood in for, alone.
// The layout is protocol/RECORDING.md. Recording is a layer around the link to a participant
// (RecordedLink), not code in the time loop: the loop talks to a ParticipantLink and does not know
// whether it is recorded.
//
// What is kept: the hello, setup and ready of each role verbatim (every attribute as text, every array
// with its type and shape), and for each scheduled step both participants' requests and replies (every
// array, every numeric attribute, step and time). The datasets of a step are laid out by the first step
// recorded; an array a later step lacks is a row of NaN there, and one a later step adds is named once in
// the coupler's log and not recorded. Flushed every `flush_every` recorded steps, so that a killed run's
// file holds everything up to its last flush (io/hdf5.hpp).
//
// The writes are a thread's of their own (src/writer_queue.hpp): a recorded step costs the caller a copy
// of its messages into a bounded queue (queue_bytes; a full queue makes the caller wait), and a failure of
// the writer is thrown by the next exchange(), flush() or close(). Where the HDF5 library is not
// thread-safe, the caller writes each step itself, as before.

#include "capsim/io/hdf5.hpp"
#include "capsim/protocol/session.hpp"
#include "capsim/recording/schedule.hpp"

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

namespace capsim::recording {

/// What the root of the recording says about the run.
struct RecordingInfo {
    std::string case_name;
    std::string case_text; ///< the case file as run
    std::int64_t steps = 0;
    std::int64_t node_count = 0;
};

/// One step's request and reply of a role, as the recording keeps them.
struct RecordedStep {
    std::string role;
    protocol::Message request;
    protocol::Message reply;
};

namespace detail {
class WriterQueue;
class CopyBuffers;
} // namespace detail

class ExchangeRecording {
public:
    /// The most bytes of copied arrays waiting for the writer thread by default: about 68 recorded steps
    /// of the paper's 4098 nodes (five N x 3 float64 arrays a step), more than the writer falls behind in
    /// the 100 first steps of the default schedule, and few enough that the flush before a checkpoint,
    /// which waits for them, stays well within a stop's grace (docs/running.md).
    static constexpr std::size_t default_queue_bytes = std::size_t{32} << 20;

    /// Creates the file (HDF5 errors are thrown here) and starts its writer.
    ExchangeRecording(const std::string& path, RecordSchedule schedule, const RecordingInfo& info,
                      std::size_t queue_bytes = default_queue_bytes);
    ~ExchangeRecording();
    ExchangeRecording(const ExchangeRecording&) = delete;
    ExchangeRecording& operator=(const ExchangeRecording&) = delete;

    /// A handshake message of `role` ("hello", "setup" or "ready"), verbatim. Roles are numbered in the
    /// order of their first message; each step records them in that order.
    void handshake(const std::string& role, const std::string& name, const protocol::Message& message);
    /// One step's request and reply of `role`, if the schedule takes the step (or keeps it among the last
    /// ones): copied before it returns, written by the writer thread. Throws the writer's failure.
    void exchange(const std::string& role, const protocol::Message& request, const protocol::Message& reply);
    /// Writes the steps recorded so far to the disk and returns once they are there (before a checkpoint: a
    /// run killed after it keeps every step recorded before it). The last steps of the schedule stay
    /// buffered. Throws the writer's failure.
    void flush();
    /// Writes the queued steps and the buffered last ones and closes the file; the destructor does the
    /// same, reporting a failure on stderr. Throws the writer's failure.
    void close();
    /// Seconds spent in exchange() so far (copying the scheduled steps, and waiting when the writer's queue
    /// is full): the coupler's own work, which its time split must not count as waiting for the participant
    /// whose link records.
    double seconds() const { return seconds_; }
    /// Whether a thread of its own writes the file (HDF5 is thread-safe), or the caller.
    bool threaded() const;

private:
    /// Numbers `role` in the order of its first message (the bound of the last steps counts the roles).
    void note_role(const std::string& role);

    std::unique_ptr<detail::WriterQueue> writer_;
    std::shared_ptr<detail::CopyBuffers> buffers_; ///< of the steps' copies, lent again when written
    std::string path_;
    RecordSchedule schedule_;
    std::vector<std::string> roles_;
    std::deque<RecordedStep> last_;
    std::size_t last_bytes_ = 0; ///< the bytes of the arrays in last_
    bool closed_ = false;
    double seconds_ = 0.0;
};

/// A ParticipantLink that forwards to `link` and records what passes to `recording` (none: forwards only).
class RecordedLink final : public protocol::ParticipantLink {
public:
    RecordedLink(protocol::ParticipantLink& link, ExchangeRecording* recording)
        : link_(link)
        , recording_(recording) {}

    const std::string& role() const override { return link_.role(); }
    const protocol::ParticipantIdentity& identity() const override { return link_.identity(); }
    const protocol::Message& hello() const override { return link_.hello(); }
    const protocol::ParticipantIdentity& await_hello(const protocol::Conventions& expected) override;
    protocol::Message setup(const protocol::Message& setup) override;
    void begin_step(const protocol::Message& request) override { link_.begin_step(request); }
    protocol::Message finish_step(const protocol::Message& request) override;
    protocol::Message control(const protocol::Message& request) override { return link_.control(request); }
    void keep_alive(std::int64_t step) override { link_.keep_alive(step); }
    void shutdown() noexcept override { link_.shutdown(); }
    void abort(const std::string& reason) noexcept override { link_.abort(reason); }

private:
    protocol::ParticipantLink& link_;
    ExchangeRecording* recording_;
};

} // namespace capsim::recording
