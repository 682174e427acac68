#pragma once
// What the two-level lattice's tests share (test_refinement.cpp, test_refinement_convergence.cpp).

#include "capsim/fluid/refinement.hpp"

#include <array>
#include <cmath>
#include <functional>
#include <utility>
#include <vector>

namespace capsim::fluid::test {

/// A box of nx ny nz fine spacings with walls at z = 0 and z = nz moving at -+U, refined in `box`.
inline TwoLevelLattice sheared(std::array<int, 3> n, const RefinementBox& box, double tau_fine, double U,
                               int threads = 1) {
    const BlockGeometry coarse{{n[0] / 2, n[1] / 2, n[2] / 2}, {0.0, 0.0, 0.0}, 2.0};
    return TwoLevelLattice(coarse, shear_faces({-U, 0, 0}, {U, 0, 0}), tau_fine, box, threads);
}

/// Relative L2 distance of a column of (z, u) from exact(z).
inline double relative_error(const std::vector<std::pair<double, double>>& zu,
                             const std::function<double(double)>& exact) {
    double err2 = 0.0, norm = 0.0;
    for (const auto& [z, u] : zu) {
        err2 += (u - exact(z)) * (u - exact(z));
        norm += exact(z) * exact(z);
    }
    return std::sqrt(err2 / norm);
}

} // namespace capsim::fluid::test
