// The checks of the case reader that do not depend on one table: invalid UTF-8 in messages, one value
// against its declaration, an unknown key (case_checks.hpp).
#include "case_checks.hpp"

#include "capsim/core/names.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace capsim::coupler::detail {

/// `text` with every byte that is not part of valid UTF-8 written as \xNN, so that an error echoing a case
/// file's text stays printable and valid UTF-8 (a terminal, a log, a JSON report).
std::string escape_invalid_utf8(const std::string& text) {
    std::string out;
    const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
    for (std::size_t i = 0; i < text.size();) {
        const unsigned char c = byte(i);
        // The length of the sequence c opens, and the range of its second byte (no overlong forms, no
        // surrogates, nothing above U+10FFFF).
        std::size_t length = 0;
        unsigned char low = 0x80, high = 0xBF;
        if (c < 0x80) {
            length = 1;
        } else if (c >= 0xC2 && c <= 0xDF) {
            length = 2;
        } else if (c >= 0xE0 && c <= 0xEF) {
            length = 3;
            low = c == 0xE0 ? 0xA0 : 0x80;
            high = c == 0xED ? 0x9F : 0xBF;
        } else if (c >= 0xF0 && c <= 0xF4) {
            length = 4;
            low = c == 0xF0 ? 0x90 : 0x80;
            high = c == 0xF4 ? 0x8F : 0xBF;
        }
        bool valid = length > 0 && i + length <= text.size();
        for (std::size_t k = 1; valid && k < length; ++k) {
            const unsigned char next = byte(i + k);
            valid = k == 1 ? next >= low && next <= high : next >= 0x80 && next <= 0xBF;
        }
        if (valid) {
            out.append(text, i, length);
            i += length;
        } else {
            char escaped[8];
            std::snprintf(escaped, sizeof escaped, "\\x%02X", c);
            out += escaped;
            ++i;
        }
    }
    return out;
}

/// Checks one value against its declaration; returns the problem or "".
namespace {

/// Whether `v` is an array of `count` numbers.
bool array_of_numbers(const toml::value& v, std::size_t count) {
    return v.is_array() && v.as_array().size() == count &&
           std::all_of(v.as_array().begin(), v.as_array().end(),
                       [](const toml::value& x) { return x.is_integer() || x.is_floating(); });
}

/// An interval [lower, upper] or "none" against its declaration; the problem or "".
std::string check_interval(const Key& key, const toml::value& v, const std::string& where) {
    if (v.is_string() && v.as_string().str == "none") {
        return {};
    }
    if (!array_of_numbers(v, 2)) {
        return where + " must be [lower, upper] (two numbers) or \"none\", not " + type_name(v);
    }
    const double lower = number_of(v.as_array().at(0));
    const double upper = number_of(v.as_array().at(1));
    if (!(std::isfinite(lower) && std::isfinite(upper) && lower < upper)) {
        return where + " = [" + format_value(lower) + ", " + format_value(upper) +
               "] must have finite bounds with lower < upper";
    }
    if (key.range && !(key.range->contains(lower) && key.range->contains(upper))) {
        return where + " = [" + format_value(lower) + ", " + format_value(upper) +
               "] is out of range; both bounds in " + key.range->text();
    }
    return {};
}

/// A vector [x, y, z] against its declaration (every component in the range); the problem or "".
std::string check_vector3(const Key& key, const toml::value& v, const std::string& where) {
    if (!array_of_numbers(v, 3)) {
        return where + " must be [x, y, z] (three numbers), not " + type_name(v);
    }
    for (const toml::value& x : v.as_array()) {
        const double component = number_of(x);
        if (!std::isfinite(component) || (key.range && !key.range->contains(component))) {
            return where + " = " +
                   format_value(std::array<double, 3>{number_of(v.as_array().at(0)),
                                                      number_of(v.as_array().at(1)),
                                                      number_of(v.as_array().at(2))}) +
                   " is out of range; each component in " + (key.range ? key.range->text() : "finite");
        }
    }
    return {};
}

/// A grid [x, y, z] of positive integers or "none" against its declaration (every count in the range); the
/// problem or "".
std::string check_grid3(const Key& key, const toml::value& v, const std::string& where) {
    if (v.is_string() && v.as_string().str == "none") {
        return {};
    }
    const bool integers = v.is_array() && v.as_array().size() == 3 &&
                          std::all_of(v.as_array().begin(), v.as_array().end(),
                                      [](const toml::value& x) { return x.is_integer(); });
    if (!integers) {
        return where + " must be [x, y, z] (three whole numbers) or \"none\", not " +
               (!v.is_array()              ? type_name(v)
                : v.as_array().size() != 3 ? "an array of " + std::to_string(v.as_array().size()) + " values"
                                           : std::string("an array with a value that is not an integer"));
    }
    for (const toml::value& x : v.as_array()) {
        if (!key.range || !key.range->contains(static_cast<double>(x.as_integer()))) {
            std::string text = where + " = [";
            for (std::size_t i = 0; i < 3; ++i) {
                text.append(i > 0 ? ", " : "").append(std::to_string(v.as_array().at(i).as_integer()));
            }
            return text + "] is out of range; each count in " + (key.range ? key.range->text() : "");
        }
    }
    return {};
}

} // namespace

std::string check_value(const Key& key, const toml::value& v) {
    // Built with append: GCC 12 at -O3 reports a false -Wrestrict for "'" + name + "'" here.
    std::string where = "'";
    where.append(key.full_name()).append("'");
    double number = 0.0;
    switch (key.kind) {
    case Kind::number:
        if (!v.is_floating() && !v.is_integer()) {
            return where + " must be a number, not " + type_name(v);
        }
        number = v.is_integer() ? static_cast<double>(v.as_integer()) : v.as_floating();
        if (!std::isfinite(number)) {
            return where + " must be finite";
        }
        break;
    case Kind::integer:
        if (!v.is_integer()) {
            return where + " must be an integer, not " + type_name(v);
        }
        number = static_cast<double>(v.as_integer());
        break;
    case Kind::boolean:
        if (!v.is_boolean()) {
            return where + " must be true or false, not " + type_name(v);
        }
        return {};
    case Kind::interval:
        return check_interval(key, v, where);
    case Kind::vector3:
        return check_vector3(key, v, where);
    case Kind::grid3:
        return check_grid3(key, v, where);
    case Kind::text:
        if (!v.is_string()) {
            return where + " must be a string, not " + type_name(v);
        }
        if (!key.choices.empty() &&
            std::find(key.choices.begin(), key.choices.end(), v.as_string().str) == key.choices.end()) {
            return where + ": " + unknown_name_message("value", v.as_string().str, key.choices);
        }
        return {};
    }
    if (key.range && !key.range->contains(number)) {
        std::ostringstream out;
        out.precision(17);
        out << where << " = " << number << " is out of range; allowed: " << key.range->text();
        return out.str();
    }
    return {};
}

std::string unknown_key_message(const std::string& table, const std::string& name,
                                const std::vector<std::string>& keys) {
    std::string text = "unknown key '" + table + "." + name + "'";
    if (const std::string closest = closest_name(name, keys); !closest.empty()) {
        text += "; did you mean '" + table + "." + closest + "'?";
    }
    for (const auto& key : schema()) {
        if (key.name == name && key.table != table) {
            text += " ('" + name + "' belongs in [" + key.table + "])";
        }
    }
    return text + " keys of [" + table + "]: " + join_names(keys);
}

} // namespace capsim::coupler::detail
