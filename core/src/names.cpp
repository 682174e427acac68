#include "capsim/core/names.hpp"

#include <algorithm>
#include <numeric>
#include <vector>

namespace capsim {

std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    std::iota(row.begin(), row.end(), std::size_t{0});
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t above = row[j];
            const std::size_t substitution = diagonal + (a[i - 1] == b[j - 1] ? 0 : 1);
            row[j] = std::min({above + 1, row[j - 1] + 1, substitution});
            diagonal = above;
        }
    }
    return row[b.size()];
}

std::string closest_name(std::string_view name, std::span<const std::string> candidates) {
    std::string best;
    std::size_t best_distance = std::string::npos;
    for (const auto& candidate : candidates) {
        const std::size_t d = edit_distance(name, candidate);
        if (d < best_distance) {
            best_distance = d;
            best = candidate;
        }
    }
    const std::size_t longer = std::max(name.size(), best.size());
    if (best.empty() || 2 * best_distance > longer) {
        return {};
    }
    return best;
}

std::string join_names(std::span<const std::string> names, std::string_view separator) {
    std::string out;
    for (std::size_t i = 0; i < names.size(); ++i) {
        if (i > 0) {
            out += separator;
        }
        out += names[i];
    }
    return out;
}

std::string unknown_name_message(std::string_view what, std::string_view name,
                                 std::span<const std::string> allowed) {
    std::string text = "unknown ";
    text += what;
    text += " '";
    text += name;
    text += "'";
    if (const auto suggestion = closest_name(name, allowed); !suggestion.empty()) {
        text += "; did you mean '" + suggestion + "'? allowed: ";
    } else {
        text += "; allowed: ";
    }
    text += join_names(allowed);
    return text;
}

} // namespace capsim
