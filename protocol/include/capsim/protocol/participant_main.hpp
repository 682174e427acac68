#pragma once
// The whole main() of a participant process: parses
//   PROGRAM --endpoint ADDRESS [--receive-timeout SECONDS] [--curve-keys FILE]
// (--curve-keys: the key file the coupler wrote for this participant, for tcp with CURVE: curve.hpp)
// installs the stop-signal handler, connects, and serves `participant` until the coupler ends the run.
// Returns the process exit status (see serve(); 64 for a bad command line).

#include "capsim/protocol/run_contract.hpp"
#include "capsim/protocol/session.hpp"

#include <chrono>
#include <string_view>

namespace capsim::protocol {

/// How long a participant goes on answering the coupler after a stop signal (run_contract.hpp): a
/// participant whose coupler sends nothing for this long after the signal exits with 128 + its number.
using run_contract::participant_stop_grace;

int participant_main(int argc, const char* const* argv, std::string_view program, Participant& participant);

} // namespace capsim::protocol
