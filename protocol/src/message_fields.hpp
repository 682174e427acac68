#pragma once
// What the typed readers and writers of the messages (step_messages.cpp, setup_messages.cpp,
// control_messages.cpp) and the session share: optional numeric attributes, the attributes a reader does not
// declare, and comma-separated lists.

#include "capsim/protocol/message.hpp"
#include "capsim/protocol/session.hpp"

#include <algorithm>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace capsim::protocol::detail {

/// The number `key` of `message`, or nothing when the message does not carry it.
inline std::optional<double> optional_number(const Message& message, std::string_view key) {
    return message.has(key) ? std::optional<double>(message.number(key)) : std::nullopt;
}

/// Sets `key` where `value` holds one.
inline void set_optional(Message& message, std::string_view key, const std::optional<double>& value) {
    if (value) {
        message.set(std::string(key), *value);
    }
}

/// The attribute keys of `message` outside `known` and the transport's (PROTOCOL.md §10: ignored, but said).
inline std::vector<std::string> unknown_attributes(const Message& message,
                                                   std::span<const std::string_view> known) {
    std::vector<std::string> unknown;
    for (const auto& [key, value] : message.attributes()) {
        if (std::find(known.begin(), known.end(), key) == known.end() && !is_transport_key(key)) {
            unknown.push_back(key);
        }
    }
    return unknown;
}

/// "a,b,c".
inline std::string join_list(const std::vector<std::string>& items) {
    std::string out;
    for (const auto& item : items) {
        if (!out.empty()) {
            out += ',';
        }
        out += item;
    }
    return out;
}

/// The items of a comma-separated list, empty ones left out.
inline std::vector<std::string> split_list(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream stream(text);
    for (std::string item; std::getline(stream, item, ',');) {
        if (!item.empty()) {
            out.push_back(item);
        }
    }
    return out;
}

} // namespace capsim::protocol::detail
