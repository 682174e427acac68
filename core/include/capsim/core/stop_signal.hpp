#pragma once
// Graceful stop on SIGINT / SIGTERM / SIGHUP. Every capsim process installs the handler once at start; its
// loops poll stop_requested() between steps and while waiting for messages (a signal interrupts the wait),
// then flush their outputs and exit. The handler only sets a flag: nothing else is safe inside a signal.

namespace capsim {

/// Installs the SIGINT/SIGTERM/SIGHUP handler (without SA_RESTART, so blocking waits return with EINTR).
void install_stop_signal_handler();

/// True once SIGINT, SIGTERM or SIGHUP has arrived.
bool stop_requested() noexcept;

/// The number of the first signal that asked to stop (0 if none): 128 + it is the conventional exit status.
int stop_signal() noexcept;

/// Lets tests and the time loop ask for a stop without a signal.
void request_stop(int signal_number) noexcept;

/// Forgets a stop request (for tests, which run many cases in one process).
void clear_stop_request() noexcept;

} // namespace capsim
