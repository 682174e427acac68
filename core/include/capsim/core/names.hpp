#pragma once
// Helpers for messages that refuse a name: "unknown law 'neohooke'; did you mean 'neo-hookean'?
// allowed: neo-hookean, skalak" (after preCICE's suggestions of the closest valid name).

#include <span>
#include <string>
#include <string_view>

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

} // namespace capsim
