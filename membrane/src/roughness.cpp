#include "capsim/membrane/roughness.hpp"

#include "hinges.hpp"

#include "capsim/core/error.hpp"

#include <cmath>
#include <numbers>

namespace capsim::membrane {

std::vector<std::int32_t> mesh_hinges(const TriangleMesh& mesh) {
    std::vector<std::int32_t> hinges;
    for (const detail::EdgeHinge& e : detail::edge_hinges(mesh)) {
        hinges.insert(hinges.end(), {e.i, e.j, e.k, e.l});
    }
    return hinges;
}

void dihedral_angles(std::span<const double> x, std::span<const std::int32_t> hinges,
                     std::span<double> angles) {
    CAPSIM_VERIFY(hinges.size() == 4 * angles.size(),
                  hinges.size() << " hinge nodes for " << angles.size() << " angles, not 4 per angle");
    for (std::size_t h = 0; h < angles.size(); ++h) {
        angles[h] = detail::hinge_angle(x, &hinges[4 * h]);
    }
}

double rms_angle_change(std::span<const double> angles, std::span<const double> reference) {
    CAPSIM_VERIFY(angles.size() == reference.size() && !angles.empty(),
                  angles.size() << " angles against " << reference.size() << " reference angles");
    double sum = 0.0;
    for (std::size_t h = 0; h < angles.size(); ++h) {
        const double change = std::remainder(angles[h] - reference[h], 2.0 * std::numbers::pi);
        sum += change * change;
    }
    return std::sqrt(sum / static_cast<double>(angles.size()));
}

} // namespace capsim::membrane
