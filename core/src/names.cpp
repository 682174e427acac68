#include "capsim/core/names.hpp"

#include "capsim/core/error.hpp"

#include <algorithm>
#include <numeric>
#include <vector>

namespace capsim {

std::size_t edit_distance(std::string_view a, std::string_view b) {
    // Optimal string alignment: the Levenshtein recurrence plus adjacent transpositions (d[i-2][j-2] + 1),
    // so the common typo "lwa" for "law" is one edit, not two. Three rows suffice.
    const std::size_t n = b.size();
    std::vector<std::size_t> before(n + 1), previous(n + 1), current(n + 1);
    std::iota(previous.begin(), previous.end(), std::size_t{0});
    for (std::size_t i = 1; i <= a.size(); ++i) {
        current[0] = i;
        for (std::size_t j = 1; j <= n; ++j) {
            const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
            current[j] = std::min({previous[j] + 1, current[j - 1] + 1, previous[j - 1] + cost});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
                current[j] = std::min(current[j], before[j - 2] + 1);
            }
        }
        std::swap(before, previous);
        std::swap(previous, current);
    }
    return previous[n];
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

void fail_with_message(const std::string& message) {
    fail(message);
}

} // namespace capsim
