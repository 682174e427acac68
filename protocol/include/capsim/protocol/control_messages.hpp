#pragma once
// The control requests and their acks as types (PROTOCOL.md §4: output, checkpoint, restore), like the
// step and setup messages: each key declared once, a writer and a validating reader.

#include "capsim/protocol/message.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace capsim::protocol {

namespace control_key {
inline constexpr std::string_view path = "path";
inline constexpr std::string_view files = "files";
inline constexpr std::string_view case_fingerprint = "case";
} // namespace control_key

/// output, checkpoint or restore at `step` (time = step): the file the participant writes or reads. A
/// checkpoint or restore may carry the fingerprint of the run's case (attribute `case`): the participant
/// labels its checkpoint with it and refuses to restore a file labelled with another one (or with none).
struct ControlRequest {
    MessageType type = MessageType::output;
    std::int64_t step = 0;
    std::string path;
    std::optional<std::string> case_fingerprint;

    Message write() const;
    /// Refuses a message of another type or without a path.
    static ControlRequest read(const Message& message);
};

/// The ack of an output request: the files the participant wrote, coarsest block first (none: the path).
struct OutputAck {
    std::vector<std::filesystem::path> files;

    /// Sets the ack's attribute (the files separated by commas).
    void write(Message& ack) const;
    /// The files the ack names; an ack that names none wrote `requested` alone.
    static OutputAck read(const Message& ack, const std::filesystem::path& requested);
};

} // namespace capsim::protocol
