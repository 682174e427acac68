#pragma once
// Helpers for messages that refuse a name: "unknown law 'neohooke'; did you mean 'neo-hookean'?
// allowed: neo-hookean, skalak" (after preCICE's suggestions of the closest valid name).

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace capsim {

/// Edit distance between two strings: insertions, deletions, substitutions and transpositions of two
/// adjacent characters cost 1 each (optimal string alignment).
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The candidate closest to `name` by edit distance, or "" when none is close enough to be a plausible
/// typo (distance larger than half the longer word).
std::string closest_name(std::string_view name, std::span<const std::string> candidates);

/// "a, b, c" for a list of names.
std::string join_names(std::span<const std::string> names, std::string_view separator = ", ");

/// The standard sentence that refuses a name: "unknown <what> 'name'; did you mean 'x'? allowed: a, b".
std::string unknown_name_message(std::string_view what, std::string_view name,
                                 std::span<const std::string> allowed);

/// Throws capsim::Error with `message` (out of line: this header stays free of error.hpp).
[[noreturn]] void fail_with_message(const std::string& message);

// Name tables. A choice of the case file (a law, an integrator, a mesh base, a kernel, a membrane solver) is
// declared once, as an array of entries with a `name` member; the factory, the case file's schema and the
// handshake read that one array through these two functions, so no list of names is written twice and no
// unknown name falls back silently.

/// The names of a table's entries, in its order.
template <class Table>
std::vector<std::string> names_of_table(const Table& table) {
    std::vector<std::string> names;
    for (const auto& entry : table) {
        names.emplace_back(entry.name);
    }
    return names;
}

/// The entry called `name`; refuses any other name with unknown_name_message("<what> ...").
template <class Table>
const auto& entry_named(const Table& table, std::string_view what, std::string_view name) {
    for (const auto& entry : table) {
        if (name == std::string_view(entry.name)) {
            return entry;
        }
    }
    fail_with_message(unknown_name_message(what, name, names_of_table(table)));
}

} // namespace capsim
