#include "capsim/core/stop_signal.hpp"

#include <atomic>
#include <csignal>

namespace capsim {

namespace {
std::atomic<int> received_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the stop flag must be usable from a signal handler");

/// The first signal counts: a Ctrl-C followed by the launcher's SIGTERM is still an interrupt (status 130).
void keep_first(int signal_number) noexcept {
    int none = 0;
    received_signal.compare_exchange_strong(none, signal_number);
}

extern "C" void on_stop_signal(int signal_number) {
    keep_first(signal_number);
}
} // namespace

void install_stop_signal_handler() {
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = 0; // no SA_RESTART: a blocking poll returns EINTR and the loop sees the flag
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
    sigaction(SIGHUP, &action, nullptr); // a closed terminal: stop as for SIGTERM, outputs flushed
}

bool stop_requested() noexcept {
    return received_signal.load() != 0;
}

int stop_signal() noexcept {
    return received_signal.load();
}

void request_stop(int signal_number) noexcept {
    keep_first(signal_number);
}

void clear_stop_request() noexcept {
    received_signal.store(0);
}

} // namespace capsim
