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
    LawEntry{"neo-hookean-bb", &detail::make_neo_hookean_bb},
    LawEntry{"skalak", &detail::make_skalak},
};

} // namespace

void MembraneLaw::energy_densities(int n, const double* lambda1, const double* lambda2, double* W,
                                   double* dW_dlambda1, double* dW_dlambda2) const {
    detail::store_densities(n, W, dW_dlambda1, dW_dlambda2,
                            [&](int i) { return energy_density(lambda1[i], lambda2[i]); });
}

std::vector<std::string> law_names() {
    return names_of_table(law_table);
}

std::unique_ptr<MembraneLaw> make_law(std::string_view name, const LawParameters& parameters) {
    const auto& entry = entry_named(law_table, "membrane law", name);
    CAPSIM_VERIFY(std::isfinite(parameters.E) && parameters.E > 0.0,
                  "membrane law '" << name << "': modulus 'E' must be finite and > 0, got " << parameters.E);
    CAPSIM_VERIFY(std::isfinite(parameters.C) && parameters.C >= 0.0,
                  "membrane law '" << name << "': area ratio 'C' must be finite and >= 0, got "
                                   << parameters.C);
    return entry.make(parameters);
}

} // namespace capsim::membrane
