#pragma once
// The case-file schema (case_schema.cpp), shared inside the coupler by the parser (case_file.cpp) and the
// reference it prints: each key with its table, name, kind, range or choices, meaning, how it sets
// CaseConfig and how its default reads.

#include "capsim/coupler/case_config.hpp"

#include <toml.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace capsim::coupler::detail {

enum class Kind { number, integer, boolean, text, interval, vector3, grid3 };

/// A grid of three positive integers [x, y, z] (fluid.rank_grid), or none.
using Grid3 = std::optional<std::array<int, 3>>;

struct Range {
    double min;
    double max;
    bool min_open = false;
    bool max_open = false;

    bool contains(double v) const {
        return (min_open ? v > min : v >= min) && (max_open ? v < max : v <= max);
    }
    std::string text() const {
        std::ostringstream out;
        out << (min_open ? "(" : "[") << min << ", " << max << (max_open ? ")" : "]");
        return out.str();
    }
};

struct Key {
    std::string table;
    std::string name;
    Kind kind;
    std::optional<Range> range;
    std::vector<std::string> choices;
    std::string doc;
    std::function<void(CaseConfig&, const toml::value&)> assign;
    std::function<std::string(const CaseConfig&)> default_text;

    std::string full_name() const { return table + "." + name; }
};

/// [case] name sets CaseConfig::name directly; it is declared here apart because it has no section.
constexpr const char* case_table = "case";
/// [[capsules]], the list of capsules: each entry takes the keys of [capsule] (case_file.cpp reads it).
constexpr const char* capsule_list_table = "capsules";

/// Every key, in the order of the reference.
const std::vector<Key>& schema();
/// The tables, [case] first, in the schema's order.
std::vector<std::string> table_names();
/// The keys of one table.
std::vector<std::string> key_names(const std::string& table);
/// The key table.name, or nullptr.
const Key* find_key(const std::string& table, const std::string& name);
/// TOML's name of a value's type ("integer", "string", ...).
std::string type_name(const toml::value& v);
/// "a number", "an integer", ... for messages and the reference.
const char* kind_name(Kind kind);
/// A number of a TOML value already checked to be one.
double number_of(const toml::value& v);
/// A value as the reference and the messages write it.
std::string format_value(double v);
std::string format_value(int v);
std::string format_value(bool v);
std::string format_value(const std::string& v);
std::string format_value(const Interval& v);
std::string format_value(const std::array<double, 3>& v);
std::string format_value(const Grid3& v);

} // namespace capsim::coupler::detail
