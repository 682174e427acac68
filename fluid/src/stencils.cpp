// The immersed boundary's stencils (immersed_boundary.hpp): the kernel weights of each node and the cells
// they fall on, the cells beyond a face being what the face's fill makes them (ghost_fill.hpp), and the
// refusal of a node out of place.

#include "ib_detail.hpp"

#include "capsim/core/error.hpp"
#include "capsim/fluid/immersed_boundary.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <omp.h>
#include <vector>

namespace capsim::fluid {

namespace {

const char axis_name[] = "xyz";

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

namespace detail {

void refuse_node(const BlockGeometry& g, const FaceFills& fills, std::span<const double> x, std::int64_t n) {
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

StencilRules::StencilRules(const BlockGeometry& g, const FaceFills& fills, const GhostFrame* frame)
    : origin_(g.origin)
    , spacing_(g.spacing) {
    const AxisReach reach = reach_of(fills);
    // Per axis, the index a stencil holds for each cell index -2 ... extent + 1 (kernel_half_width beyond
    // either face), looked up as the stencil is built: in the block the cell itself, beyond a face what its
    // fill makes it (same_block_cell; -1: another block owns it), in a frame the frame index.
    const auto half = static_cast<int>(kernel_half_width);
    for (int a = 0; a < 3; ++a) {
        half_open_[a] = reach.crosses[2 * a + 1];
        lowest_[a] = reach.crosses[2 * a] ? 0.0 : kernel_half_width + reach.depth[2 * a];
        highest_[a] =
            reach.crosses[2 * a + 1] ? g.extent[a] : g.extent[a] - kernel_half_width - reach.depth[2 * a + 1];
        const int n = g.extent[a];
        const int shift = frame != nullptr ? frame->margin(static_cast<FaceSide>(2 * a)) : 0;
        for (int i = -half; i < n + half; ++i) {
            const GhostFill* beyond = i < 0 ? fills[2 * a] : (i >= n ? fills[2 * a + 1] : nullptr);
            const bool resolve =
                beyond != nullptr && frame == nullptr && reach.crosses[2 * a + (i < 0 ? 0 : 1)];
            cells_[a].push_back(resolve ? beyond->same_block_cell(i, n) : i + shift);
        }
        cell_of_[a] = cells_[a].data() + half;
    }
    for (int l = 0; l < 3 * batch; ++l) {
        lanes_.origin[l] = origin_[l % 3];
        lanes_.lowest[l] = lowest_[l % 3];
        lanes_.highest[l] = highest_[l % 3];
        lanes_.half_open[l] = half_open_[l % 3] ? -1 : 0;
    }
}

std::int64_t StencilRules::build_batch(DeltaKernel kernel, const double* positions, std::int64_t first,
                                       int count, NodeStencil* stencils) const {
    std::int64_t refused = -1;
    if (kernel != DeltaKernel::cosine) {
        for (int l = count - 1; l >= 0; --l) {
            refused = build(kernel, positions + 3 * (first + l), stencils[first + l]) ? refused : first + l;
        }
        return refused;
    }
    // Lane a + 3 l holds axis a of node first + l. Lanes beyond `count` repeat the last node; a node out of
    // place (or NaN) takes the offset of 0.5 in place of its own, so that every lane's floor and
    // conversion are defined.
    constexpr int lanes = 3 * batch;
    alignas(64) double w[4][lanes];
    alignas(64) std::int32_t base[lanes];
    alignas(64) std::int32_t inside[lanes];
    alignas(64) double x[lanes];
    for (int l = 0; l < lanes; ++l) {
        x[l] = positions[3 * first + std::min(l, 3 * count - 3 + l % 3)];
    }
    // build()'s arithmetic in vectors of four lanes; floor(sn) from the truncation, exact for these
    // magnitudes (a -0 floor would become +0, which only changes the sign of a zero offset a, and a enters
    // the weights only through a - 0.5).
    for (int l = 0; l < lanes; l += 4) {
        const Vec4 ta = (load4(x + l) - load4(lanes_.origin + l)) / spacing_;
        const Vec4 highest = load4(lanes_.highest + l);
        Vec4i open;
        std::memcpy(&open, lanes_.half_open + l, sizeof open);
        const Vec4i in = (ta >= load4(lanes_.lowest + l)) & (ta <= highest) & ~((ta == highest) & open);
        const Vec4 sn = in ? ta - 0.5 : Vec4{0.5, 0.5, 0.5, 0.5};
        const Vec4 truncated = __builtin_convertvector(__builtin_convertvector(sn, Vec4i), Vec4);
        const Vec4 fl = sn < truncated ? truncated - 1.0 : truncated;
        Vec4 sine;
        Vec4 cosine;
        sin_cos_half_pi(sn - fl, sine, cosine);
        store4(w[0] + l, 0.25 * (1.0 - sine));
        store4(w[1] + l, 0.25 * (1.0 + cosine));
        store4(w[2] + l, 0.25 * (1.0 + sine));
        store4(w[3] + l, 0.25 * (1.0 - cosine));
        const Vec4i b = __builtin_convertvector(fl, Vec4i) - 1;
        for (int m = 0; m < 4; ++m) {
            base[l + m] = static_cast<std::int32_t>(b[m]);
            inside[l + m] = in[m] != 0 ? 1 : 0;
        }
    }
    for (int l = count - 1; l >= 0; --l) {
        NodeStencil& s = stencils[first + l];
        bool good = true;
        for (int a = 0; a < 3; ++a) {
            std::array<std::int32_t, 4>& idx = a == 0 ? s.ix : (a == 1 ? s.iy : s.iz);
            std::array<double, 4>& wa = a == 0 ? s.wx : (a == 1 ? s.wy : s.wz);
            const int lane = a + 3 * l;
            good = good && inside[lane] != 0;
            for (int m = 0; m < 4 && good; ++m) {
                const std::int32_t i = cell_of_[a][base[lane] + m];
                good = i >= 0;
                idx[m] = i;
                wa[m] = w[m][lane];
            }
        }
        refused = good ? refused : first + l;
    }
    return refused;
}

} // namespace detail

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
    const detail::StencilRules rules(g, fills, frame);
    // A node out of place, or one whose cells beyond a face another block owns (with no frame), is `bad`.
    std::int64_t bad = std::numeric_limits<std::int64_t>::max();
    constexpr int batch = detail::StencilRules::batch;
    const std::int64_t batches = (nodes + batch - 1) / batch;
#pragma omp parallel for schedule(static) num_threads(detail::resolve_threads(threads)) reduction(min : bad)
    for (std::int64_t b = 0; b < batches; ++b) {
        const auto count = static_cast<int>(std::min<std::int64_t>(batch, nodes - b * batch));
        const std::int64_t refused =
            rules.build_batch(kernel, positions.data(), b * batch, count, stencils.data());
        bad = refused >= 0 ? std::min(bad, refused) : bad;
    }
    if (bad != std::numeric_limits<std::int64_t>::max()) {
        detail::refuse_node(g, fills, positions, bad);
    }
}

void compute_stencils(const BlockGeometry& g, const BlockFaces& faces, DeltaKernel kernel,
                      std::span<const double> positions, std::vector<NodeStencil>& stencils, int threads) {
    static FilledLayer layer;
    compute_stencils(g, default_fills(faces, &layer), kernel, positions, stencils, threads);
}

} // namespace capsim::fluid
