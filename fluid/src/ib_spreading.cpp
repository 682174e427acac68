// Spreading of eq. 5 (immersed_boundary.hpp): nodal forces into a block's (or a frame's) force density,
// the clearing of last step's cells and the forced rows, and the step's forcing in one parallel region.
//
// No atomics and a result that does not depend on the number of threads: each thread owns a slab of
// z-planes and adds, in node order, only into its own cells, so every cell sums its contributions in node
// order whatever the split.

#include "ib_detail.hpp"

#include "capsim/core/error.hpp"
#include "capsim/fluid/immersed_boundary.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <omp.h>

namespace capsim::fluid {

namespace {

using detail::InBlock;
using detail::load4;
using detail::resolve_threads;
using detail::store4;
using detail::Vec4;

/// z-plane bounds (threads + 1 of them) that balance the number of stencils whose middle plane falls in
/// each thread's planes; `count[k + 1]` holds the stencils whose middle plane is k (count[0] = 0), and is
/// summed in place into a running total.
std::vector<int> plane_bounds(std::vector<std::int64_t>& count, std::int64_t stencils, int threads) {
    const int nz = static_cast<int>(count.size()) - 1;
    for (int k = 0; k < nz; ++k) {
        count[k + 1] += count[k];
    }
    std::vector<int> bounds(static_cast<std::size_t>(std::max(threads, 1)) + 1, nz);
    bounds.front() = 0;
    const auto total = static_cast<double>(stencils);
    for (int t = 1; t < threads; ++t) {
        const auto target = static_cast<std::int64_t>(std::ceil(total * t / threads));
        bounds[t] = static_cast<int>(std::lower_bound(count.begin(), count.end(), target) - count.begin());
        bounds[t] = std::clamp(bounds[t], bounds[t - 1], nz);
    }
    return bounds;
}

/// z-plane ranges owned by each thread, balanced by the number of stencils whose middle plane falls in them.
std::vector<int> plane_partition(const BlockGeometry& g, std::span<const NodeStencil> stencils, int threads) {
    std::vector<std::int64_t> count(static_cast<std::size_t>(g.extent[2]) + 1, 0);
    for (const NodeStencil& s : stencils) {
        ++count[s.iz[1] + 1];
    }
    return plane_bounds(count, static_cast<std::int64_t>(stencils.size()), threads);
}

/// The force density's three components and what a spreading thread needs of the block.
struct Density {
    double* fx;
    double* fy;
    double* fz;
    std::int64_t nx, ny;
    double inv_volume;
};

Density density_of(const BlockGeometry& g, std::span<const double> forces, std::size_t nodes,
                   std::span<double> force_density) {
    const std::int64_t cells = g.cells();
    CAPSIM_VERIFY(forces.size() == 3 * nodes, "nodal forces have " << forces.size() << " values; 3 * "
                                                                   << nodes << " nodes need " << 3 * nodes);
    CAPSIM_VERIFY(static_cast<std::int64_t>(force_density.size()) == 3 * cells,
                  "force density field has " << force_density.size() << " values; the block needs 3 * "
                                             << cells);
    double* const fx = force_density.data();
    return {fx,          fx + cells,  fx + 2 * cells,
            g.extent[0], g.extent[1], 1.0 / (g.spacing * g.spacing * g.spacing)};
}

/// The calling thread's share of spreading: every (y, z) row of every stencil that lies in planes [lo, hi),
/// in node order; with `rows`, flags each of those rows (one flag per row j + ny k).
template <class Contiguous>
void spread_planes(const Density& density, std::span<const NodeStencil> stencils, const double* forces,
                   int lo, int hi, Contiguous contiguous, std::uint8_t* rows) {
    // Local copies of the block's numbers and of each stencil: the stores into the field (and the row
    // flags, which may alias anything) would otherwise make the compiler reload them for every row.
    const Density d = density;
    const auto nodes = static_cast<std::int64_t>(stencils.size());
    for (std::int64_t n = 0; n < nodes && lo < hi; ++n) {
        const NodeStencil s = stencils[n];
        const bool vector = contiguous(s);
        const double F[3] = {forces[3 * n], forces[3 * n + 1], forces[3 * n + 2]};
        for (int c = 0; c < 4; ++c) {
            if (s.iz[c] < lo || s.iz[c] >= hi) {
                continue;
            }
            for (int b = 0; b < 4; ++b) {
                const std::int64_t row_index = s.iy[b] + d.ny * s.iz[c];
                if (rows != nullptr) {
                    rows[row_index] = 1;
                }
                const std::int64_t row = row_index * d.nx;
                const double w = s.wy[b] * s.wz[c] * d.inv_volume;
                const double Fx = F[0] * w;
                const double Fy = F[1] * w;
                const double Fz = F[2] * w;
                if (vector) { // four neighbouring cells as one vector
                    const Vec4 wx = load4(s.wx.data());
                    double* p = d.fx + row + s.ix[0];
                    store4(p, load4(p) + Fx * wx);
                    p = d.fy + row + s.ix[0];
                    store4(p, load4(p) + Fy * wx);
                    p = d.fz + row + s.ix[0];
                    store4(p, load4(p) + Fz * wx);
                    continue;
                }
                for (int a = 0; a < 4; ++a) {
                    const std::int64_t cell = row + s.ix[a];
                    d.fx[cell] += Fx * s.wx[a];
                    d.fy[cell] += Fy * s.wx[a];
                    d.fz[cell] += Fz * s.wx[a];
                }
            }
        }
    }
}

template <class Contiguous>
void spread_with(const BlockGeometry& g, std::span<const NodeStencil> stencils,
                 std::span<const double> forces, std::span<double> force_density, int threads,
                 Contiguous contiguous) {
    const Density d = density_of(g, forces, stencils.size(), force_density);
    check_forces_finite(forces);
    threads = resolve_threads(threads);
    const std::vector<int> bounds = plane_partition(g, stencils, threads);
#pragma omp parallel num_threads(threads)
    {
        const int t = omp_get_thread_num();
        spread_planes(d, stencils, forces.data(), bounds[t], bounds[t + 1], contiguous, nullptr);
    }
}

/// The bounding box of the cells the stencils reach, lo[a] ... hi[a] (empty: hi < lo).
struct CellBox {
    std::array<int, 3> lo{std::numeric_limits<int>::max(), std::numeric_limits<int>::max(),
                          std::numeric_limits<int>::max()};
    std::array<int, 3> hi{-1, -1, -1};

