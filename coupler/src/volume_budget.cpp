#include "capsim/coupler/volume_budget.hpp"

#include "capsim/core/error.hpp"
#include "capsim/membrane/diagnostics.hpp"

#include <cmath>

namespace capsim::coupler {

VolumeBudget::VolumeBudget(std::vector<std::int32_t> triangles, double reference_volume, bool keep_volume)
    : triangles_(std::move(triangles))
    , reference_volume_(reference_volume)
    , keep_volume_(keep_volume) {
    CAPSIM_VERIFY(reference_volume_ > 0.0, "the reference volume is " << reference_volume_);
}

void VolumeBudget::add_flux(std::span<const double> positions, std::span<const double> velocities) {
    CAPSIM_ASSERT(positions.size() == velocities.size());
    flux_ += membrane::volume_rate(positions, triangles_, velocities);
}

double VolumeBudget::pressure_jump(std::span<const double> positions, std::span<const double> forces) {
    CAPSIM_ASSERT(positions.size() == forces.size());
    gradient_.resize(positions.size());
    membrane::volume_gradient(positions, triangles_, gradient_);
    double along = 0.0, norm2 = 0.0;
    for (std::size_t i = 0; i < positions.size(); ++i) {
        along += forces[i] * gradient_[i];
        norm2 += gradient_[i] * gradient_[i];
    }
    return -along / norm2;
}

void VolumeBudget::restore(std::span<double> positions) {
    if (!keep_volume_) {
        return;
    }
    gradient_.resize(positions.size());
    const double volume = membrane::volume_with_gradient(positions, triangles_, gradient_);
    double norm2 = 0.0;
    for (double g : gradient_) {
        norm2 += g * g;
    }
    // One Newton step along the gradient: V(X + c g) = V + c |g|^2 + O(c^2 |g|^2 / a), and c |g| is of the
    // order of one step's leak (1e-7 of a), so the error left is round-off.
    const double c = (reference_volume_ - volume) / norm2;
    for (std::size_t i = 0; i < positions.size(); ++i) {
        positions[i] += c * gradient_[i];
    }
    correction_ += reference_volume_ - volume;
}

} // namespace capsim::coupler
