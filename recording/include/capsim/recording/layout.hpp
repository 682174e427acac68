#pragma once
// The layout of an exchange recording (protocol/RECORDING.md), declared once for its writer
// (exchange_recording.hpp) and its reader (recording.hpp): the root's attributes, the handshake groups and
// the step datasets.
//
//   /                                   format, format_version, coupler_version, coupler_commit, case_name,
//                                       case_text, steps, node_count, schedule
//   handshake/<role>/<name>             type, step, time; attributes/ (as text), arrays/ (rows x cols)
//   steps/<role>/step, time             one row per recorded step
//   steps/<role>/<part>/arrays/<name>   steps x rows x cols        (part: request | reply)
//   steps/<role>/<part>/attributes/<k>  steps x 1, numeric attributes only

#include <string>
#include <string_view>

namespace capsim::recording::layout {

inline constexpr std::string_view format = "capsim-exchange";
inline constexpr int format_version = 1;

namespace root {
inline constexpr std::string_view format = "format";
inline constexpr std::string_view format_version = "format_version";
inline constexpr std::string_view coupler_version = "coupler_version";
inline constexpr std::string_view coupler_commit = "coupler_commit";
inline constexpr std::string_view case_name = "case_name";
inline constexpr std::string_view case_text = "case_text";
inline constexpr std::string_view steps = "steps";
inline constexpr std::string_view node_count = "node_count";
inline constexpr std::string_view schedule = "schedule";
} // namespace root

/// The envelope attributes of a handshake group.
namespace envelope {
inline constexpr std::string_view type = "type";
inline constexpr std::string_view step = "step";
inline constexpr std::string_view time = "time";
} // namespace envelope

inline constexpr std::string_view handshake_root = "handshake";
inline constexpr std::string_view request = "request";
inline constexpr std::string_view reply = "reply";

/// handshake/<role>/<name> ("hello", "setup", "ready").
inline std::string handshake_group(std::string_view role, std::string_view name) {
    return std::string(handshake_root) + "/" + std::string(role) + "/" + std::string(name);
}
/// <group>/attributes and <group>/arrays of a handshake message or a step's part.
inline std::string attributes_of(const std::string& group) {
    return group + "/attributes";
}
inline std::string arrays_of(const std::string& group) {
    return group + "/arrays";
}
/// steps/<role>: its step and time datasets and its request and reply parts.
inline std::string steps_of(std::string_view role) {
    return "steps/" + std::string(role);
}
inline std::string step_dataset(std::string_view role) {
    return steps_of(role) + "/step";
}
inline std::string time_dataset(std::string_view role) {
    return steps_of(role) + "/time";
}
inline std::string part_of(std::string_view role, std::string_view part) {
    return steps_of(role) + "/" + std::string(part);
}

} // namespace capsim::recording::layout
