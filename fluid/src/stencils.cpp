// The immersed boundary's stencils (immersed_boundary.hpp): the kernel weights of each node and the cells
// they fall on, the cells beyond a face being what the face's fill makes them (ghost_fill.hpp), and the
// refusal of a node out of place.

#include "capsim/core/error.hpp"
#include "capsim/fluid/immersed_boundary.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <omp.h>
#include <vector>

namespace capsim::fluid {

namespace {

int resolve_threads(int threads) {
    return threads > 0 ? threads : omp_get_max_threads();
}

const char axis_name[] = "xyz";

/// sin(pi a / 2) and cos(pi a / 2) for a in [0, 1), from Taylor polynomials on |x| <= pi/4 around the
/// midpoint a = 1/2 (truncation below 5e-17): the library calls would cost more than the rest of the stencil.
void sin_cos_half_pi(double a, double& s, double& c) {
    const double x = 0.5 * std::numbers::pi * (a - 0.5);
    const double y = x * x;
    const double sx =
        x * (1.0 + y * (-1.0 / 6 +
                        y * (1.0 / 120 +
                             y * (-1.0 / 5040 +
                                  y * (1.0 / 362880 + y * (-1.0 / 39916800 + y * (1.0 / 6227020800.0 -
                                                                                  y / 1307674368000.0)))))));
    const double cx =
        1.0 +
        y * (-0.5 + y * (1.0 / 24 +
                         y * (-1.0 / 720 +
                              y * (1.0 / 40320 + y * (-1.0 / 3628800 +
                                                      y * (1.0 / 479001600 + y * (-1.0 / 87178291200.0 +
                                                                                  y / 20922789888000.0)))))));
    // pi a / 2 = pi/4 + x
    s = std::numbers::sqrt2 * 0.5 * (sx + cx);
    c = std::numbers::sqrt2 * 0.5 * (cx - sx);
}

/// The four 1-D weights phi(a + 1), phi(a), phi(a - 1), phi(a - 2) for the fractional offset a in [0, 1).
std::array<double, 4> axis_weights(DeltaKernel kernel, double a) {
    if (kernel == DeltaKernel::cosine) {
        // cos(pi (a + 1) / 2) = -sin(pi a / 2), cos(pi (a - 1) / 2) = sin(pi a / 2), cos(pi (a - 2) / 2) =
        // -cos(pi a / 2): one sine and one cosine per axis instead of four cosines.
        double s = 0.0;
        double c = 0.0;
        sin_cos_half_pi(a, s, c);
        return {0.25 * (1.0 - s), 0.25 * (1.0 + c), 0.25 * (1.0 + s), 0.25 * (1.0 - c)};
    }
    return {peskin4_delta(a + 1.0), peskin4_delta(a), peskin4_delta(a - 1.0), peskin4_delta(a - 2.0)};
}

/// How far along each axis a node may go, from the fills of its faces (ghost_fill.hpp).
struct AxisReach {
    std::array<bool, 3> crossed_both{}; // both faces let stencils cross: the node lies in [0, extent)
    std::array<bool, 6> crosses{};      // per face
    std::array<double, 6> depth{};      // per face that is not crossed: the plane to keep the half-width from
};

AxisReach reach_of(const FaceFills& fills) {
    AxisReach r;
    for (int f = 0; f < 6; ++f) {
        r.crosses[f] = fills[f] != nullptr && fills[f]->stencils_cross();
        // A wall's plane is the face itself; a fill's ghost layer lies ghost_depth inside it.
        r.depth[f] = fills[f] == nullptr || r.crosses[f] ? 0.0 : fills[f]->ghost_depth();
    }
    for (int a = 0; a < 3; ++a) {
        r.crossed_both[a] = r.crosses[2 * a] && r.crosses[2 * a + 1];
    }
    return r;
}

/// Why node n cannot be placed; only called once a node has been found invalid.
[[noreturn]] void refuse_node(const BlockGeometry& g, const FaceFills& fills, std::span<const double> x,
                              std::int64_t n) {
    const double* p = x.data() + 3 * n;
    for (int a = 0; a < 3; ++a) {
        CAPSIM_VERIFY(std::isfinite(p[a]), "immersed-boundary node " << n << " has position (" << p[0] << ", "
                                                                     << p[1] << ", " << p[2] << ")");
    }
    const AxisReach reach = reach_of(fills);
    for (int a = 0; a < 3; ++a) {
        const double t = (p[a] - g.origin[a]) / g.spacing;
        const double lo = g.origin[a];
        const double hi = g.origin[a] + g.extent[a] * g.spacing;
        if (reach.crossed_both[a]) {
            CAPSIM_VERIFY(t >= 0.0 && t < g.extent[a],
                          "immersed-boundary node " << n << " at (" << p[0] << ", " << p[1] << ", " << p[2]
                                                    << ") is outside the block: " << axis_name[a]
                                                    << " must lie in [" << lo << ", " << hi << ")");
            continue;
        }
        // The edge a node must keep kernel_half_width from: a wall's plane, or the plane of the ghost layer
        // of an interface face (the kernel must not reach the nodes that the interface fills); a crossed
        // face asks only that the node be inside the block.
        const double lo_edge = reach.depth[2 * a];
        const double hi_edge = g.extent[a] - reach.depth[2 * a + 1];
        const double lo_keep = reach.crosses[2 * a] ? 0.0 : kernel_half_width;
        const double hi_keep = reach.crosses[2 * a + 1] ? 0.0 : kernel_half_width;
        const bool low = t - lo_edge - lo_keep < hi_edge - hi_keep - t;
        const FaceSide side = static_cast<FaceSide>(2 * a + (low ? 0 : 1));
        const bool interface = reach.depth[static_cast<int>(side)] > 0.0;
        const double edge = g.origin[a] + (low ? lo_edge : hi_edge) * g.spacing;
        CAPSIM_VERIFY(
            t >= lo_edge + lo_keep && (reach.crosses[2 * a + 1] ? t < hi_edge : t <= hi_edge - hi_keep),
            "immersed-boundary node " << n << " at (" << p[0] << ", " << p[1] << ", " << p[2] << ") is "
                                      << (low ? t - lo_edge : hi_edge - t) << " spacings from "
                                      << (interface ? "the interface layer of face " : "the face ")
                                      << face_name(side) << " (" << axis_name[a] << " = " << edge
                                      << ") of the block; the kernel reaches 2 spacings, so nodes must keep "
                                         "at least that distance ("
                                      << axis_name[a] << " in [" << lo + (lo_edge + lo_keep) * g.spacing
                                      << ", " << hi - (g.extent[a] - hi_edge + hi_keep) * g.spacing << "])");
    }
    // In place: then a cell it reaches beyond a face belongs to another block and no frame was given.
    fail("immersed-boundary node " + std::to_string(n) + " at (" + std::to_string(p[0]) + ", " +
         std::to_string(p[1]) + ", " + std::to_string(p[2]) +
         ") reaches cells that another block owns: its stencils need a ghost frame (GhostFrame)");
}

/// The ghost layer of an interface face for compute_stencils(geometry, faces, ...): filled from elsewhere
/// (the coarse-to-fine interface), never reached by a stencil.
class FilledLayer final : public GhostFill {
public:
    std::string name() const override { return "ghost layer"; }
    StepFill before_step(Block&) override { return {}; }
    void after_step(Block&) override {}
    bool stencils_cross() const override { return false; }
    int same_block_cell(int, int) const override { return -1; }
    void fill_cells(const GhostFrame&, FaceSide, std::span<double>) const override {}
    void sum_cells(const GhostFrame&, FaceSide, std::span<double>) const override {}
};

} // namespace

void compute_stencils(const BlockGeometry& g, const FaceFills& fills, DeltaKernel kernel,
                      std::span<const double> positions, std::vector<NodeStencil>& stencils, int threads,
                      const GhostFrame* frame) {
    CAPSIM_VERIFY(positions.size() % 3 == 0, "node positions have "
                                                 << positions.size()
                                                 << " values, not a multiple of 3 (x y z per node)");
    CAPSIM_VERIFY(frame == nullptr || frame->block().extent == g.extent,
                  "compute_stencils got a ghost frame of another block");
    const auto nodes = static_cast<std::int64_t>(positions.size() / 3);
    stencils.resize(static_cast<std::size_t>(nodes));
    const AxisReach reach = reach_of(fills);
    std::array<double, 3> lowest{};
    std::array<double, 3> highest{};
    std::array<bool, 3> half_open{};
    // Per axis, the index a stencil holds for each cell index -2 ... extent + 1 (kernel_half_width beyond
    // either face), looked up as the stencil is built: in the block the cell itself, beyond a face what its
    // fill makes it (same_block_cell; -1: another block owns it), in a frame the frame index.
    const auto half = static_cast<int>(kernel_half_width);
    std::array<std::vector<std::int32_t>, 3> cells;
    std::array<const std::int32_t*, 3> cell_of{};
    for (int a = 0; a < 3; ++a) {
        half_open[a] = reach.crosses[2 * a + 1];
        lowest[a] = reach.crosses[2 * a] ? 0.0 : kernel_half_width + reach.depth[2 * a];
        highest[a] =
            reach.crosses[2 * a + 1] ? g.extent[a] : g.extent[a] - kernel_half_width - reach.depth[2 * a + 1];
        const int n = g.extent[a];
        const int shift = frame != nullptr ? frame->margin(static_cast<FaceSide>(2 * a)) : 0;
        for (int i = -half; i < n + half; ++i) {
            const GhostFill* beyond = i < 0 ? fills[2 * a] : (i >= n ? fills[2 * a + 1] : nullptr);
            const bool resolve =
                beyond != nullptr && frame == nullptr && reach.crosses[2 * a + (i < 0 ? 0 : 1)];
            cells[a].push_back(resolve ? beyond->same_block_cell(i, n) : i + shift);
        }
        cell_of[a] = cells[a].data() + half;
    }
    // A node out of place, or one whose cells beyond a face another block owns (with no frame), is `bad`.
    std::int64_t bad = std::numeric_limits<std::int64_t>::max();
#pragma omp parallel for schedule(static) num_threads(resolve_threads(threads)) reduction(min                \
                                                                                          : bad)             \
    firstprivate(lowest, highest, half_open, cell_of)
    for (std::int64_t n = 0; n < nodes; ++n) {
        NodeStencil& s = stencils[n];
        for (int a = 0; a < 3; ++a) {
            const double t = (positions[3 * n + a] - g.origin[a]) / g.spacing;
            // Beside a crossed face the range ends at the face, half-open above (so that a node of a
            // periodic axis maps to one place); beside the others it is closed, 2 spacings in. NaN fails.
            const bool inside = t >= lowest[a] && (half_open[a] ? t < highest[a] : t <= highest[a]);
            if (!inside) {
                bad = std::min(bad, n);
                break;
            }
            const double sn = t - 0.5; // position in node indices
            const double fl = std::floor(sn);
            const auto base = static_cast<int>(fl) - 1;
            const std::array<double, 4> wgt = axis_weights(kernel, sn - fl);
            std::array<std::int32_t, 4>& idx = a == 0 ? s.ix : (a == 1 ? s.iy : s.iz);
            std::array<double, 4>& wa = a == 0 ? s.wx : (a == 1 ? s.wy : s.wz);
            for (int m = 0; m < 4; ++m) {
                const std::int32_t i = cell_of[a][base + m];
                bad = i < 0 ? std::min(bad, n) : bad;
                idx[m] = i;
                wa[m] = wgt[m];
            }
        }
    }
    if (bad != std::numeric_limits<std::int64_t>::max()) {
        refuse_node(g, fills, positions, bad);
    }
}

void compute_stencils(const BlockGeometry& g, const BlockFaces& faces, DeltaKernel kernel,
                      std::span<const double> positions, std::vector<NodeStencil>& stencils, int threads) {
    static FilledLayer layer;
    compute_stencils(g, default_fills(faces, &layer), kernel, positions, stencils, threads);
}

} // namespace capsim::fluid