    void add(const NodeStencil& s) {
        for (int m = 0; m < 4; ++m) {
            lo[0] = std::min(lo[0], s.ix[m]);
            hi[0] = std::max(hi[0], s.ix[m]);
            lo[1] = std::min(lo[1], s.iy[m]);
            hi[1] = std::max(hi[1], s.iy[m]);
            lo[2] = std::min(lo[2], s.iz[m]);
            hi[2] = std::max(hi[2], s.iz[m]);
        }
    }
    void add(const CellBox& other) {
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], other.lo[a]);
            hi[a] = std::max(hi[a], other.hi[a]);
        }
    }
};

/// Zeroes the box's cells in planes [k_lo, k_hi) of the three components.
void clear_box(const BlockGeometry& g, const CellBox& box, int k_lo, int k_hi, double* f) {
    if (box.hi[0] < box.lo[0]) {
        return;
    }
    const std::int64_t cells = g.cells();
    const std::int64_t nx = g.extent[0];
    const std::int64_t ny = g.extent[1];
    const std::size_t width = static_cast<std::size_t>(box.hi[0] - box.lo[0] + 1);
    for (int k = std::max(k_lo, box.lo[2]); k < std::min(k_hi, box.hi[2] + 1); ++k) {
        for (int j = box.lo[1]; j <= box.hi[1]; ++j) {
            const std::int64_t row = (j + ny * k) * nx + box.lo[0];
            for (int c = 0; c < 3; ++c) {
                std::fill_n(f + c * cells + row, width, 0.0);
            }
        }
    }
}

CellBox whole_box(const BlockGeometry& g) {
    CellBox box;
    box.lo = {0, 0, 0};
    box.hi = {g.extent[0] - 1, g.extent[1] - 1, g.extent[2] - 1};
    return box;
}

/// What a step clears before it spreads: the cells of the previous stencils, or the whole block.
CellBox cleared_box(const BlockGeometry& g, std::span<const NodeStencil> previous, bool whole) {
    if (whole) {
        return whole_box(g);
    }
    CellBox box;
    for (const NodeStencil& s : previous) {
        box.add(s);
    }
    return box;
}

} // namespace

void spread_forces(const BlockGeometry& g, std::span<const NodeStencil> stencils,
                   std::span<const double> forces, std::span<double> force_density, int threads) {
    spread_with(g, stencils, forces, force_density, threads, InBlock{});
}

void spread_forces(const GhostFrame& frame, std::span<const NodeStencil> stencils,
                   std::span<const double> forces, std::span<double> frame_force_density, int threads) {
    spread_with(frame.geometry(), stencils, forces, frame_force_density, threads, detail::owned_x(frame));
}

void clear_stencil_region(const BlockGeometry& g, std::span<const NodeStencil> stencils,
                          std::span<double> force_density, int threads) {
    const std::int64_t cells = g.cells();
    CAPSIM_VERIFY(static_cast<std::int64_t>(force_density.size()) == 3 * cells,
                  "force density field has " << force_density.size() << " values; the block needs 3 * "
                                             << cells);
    if (stencils.empty()) {
        return;
    }
    const CellBox box = cleared_box(g, stencils, false);
    const int planes = box.hi[2] - box.lo[2] + 1;
#pragma omp parallel num_threads(resolve_threads(threads))
    {
        const int t = omp_get_thread_num();
        const int n = omp_get_num_threads();
        clear_box(g, box, box.lo[2] + planes * t / n, box.lo[2] + planes * (t + 1) / n, force_density.data());
    }
}

