#pragma once
// A small JSON writer for the machine-readable files a run leaves (summary.json): objects with their keys
// in the order written, numbers with 17 significant digits (a double read back is the same double), NaN
// and infinities as null (JSON has neither), strings escaped. Nothing here parses JSON.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace capsim {

class JsonObject {
public:
    JsonObject& number(std::string_view key, double value);
    JsonObject& integer(std::string_view key, std::int64_t value);
    JsonObject& text(std::string_view key, std::string_view value);
    JsonObject& flag(std::string_view key, bool value);
    JsonObject& null(std::string_view key);
    JsonObject& object(std::string_view key, const JsonObject& value);
    JsonObject& numbers(std::string_view key, const std::vector<double>& values);

    /// The object as text, nested objects indented by `indent` spaces a level; ends without a newline.
    std::string str(int indent = 2) const;

private:
    std::string render(int indent, int level) const;
    struct Member {
        std::string key;
        std::string value;              ///< rendered, for all but objects
        std::vector<JsonObject> object; ///< one element for an object member
    };
    std::vector<Member> members_;
};

/// `text` as a JSON string, quotes included.
std::string json_string(std::string_view text);

} // namespace capsim
