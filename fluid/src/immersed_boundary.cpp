#include "capsim/fluid/immersed_boundary.hpp"

#include "capsim/core/error.hpp"
#include "capsim/core/names.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <omp.h>

// Without AVX, GCC notes (-Wpsabi) that passing the 32-byte Vec4 by value has another ABI. Only functions
// and lambdas with internal linkage here take or return it, so no such call crosses a compiled boundary.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace capsim::fluid {

namespace {

int resolve_threads(int threads) {
    return threads > 0 ? threads : omp_get_max_threads();
}

// Four neighbouring cells of a stencil row as one vector (GCC/Clang vector extension: AVX when available,
// pairs of SSE2 operations otherwise). memcpy keeps the unaligned loads and stores well defined.
using Vec4 = double __attribute__((vector_size(32)));

inline Vec4 load4(const double* p) {
    Vec4 v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

inline void store4(double* p, const Vec4& v) {
    std::memcpy(p, &v, sizeof v);
}

inline double sum4(const Vec4& v) {
    return (v[0] + v[1]) + (v[2] + v[3]);
}

/// z-plane ranges owned by each thread, balanced by the number of stencils whose middle plane falls in them.
std::vector<int> plane_partition(const BlockGeometry& g, std::span<const NodeStencil> stencils, int threads) {
    const int nz = g.extent[2];
    std::vector<std::int64_t> count(nz + 1, 0);
    for (const NodeStencil& s : stencils) {
        ++count[s.iz[1] + 1];
    }
    for (int k = 0; k < nz; ++k) {
        count[k + 1] += count[k];
    }
    std::vector<int> bounds(static_cast<std::size_t>(std::max(threads, 1)) + 1, nz);
    bounds.front() = 0;
    const auto total = static_cast<double>(stencils.size());
    for (int t = 1; t < threads; ++t) {
        const auto target = static_cast<std::int64_t>(std::ceil(total * t / threads));
        bounds[t] = static_cast<int>(std::lower_bound(count.begin(), count.end(), target) - count.begin());
        bounds[t] = std::clamp(bounds[t], bounds[t - 1], nz);
    }
    return bounds;
}

/// Calls visit(cell_row, weight_yz, stencil_node, s) for every (y, z) row of every stencil that lies in the
/// calling thread's planes; threads own disjoint planes, so visits of different threads touch different
/// cells.
template <class Visit>
void for_owned_rows(const BlockGeometry& g, std::span<const NodeStencil> stencils, int threads, Visit visit) {
    const std::vector<int> bounds = plane_partition(g, stencils, threads);
    const std::int64_t nx = g.extent[0];
    const std::int64_t ny = g.extent[1];
    const auto nodes = static_cast<std::int64_t>(stencils.size());
#pragma omp parallel num_threads(threads)
    {
        const int t = omp_get_thread_num();
        const int lo = bounds[t];
        const int hi = bounds[t + 1];
        for (std::int64_t n = 0; n < nodes && lo < hi; ++n) {
            const NodeStencil& s = stencils[n];
            for (int c = 0; c < 4; ++c) {
                if (s.iz[c] < lo || s.iz[c] >= hi) {
                    continue;
                }
                for (int b = 0; b < 4; ++b) {
                    visit((s.iy[b] + ny * s.iz[c]) * nx, s.wy[b] * s.wz[c], n, s);
                }
            }
        }
    }
}

} // namespace

namespace {

const DeltaKernelNames& names_of(DeltaKernel kernel) {
    for (const DeltaKernelNames& k : delta_kernels) {
        if (k.kernel == kernel) {
            return k;
        }
    }
    fail("delta kernel " + std::to_string(static_cast<int>(kernel)) + " has no entry in delta_kernels");
}

} // namespace

void mark_stencil_rows(const BlockGeometry& geometry, std::span<const NodeStencil> stencils,
                       std::span<std::uint8_t> rows) {
    const std::int64_t ny = geometry.extent[1];
    CAPSIM_VERIFY(static_cast<std::int64_t>(rows.size()) == ny * geometry.extent[2],
                  "mark_stencil_rows got " << rows.size() << " row flags for a block of " << ny << " x "
                                           << geometry.extent[2] << " rows");
    for (const NodeStencil& s : stencils) {
        for (int c = 0; c < 4; ++c) {
            for (int b = 0; b < 4; ++b) {
                rows[static_cast<std::size_t>(s.iy[b] + ny * s.iz[c])] = 1;
            }
        }
    }
}

std::string delta_kernel_name(DeltaKernel kernel) {
    return std::string(names_of(kernel).name);
}

DeltaKernel delta_kernel_from_name(std::string_view name) {
    return entry_named(delta_kernels, "delta kernel", name).kernel;
}

double cosine_delta(double r) {
    const double x = std::abs(r);
    return x <= 2.0 ? 0.25 * (1.0 + std::cos(0.5 * std::numbers::pi * x)) : 0.0;
}

double peskin4_delta(double r) {
    const double x = std::abs(r);
    if (x <= 1.0) {
        return (3.0 - 2.0 * x + std::sqrt(1.0 + 4.0 * x - 4.0 * x * x)) / 8.0;
    }
    if (x <= 2.0) {
        return (5.0 - 2.0 * x - std::sqrt(std::max(0.0, -7.0 + 12.0 * x - 4.0 * x * x))) / 8.0;
    }
    return 0.0;
}

double delta(DeltaKernel kernel, double r) {
    return kernel == DeltaKernel::cosine ? cosine_delta(r) : peskin4_delta(r);
}

namespace {

/// Whether a stencil's four x cells are neighbours in memory, taken as one vector: in a block, when they
/// are four successive indices (a wrapped stencil is not); in a frame, also only when none lies beyond an x
/// face, so that a stencil across one does the arithmetic of the wrapped stencil on the ghost cells.
struct InBlock {
    bool operator()(const NodeStencil& s) const { return s.ix[3] == s.ix[0] + 3; }
};
struct InFrame {
    int first, end; // the owned x cells of the frame
    bool operator()(const NodeStencil& s) const {
        return s.ix[3] == s.ix[0] + 3 && s.ix[0] >= first && s.ix[3] < end;
    }
};

InFrame owned_x(const GhostFrame& frame) {
    const int first = frame.margin(FaceSide::x_low);
    return {first, first + frame.block().extent[0]};
}

} // namespace

void check_forces_finite(std::span<const double> forces) {
    for (std::size_t n = 0; 3 * n < forces.size(); ++n) {
        const double* F = forces.data() + 3 * n;
        CAPSIM_VERIFY(std::isfinite(F[0]) && std::isfinite(F[1]) && std::isfinite(F[2]),
                      "nodal force on immersed-boundary node " << n << " is (" << F[0] << ", " << F[1] << ", "
                                                               << F[2] << ")");
    }
}

namespace {

template <class Contiguous>
void spread_with(const BlockGeometry& g, std::span<const NodeStencil> stencils,
                 std::span<const double> forces, std::span<double> force_density, int threads,
                 Contiguous contiguous) {
    const std::int64_t cells = g.cells();
    CAPSIM_VERIFY(forces.size() == 3 * stencils.size(),
                  "nodal forces have " << forces.size() << " values; 3 * " << stencils.size()
                                       << " nodes need " << 3 * stencils.size());
    CAPSIM_VERIFY(static_cast<std::int64_t>(force_density.size()) == 3 * cells,
                  "force density field has " << force_density.size() << " values; the block needs 3 * "
                                             << cells);
    check_forces_finite(forces);
    const double inv_volume = 1.0 / (g.spacing * g.spacing * g.spacing);
    double* const fx = force_density.data();
    double* const fy = fx + cells;
    double* const fz = fy + cells;
    for_owned_rows(g, stencils, resolve_threads(threads),
                   [&](std::int64_t row, double wyz, std::int64_t n, const NodeStencil& s) {
                       const double w = wyz * inv_volume;
                       const double Fx = forces[3 * n] * w;
                       const double Fy = forces[3 * n + 1] * w;
                       const double Fz = forces[3 * n + 2] * w;
                       if (contiguous(s)) { // four neighbouring cells as one vector
                           const Vec4 wx = load4(s.wx.data());
                           double* p = fx + row + s.ix[0];
                           store4(p, load4(p) + Fx * wx);
                           p = fy + row + s.ix[0];
                           store4(p, load4(p) + Fy * wx);
                           p = fz + row + s.ix[0];
                           store4(p, load4(p) + Fz * wx);
                           return;
                       }
                       for (int a = 0; a < 4; ++a) {
                           const std::int64_t cell = row + s.ix[a];
                           fx[cell] += Fx * s.wx[a];
                           fy[cell] += Fy * s.wx[a];
                           fz[cell] += Fz * s.wx[a];
                       }
                   });
}

} // namespace

void spread_forces(const BlockGeometry& g, std::span<const NodeStencil> stencils,
                   std::span<const double> forces, std::span<double> force_density, int threads) {
    spread_with(g, stencils, forces, force_density, threads, InBlock{});
}

void spread_forces(const GhostFrame& frame, std::span<const NodeStencil> stencils,
                   std::span<const double> forces, std::span<double> frame_force_density, int threads) {
    spread_with(frame.geometry(), stencils, forces, frame_force_density, threads, owned_x(frame));
}

void spread_step_forces(Block& block, std::span<const NodeStencil> previous,
                        std::span<const NodeStencil> stencils, std::span<const double> forces,
                        bool clear_whole, std::vector<std::uint8_t>& forced_rows, int threads) {
    const BlockGeometry& g = block.geometry();
    if (clear_whole) {
        std::fill(block.force().begin(), block.force().end(), 0.0);
    } else {
        clear_stencil_region(g, previous, block.force(), threads);
    }
    spread_forces(g, stencils, forces, block.force(), threads);
    // Sparse forcing: only the rows the stencils reach read the force and write the velocity.
    forced_rows.assign(static_cast<std::size_t>(g.extent[1]) * g.extent[2], 0);
    mark_stencil_rows(g, stencils, forced_rows);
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
    std::array<int, 3> lo{g.extent[0], g.extent[1], g.extent[2]};
    std::array<int, 3> hi{-1, -1, -1};
    for (const NodeStencil& s : stencils) {
        for (int m = 0; m < 4; ++m) {
            lo[0] = std::min(lo[0], s.ix[m]);
            hi[0] = std::max(hi[0], s.ix[m]);
            lo[1] = std::min(lo[1], s.iy[m]);
            hi[1] = std::max(hi[1], s.iy[m]);
            lo[2] = std::min(lo[2], s.iz[m]);
            hi[2] = std::max(hi[2], s.iz[m]);
        }
    }
    double* const f = force_density.data();
    const std::int64_t nx = g.extent[0];
    const std::int64_t ny = g.extent[1];
    const std::size_t width = static_cast<std::size_t>(hi[0] - lo[0] + 1);
#pragma omp parallel for collapse(2) schedule(static) num_threads(resolve_threads(threads))
    for (int k = lo[2]; k <= hi[2]; ++k) {
        for (int j = lo[1]; j <= hi[1]; ++j) {
            const std::int64_t row = (j + ny * k) * nx + lo[0];
            for (int c = 0; c < 3; ++c) {
                std::fill_n(f + c * cells + row, width, 0.0);
            }
        }
    }
}

namespace {

template <class Contiguous>
void interpolate_with(const BlockGeometry& g, std::span<const NodeStencil> stencils,
                      std::span<const double> velocity_field, std::span<double> velocities, int threads,
                      Contiguous is_contiguous) {
    const std::int64_t cells = g.cells();
    CAPSIM_VERIFY(static_cast<std::int64_t>(velocity_field.size()) == 3 * cells,
                  "velocity field has " << velocity_field.size() << " values; the block needs 3 * " << cells);
    CAPSIM_VERIFY(velocities.size() == 3 * stencils.size(),
                  "node velocities have room for " << velocities.size() << " values; 3 * " << stencils.size()
                                                   << " nodes need " << 3 * stencils.size());
    const std::int64_t nx = g.extent[0];
    const std::int64_t ny = g.extent[1];
    const double* const ux = velocity_field.data();
    const double* const uy = ux + cells;
    const double* const uz = uy + cells;
    const auto nodes = static_cast<std::int64_t>(stencils.size());
#pragma omp parallel for schedule(static) num_threads(resolve_threads(threads))
    for (std::int64_t n = 0; n < nodes; ++n) {
        const NodeStencil& s = stencils[n];
        const bool contiguous = is_contiguous(s);
        double Ux = 0.0;
        double Uy = 0.0;
        double Uz = 0.0;
        for (int c = 0; c < 4; ++c) {
            for (int b = 0; b < 4; ++b) {
                const std::int64_t row = (s.iy[b] + ny * s.iz[c]) * nx;
                const double wyz = s.wy[b] * s.wz[c];
                double rx = 0.0;
                double ry = 0.0;
                double rz = 0.0;
                if (contiguous) { // four neighbouring cells as one vector
                    const Vec4 wx = load4(s.wx.data());
                    rx = sum4(wx * load4(ux + row + s.ix[0]));
                    ry = sum4(wx * load4(uy + row + s.ix[0]));
                    rz = sum4(wx * load4(uz + row + s.ix[0]));
                } else {
                    for (int a = 0; a < 4; ++a) {
                        rx += s.wx[a] * ux[row + s.ix[a]];
                        ry += s.wx[a] * uy[row + s.ix[a]];
                        rz += s.wx[a] * uz[row + s.ix[a]];
                    }
                }
                Ux += wyz * rx;
                Uy += wyz * ry;
                Uz += wyz * rz;
            }
        }
        velocities[3 * n] = Ux;
        velocities[3 * n + 1] = Uy;
        velocities[3 * n + 2] = Uz;
    }
}

} // namespace

void interpolate_velocity(const BlockGeometry& g, std::span<const NodeStencil> stencils,
                          std::span<const double> velocity_field, std::span<double> velocities, int threads) {
    interpolate_with(g, stencils, velocity_field, velocities, threads, InBlock{});
}

void interpolate_velocity(const GhostFrame& frame, std::span<const NodeStencil> stencils,
                          std::span<const double> frame_velocity_field, std::span<double> velocities,
                          int threads) {
    interpolate_with(frame.geometry(), stencils, frame_velocity_field, velocities, threads, owned_x(frame));
}

} // namespace capsim::fluid
