#include "capsim/membrane/law.hpp"

#include "laws.hpp"

#include "capsim/core/error.hpp"
#include "capsim/core/names.hpp"

#include <array>
#include <cmath>

namespace capsim::membrane {
namespace {

struct LawEntry {
    const char* name;
    std::unique_ptr<MembraneLaw> (*make)(const LawParameters&);
};

// The one table of laws: adding a law adds its line here.
constexpr std::array law_table{
    LawEntry{"neo-hookean", &detail::make_neo_hookean},
    LawEntry{"skalak", &detail::make_skalak},
};

} // namespace

std::vector<std::string> law_names() {
    std::vector<std::string> names;
    for (const auto& entry : law_table) {
        names.emplace_back(entry.name);
    }
    return names;
}

std::unique_ptr<MembraneLaw> make_law(std::string_view name, const LawParameters& parameters) {
    for (const auto& entry : law_table) {
        if (name == entry.name) {
            CAPSIM_VERIFY(std::isfinite(parameters.E) && parameters.E > 0.0,
                          "membrane law '" << name << "': modulus 'E' must be finite and > 0, got "
                                           << parameters.E);
            CAPSIM_VERIFY(std::isfinite(parameters.C) && parameters.C >= 0.0,
                          "membrane law '" << name << "': area ratio 'C' must be finite and >= 0, got "
                                           << parameters.C);
            return entry.make(parameters);
        }
    }
    fail(unknown_name_message("membrane law", name, law_names()));
}

} // namespace capsim::membrane
