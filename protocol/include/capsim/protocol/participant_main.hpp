#pragma once
// The whole main() of a participant process: parses
//   PROGRAM --endpoint ADDRESS [--receive-timeout SECONDS]
// installs the stop-signal handler, connects, and serves `participant` until the coupler ends the run.
// Returns the process exit status (see serve(); 64 for a bad command line).

#include "capsim/protocol/session.hpp"

#include <string_view>

namespace capsim::protocol {

int participant_main(int argc, const char* const* argv, std::string_view program, Participant& participant);

} // namespace capsim::protocol
