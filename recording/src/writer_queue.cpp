#include "writer_queue.hpp"

#include "capsim/core/error.hpp"

#include <csignal>
#include <iostream>
#include <pthread.h>

namespace capsim::recording::detail {

WriterQueue::WriterQueue(std::unique_ptr<StepWriter> writer, std::size_t capacity_bytes, bool threaded)
    : writer_(std::move(writer))
    , capacity_bytes_(capacity_bytes) {
    if (threaded) {
        // The stop signals stay the loop's: the coupler's handlers leave SA_RESTART off so that a signal
        // interrupts the poll it waits in, which a signal taken by this thread would not. The thread
        // inherits the mask it is created with.
        sigset_t all;
        sigset_t previous;
        sigfillset(&all);
        pthread_sigmask(SIG_BLOCK, &all, &previous);
        try {
            thread_ = std::thread([this] { run(); });
        } catch (...) {
            pthread_sigmask(SIG_SETMASK, &previous, nullptr);
            throw;
        }
        pthread_sigmask(SIG_SETMASK, &previous, nullptr);
    }
}

WriterQueue::~WriterQueue() {
    try {
        close();
    } catch (const std::exception& e) {
        std::cerr << "capsim-coupler: closing the exchange recording failed: " << e.what() << '\n';
    }
}

void WriterQueue::handshake(std::string role, std::string name, protocol::Message message) {
    const std::size_t bytes = bytes_of(message);
    post(Handshake{std::move(role), std::move(name), std::move(message)}, bytes);
}

void WriterQueue::write(RecordedStep step) {
    const std::size_t bytes = bytes_of(step);
    post(std::move(step), bytes);
}

void WriterQueue::check() {
    if (threaded()) {
        const std::lock_guard lock(mutex_);
        throw_if_failed();
    }
}

void WriterQueue::flush() {
    if (!closed_) {
        wait_for(post(Flush{}, 0));
    }
}

void WriterQueue::close() {
    if (closed_) {
        return;
    }
    closed_ = true;
    if (!threaded()) {
        writer_->close();
        return;
    }
    {
        // Posted whatever happened before: the writer closes the file even after a failure.
        const std::lock_guard lock(mutex_);
        queue_.push_back({Close{}, 0, ++posted_});
    }
    work_.notify_one();
    thread_.join();
    const std::lock_guard lock(mutex_);
    throw_if_failed();
}

std::uint64_t WriterQueue::post(Task task, std::size_t bytes) {
    CAPSIM_VERIFY(!closed_, "the exchange recording is closed");
    if (!threaded()) {
        perform(task);
        return 0;
    }
    std::unique_lock lock(mutex_);
    // A task larger than the whole queue goes in alone, rather than never.
    changed_.wait(lock, [&] { return error_ || queue_.empty() || queued_bytes_ + bytes <= capacity_bytes_; });
    throw_if_failed();
    queue_.push_back({std::move(task), bytes, ++posted_});
    queued_bytes_ += bytes;
    const std::uint64_t ticket = posted_;
    lock.unlock();
    work_.notify_one();
    return ticket;
}

void WriterQueue::wait_for(std::uint64_t ticket) {
    if (!threaded()) {
        return;
    }
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return error_ || done_ >= ticket; });
    throw_if_failed();
}

void WriterQueue::run() {
    for (;;) {
        std::unique_lock lock(mutex_);
        work_.wait(lock, [&] { return !queue_.empty(); });
        // The task stays in the queue while it is written, so that its bytes count until they are freed
        // (a deque's push_back keeps references to its elements valid).
        Queued& item = queue_.front();
        const bool failed = error_.has_value();
        lock.unlock();
        const bool last = std::holds_alternative<Close>(item.task);
        std::optional<std::string> error;
        try {
            if (!failed) {
                perform(item.task);
            } else if (last) {
                writer_->close(); // after a failure: lets the file go, keeping what its last flush wrote
            }
        } catch (const std::exception& e) {
            error = failure_text(item.task, e.what());
        } catch (...) {
            error = failure_text(item.task, "an unknown error");
        }
        lock.lock();
        if (error && !error_) {
            error_ = std::move(error);
        }
        queued_bytes_ -= item.bytes;
        done_ = item.ticket;
        queue_.pop_front();
        lock.unlock();
        changed_.notify_all();
        if (last) {
            return;
        }
    }
}

void WriterQueue::perform(Task& task) {
    std::visit(
        [this](auto& t) {
            using T = std::decay_t<decltype(t)>;
            if constexpr (std::is_same_v<T, Handshake>) {
                writer_->handshake(t.role, t.name, t.message);
            } else if constexpr (std::is_same_v<T, RecordedStep>) {
                writer_->write(t);
            } else if constexpr (std::is_same_v<T, Flush>) {
                writer_->flush();
            } else {
                writer_->close();
            }
        },
        task);
}

std::string WriterQueue::failure_text(const Task& task, const std::string& what) {
    // The caller sees the failure a few steps after the step it was writing: the message names that step.
    if (const auto* step = std::get_if<RecordedStep>(&task)) {
        return "the exchange recording's writer, at the recorded step " +
               std::to_string(step->request.step()) + " of the " + step->role + ": " + what;
    }
    if (const auto* handshake = std::get_if<Handshake>(&task)) {
        return "the exchange recording's writer, at the " + handshake->name + " of the " + handshake->role +
               ": " + what;
    }
    return "the exchange recording's writer: " + what;
}

void WriterQueue::throw_if_failed() const {
    if (error_) {
        throw Error(*error_); // the message names the place of the failure already
    }
}

} // namespace capsim::recording::detail
