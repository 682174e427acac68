#include "capsim/recording/exchange_recording.hpp"

#include "copy_buffers.hpp"
#include "step_writer.hpp"
#include "writer_queue.hpp"

#include "capsim/core/error.hpp"
#include "capsim/recording/last_steps.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <iostream>

namespace capsim::recording {

bool recorded_step(const RecordSchedule& s, std::int64_t step) {
    if (!s.enabled) {
        return false;
    }
    const bool window = s.window.enabled && static_cast<double>(step) >= s.window.lower &&
                        static_cast<double>(step) <= s.window.upper;
    return step < s.first || (s.every > 0 && step % s.every == 0) || window;
}

namespace {

/// How many N x 3 copies can wait for the writer at once, at most: none when the caller writes each step
/// itself (HDF5 not thread-safe), and no more than a run of info.steps records, five a step (the
/// membrane's positions and forces, the fluid's positions, forces and velocities).
std::size_t copies_in_flight(const detail::WriterQueue& writer, const RecordingInfo& info) {
    constexpr std::size_t arrays_per_step = 5;
    return writer.threaded()
               ? arrays_per_step * static_cast<std::size_t>(std::max<std::int64_t>(info.steps, 0))
               : 0;
}

} // namespace

void ExchangeRecording::note_role(const std::string& role) {
    if (std::find(roles_.begin(), roles_.end(), role) == roles_.end()) {
        roles_.push_back(role);
    }
}

ExchangeRecording::ExchangeRecording(const std::string& path, RecordSchedule schedule,
                                     const RecordingInfo& info, std::size_t queue_bytes)
    : writer_(std::make_unique<detail::WriterQueue>(
          std::make_unique<detail::StepWriter>(path, schedule, info), queue_bytes, io::hdf5_thread_safe()))
    , buffers_(detail::CopyBuffers::make(queue_bytes,
                                         3 * sizeof(double) * static_cast<std::size_t>(info.node_count),
                                         copies_in_flight(*writer_, info)))
    , path_(path)
    , schedule_(schedule) {}

ExchangeRecording::~ExchangeRecording() {
    try {
        close();
    } catch (const std::exception& e) {
        std::cerr << "capsim-coupler: closing the recording " << path_ << " failed: " << e.what() << '\n';
    }
}

bool ExchangeRecording::threaded() const {
    return writer_->threaded();
}

void ExchangeRecording::handshake(const std::string& role, const std::string& name,
                                  const protocol::Message& message) {
    note_role(role);
    writer_->handshake(role, name, detail::owned_copy(message, *buffers_));
}

void ExchangeRecording::exchange(const std::string& role, const protocol::Message& request,
                                 const protocol::Message& reply) {
    CAPSIM_VERIFY(!closed_, "the recording " << path_ << " is closed");
    const auto start = std::chrono::steady_clock::now();
    // Counted also when the writer's failure is thrown from here: the time split adds up either way.
    struct CountTime {
        std::chrono::steady_clock::time_point start;
        double& seconds;
        ~CountTime() {
            seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        }
    } count_time{start, seconds_};
    writer_->check(); // a failure of the writer stops the run at the next step, recorded or not
    if (recorded_step(schedule_, request.step())) {
        // The buffer only ever holds the steps after the last recorded one: those before it are not the
        // run's last, and the file's steps stay in order.
        last_.clear();
        last_bytes_ = 0;
        note_role(role);
        writer_->write({role, detail::owned_copy(request, *buffers_), detail::owned_copy(reply, *buffers_)});
        return;
    }
    if (schedule_.enabled && schedule_.last > 0) {
        last_.push_back({role, detail::owned_copy(request, *buffers_), detail::owned_copy(reply, *buffers_)});
        last_bytes_ += detail::bytes_of(last_.back());
        // record.last steps, and never more than the budget verify_last_steps_fit checked them against (a
        // surface step's tensions add arrays): the memory of the ring is bounded either way.
        while (last_.size() >
                   static_cast<std::size_t>(schedule_.last) * std::max<std::size_t>(roles_.size(), 1) ||
               (last_bytes_ > static_cast<std::size_t>(2 * last_steps_budget_bytes) && last_.size() > 1)) {
            last_bytes_ -= detail::bytes_of(last_.front());
            last_.pop_front();
        }
    }
}

void ExchangeRecording::flush() {
    if (!closed_) {
        writer_->flush();
    }
}

void ExchangeRecording::close() {
    if (closed_) {
        return;
    }
    closed_ = true;
    // The writer closes the file whatever happens here; a failure is thrown once it has.
    std::exception_ptr failure;
    try {
        while (!last_.empty()) {
            writer_->write(std::move(last_.front()));
            last_.pop_front();
        }
    } catch (...) {
        failure = std::current_exception();
    }
    last_.clear();
    last_bytes_ = 0;
    writer_->close();
    if (failure) {
        std::rethrow_exception(failure);
    }
}

const protocol::ParticipantIdentity& RecordedLink::await_hello(const protocol::Conventions& expected) {
    const protocol::ParticipantIdentity& identity = link_.await_hello(expected);
    if (recording_ != nullptr) {
        recording_->handshake(role(), "hello", link_.hello());
    }
    return identity;
}

// The shared segment is how this run's arrays travelled, not part of the exchange: a replay of the
// recording (capsim-replay) uses the transport of its own run.
protocol::Message RecordedLink::setup(const protocol::Message& setup) {
    if (recording_ != nullptr) {
        recording_->handshake(role(), "setup", protocol::without_transport_keys(setup));
    }
    protocol::Message ready = link_.setup(setup);
    if (recording_ != nullptr) {
        recording_->handshake(role(), "ready", protocol::without_transport_keys(ready));
    }
    return ready;
}

protocol::Message RecordedLink::finish_step(const protocol::Message& request) {
    protocol::Message reply = link_.finish_step(request);
    if (recording_ != nullptr) {
        recording_->exchange(role(), request, reply);
    }
    return reply;
}

} // namespace capsim::recording
