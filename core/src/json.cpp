#include "capsim/core/json.hpp"

#include <cmath>
#include <cstdio>

namespace capsim {

namespace {

std::string json_number(double value) {
    if (!std::isfinite(value)) {
        return "null";
    }
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", value);
    return text;
}

} // namespace

std::string json_string(std::string_view text) {
    std::string out = "\"";
    for (const char c : text) {
        switch (c) {
        case '"':
            out += "\\\"";
            break;
        case '\\':
            out += "\\\\";
            break;
        case '\n':
            out += "\\n";
            break;
        case '\t':
            out += "\\t";
            break;
        case '\r':
            out += "\\r";
            break;
        default:
            if (static_cast<unsigned char>(c) < 0x20) {
                char escaped[8];
                std::snprintf(escaped, sizeof escaped, "\\u%04x", static_cast<unsigned>(c));
                out += escaped;
            } else {
                out += c;
            }
        }
    }
    return out + "\"";
}

JsonObject& JsonObject::number(std::string_view key, double value) {
    members_.push_back({std::string(key), json_number(value), {}});
    return *this;
}

JsonObject& JsonObject::integer(std::string_view key, std::int64_t value) {
    members_.push_back({std::string(key), std::to_string(value), {}});
    return *this;
}

JsonObject& JsonObject::text(std::string_view key, std::string_view value) {
    members_.push_back({std::string(key), json_string(value), {}});
    return *this;
}

JsonObject& JsonObject::flag(std::string_view key, bool value) {
    members_.push_back({std::string(key), value ? "true" : "false", {}});
    return *this;
}

JsonObject& JsonObject::null(std::string_view key) {
    members_.push_back({std::string(key), "null", {}});
    return *this;
}

JsonObject& JsonObject::object(std::string_view key, const JsonObject& value) {
    members_.push_back({std::string(key), "", {value}});
    return *this;
}

JsonObject& JsonObject::numbers(std::string_view key, const std::vector<double>& values) {
    std::string list = "[";
    for (std::size_t i = 0; i < values.size(); ++i) {
        list += (i ? ", " : "") + json_number(values[i]);
    }
    members_.push_back({std::string(key), list + "]", {}});
    return *this;
}

std::string JsonObject::str(int indent) const {
    return render(indent, 0);
}

std::string JsonObject::render(int indent, int level) const {
    if (members_.empty()) {
        return "{}";
    }
    const std::string inner(static_cast<std::size_t>(indent * (level + 1)), ' ');
    const std::string outer(static_cast<std::size_t>(indent * level), ' ');
    std::string out = "{\n";
    for (std::size_t i = 0; i < members_.size(); ++i) {
        const Member& m = members_[i];
        out += inner + json_string(m.key) + ": " +
               (m.object.empty() ? m.value : m.object[0].render(indent, level + 1));
        out += i + 1 < members_.size() ? ",\n" : "\n";
    }
    return out + outer + "}";
}

} // namespace capsim
