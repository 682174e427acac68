#include "capsim/coupler/integrator.hpp"

#include "capsim/core/error.hpp"
#include "capsim/core/names.hpp"

#include <array>

namespace capsim::coupler {

void ExplicitEuler::advance(std::span<double> positions, std::span<const double> velocities) {
    CAPSIM_ASSERT(positions.size() == velocities.size());
    for (std::size_t i = 0; i < positions.size(); ++i) {
        positions[i] += velocities[i];
    }
}

void AdamsBashforth2::advance(std::span<double> positions, std::span<const double> velocities) {
    CAPSIM_ASSERT(positions.size() == velocities.size());
    if (previous_.size() != velocities.size()) { // first step: no U^{n-1} yet
        for (std::size_t i = 0; i < positions.size(); ++i) {
            positions[i] += velocities[i];
        }
    } else {
        for (std::size_t i = 0; i < positions.size(); ++i) {
            positions[i] += 1.5 * velocities[i] - 0.5 * previous_[i];
        }
    }
    previous_.assign(velocities.begin(), velocities.end());
}

std::unique_ptr<NodeIntegrator> make_integrator(std::string_view name) {
    if (name == "euler") {
        return std::make_unique<ExplicitEuler>();
    }
    if (name == "adams-bashforth-2") {
        return std::make_unique<AdamsBashforth2>();
    }
    const std::array<std::string, 2> names{"euler", "adams-bashforth-2"};
    fail(unknown_name_message("integrator", name, names));
}

} // namespace capsim::coupler
