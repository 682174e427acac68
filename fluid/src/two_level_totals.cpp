// The two-level lattice's mass and momentum (TwoLevelLattice::totals, refinement.hpp): the fine interior and
// the coarse nodes' uncovered parts, summed along rows.

#include "capsim/fluid/refinement.hpp"

#include <algorithm>
#include <vector>

namespace capsim::fluid {

using d3q19::e;
using d3q19::Q;

namespace {

/// Adds sum_i weight[i] (sum_q f_q, sum_q e_q f_q) over the nodes i0 <= i < i1 of row (j, k) of `block` to
/// `t`, population by population along the row (a vectorised sum per population; 19 additions chained node
/// after node took milliseconds per sweep at paper size). Nodes of weight 0 are left out, not multiplied.
void add_row(const Block& block, int j, int k, int i0, int i1, const double* weight,
             TwoLevelLattice::Totals& t) {
    const PopulationsIn f = block.populations();
    const std::int64_t p0 = block.population_index(0, j, k);
    double mass = 0.0;
    std::array<double, 3> momentum{0.0, 0.0, 0.0};
    for (int q = 0; q < Q; ++q) {
        double sum = 0.0;
#pragma omp simd reduction(+ : sum)
        for (int i = i0; i < i1; ++i) {
            sum += weight[i] > 0.0 ? weight[i] * f.get(q, p0 + i) : 0.0;
        }
        mass += sum;
        for (int a = 0; a < 3; ++a) {
            momentum[a] += e[q][a] * sum;
        }
    }
    t.mass += mass;
    for (int a = 0; a < 3; ++a) {
        t.momentum[a] += momentum[a];
    }
}

} // namespace

TwoLevelLattice::Totals TwoLevelLattice::totals() const {
    Totals t;
    const BlockGeometry& fg = fine_.geometry();
    const std::vector<double> ones(static_cast<std::size_t>(fg.extent[0]), 1.0);
    for (int k = 1; k + 1 < fg.extent[2]; ++k) { // the fine block without its ghost layer
        for (int j = 1; j + 1 < fg.extent[1]; ++j) {
            add_row(fine_, j, k, 1, fg.extent[0] - 1, ones.data(), t);
        }
    }
    // A coarse node stands for 8 fine cells, less the part of its cell [2m, 2m + 2] along each axis that the
    // fine nodes' cells [lower + 1.5, upper - 1.5] cover.
    const BlockGeometry& cg = coarse_.geometry();
    std::array<std::vector<double>, 3> covered;
    for (int a = 0; a < 3; ++a) {
        const double lo = box_.lower[a] + 1.5;
        const double hi = box_.upper[a] - 1.5;
        for (int m = 0; m < cg.extent[a]; ++m) {
            const double from = cg.origin[a] + 2.0 * m;
            covered[a].push_back(std::max(0.0, std::min(from + 2.0, hi) - std::max(from, lo)) / 2.0);
        }
    }
    std::vector<double> weight(static_cast<std::size_t>(cg.extent[0]));
    for (int k = 0; k < cg.extent[2]; ++k) {
        for (int j = 0; j < cg.extent[1]; ++j) {
            const double covered_yz =
                covered[1][static_cast<std::size_t>(j)] * covered[2][static_cast<std::size_t>(k)];
            for (int i = 0; i < cg.extent[0]; ++i) {
                weight[static_cast<std::size_t>(i)] =
                    8.0 * (1.0 - covered[0][static_cast<std::size_t>(i)] * covered_yz);
            }
            add_row(coarse_, j, k, 0, cg.extent[0], weight.data(), t);
        }
    }
    return t;
}

} // namespace capsim::fluid
