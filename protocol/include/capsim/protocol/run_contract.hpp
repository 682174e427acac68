#pragma once
// What the processes of a run and their launcher (tools/launch.sh) agree on: the exit statuses, the failure
// file and the stop graces. They are declared once, in protocol/run_contract.env, which the launcher
// sources and from which the build makes the values here (run_contract_values.hpp), so that neither side
// restates a number of the other's (docs/running.md, "What happens when a process fails").

#include "capsim/protocol/run_contract_values.hpp"

#include <chrono>
#include <string_view>

namespace capsim::protocol::run_contract {

inline constexpr int exit_done = values::exit_done;
inline constexpr int exit_failure = values::exit_failure;
inline constexpr int exit_coupler_failed = values::exit_coupler_failed;
inline constexpr int exit_usage = values::exit_usage;
inline constexpr int exit_signal_base = values::exit_signal_base;
inline constexpr std::string_view failure_file = values::failure_file;
inline constexpr std::chrono::milliseconds participant_stop_grace{values::participant_stop_grace_ms};
inline constexpr std::chrono::milliseconds coupler_stop_grace{values::coupler_stop_grace_ms};
inline constexpr int launcher_stop_grace_seconds = values::stop_grace;
inline constexpr int launcher_end_wait_seconds = values::end_wait;

static_assert(coupler_stop_grace < participant_stop_grace,
              "the coupler must give up before its participants");
static_assert(std::chrono::seconds(launcher_stop_grace_seconds) >= participant_stop_grace,
              "the launcher must wait out the participants' grace");

} // namespace capsim::protocol::run_contract