void spread_step_forces(Block& block, std::span<const NodeStencil> previous,
                        std::span<const NodeStencil> stencils, std::span<const double> forces,
                        bool clear_whole, std::vector<std::uint8_t>& forced_rows, int threads) {
    const BlockGeometry& g = block.geometry();
    const Density d = density_of(g, forces, stencils.size(), block.force());
    check_forces_finite(forces);
    threads = resolve_threads(threads);
    const std::vector<int> bounds = plane_partition(g, stencils, threads);
    const CellBox box = cleared_box(g, previous, clear_whole);
    forced_rows.assign(static_cast<std::size_t>(g.extent[1]) * g.extent[2], 0);
    // One region: each thread clears and spreads its own planes (and flags their rows), so the clearing
    // needs no barrier before the spreading.
#pragma omp parallel num_threads(threads)
    {
        const int t = omp_get_thread_num();
        clear_box(g, box, bounds[t], bounds[t + 1], d.fx);
        spread_planes(d, stencils, forces.data(), bounds[t], bounds[t + 1], InBlock{}, forced_rows.data());
    }
}

void place_and_spread_step(Block& block, const FaceFills& fills, DeltaKernel kernel,
                           std::span<const double> positions, std::span<const double> forces,
                           std::span<const NodeStencil> previous, std::vector<NodeStencil>& stencils,
                           bool clear_whole, std::vector<std::uint8_t>& forced_rows, int threads) {
    const BlockGeometry& g = block.geometry();
    CAPSIM_VERIFY(positions.size() % 3 == 0, "node positions have "
                                                 << positions.size()
                                                 << " values, not a multiple of 3 (x y z per node)");
    const auto nodes = static_cast<std::int64_t>(positions.size() / 3);
    stencils.resize(static_cast<std::size_t>(nodes));
    const Density d = density_of(g, forces, stencils.size(), block.force());
    const detail::StencilRules rules(g, fills, nullptr);
    constexpr int batch = detail::StencilRules::batch;
    const std::int64_t batches = (nodes + batch - 1) / batch;
    threads = resolve_threads(threads);
    const std::size_t planes = static_cast<std::size_t>(g.extent[2]) + 1;
    std::vector<std::int64_t> counts(static_cast<std::size_t>(threads) * planes, 0); // per thread
    std::vector<CellBox> boxes(static_cast<std::size_t>(threads));                   // of `previous`
    std::vector<int> bounds;
    CellBox box;
    constexpr std::int64_t none = std::numeric_limits<std::int64_t>::max();
    std::int64_t bad = none;       // the first node out of place
    std::int64_t bad_force = none; // the first node whose force is not finite
    forced_rows.assign(static_cast<std::size_t>(g.extent[1]) * g.extent[2], 0);
#pragma omp parallel num_threads(threads)
    {
        const int t = omp_get_thread_num();
        std::int64_t* const count_of = counts.data() + static_cast<std::size_t>(t) * planes;
#pragma omp for schedule(static) nowait
        for (std::size_t n = 0; n < previous.size(); ++n) {
            boxes[t].add(previous[n]);
        }
#pragma omp for schedule(static) reduction(min : bad, bad_force)
        for (std::int64_t b = 0; b < batches; ++b) {
            const auto count = static_cast<int>(std::min<std::int64_t>(batch, nodes - b * batch));
            const std::int64_t refused =
                rules.build_batch(kernel, positions.data(), b * batch, count, stencils.data());
            bad = refused >= 0 ? std::min(bad, refused) : bad;
            for (std::int64_t n = b * batch; n < b * batch + count; ++n) {
                const double* F = forces.data() + 3 * n;
                if (!(std::isfinite(F[0]) && std::isfinite(F[1]) && std::isfinite(F[2]))) {
                    bad_force = std::min(bad_force, n);
                }
                if (refused < 0) {
                    ++count_of[stencils[n].iz[1] + 1];
                }
            }
        }
        // The stencils are all known here (the loop's barrier): the split of the planes by them.
#pragma omp single
        if (bad == none && bad_force == none) {
            const int team = omp_get_num_threads();
            for (int u = 1; u < team; ++u) {
                for (std::size_t k = 0; k < planes; ++k) {
                    counts[k] += counts[u * planes + k];
                }
                boxes[0].add(boxes[u]);
            }
            counts.resize(planes);
            bounds = plane_bounds(counts, nodes, team);
            box = clear_whole ? whole_box(g) : boxes[0];
        }
        if (bad == none && bad_force == none) {
            clear_box(g, box, bounds[t], bounds[t + 1], d.fx);
            spread_planes(d, stencils, forces.data(), bounds[t], bounds[t + 1], InBlock{},
                          forced_rows.data());
        }
    }
    if (bad != none) {
        detail::refuse_node(g, fills, positions, bad);
    }
    if (bad_force != none) {
        check_forces_finite(forces);
    }
}

} // namespace capsim::fluid
