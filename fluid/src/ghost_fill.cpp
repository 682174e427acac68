// The periodic fill and the ghost frame of the immersed boundary (ghost_fill.hpp; docs/architecture.md,
// "A block's faces and their fills").

#include "capsim/fluid/ghost_fill.hpp"

#include "capsim/core/error.hpp"
#include "capsim/fluid/immersed_boundary.hpp"

#include <algorithm>

namespace capsim::fluid {

namespace {

int axis_of(FaceSide side) {
    return static_cast<int>(side) / 2;
}

bool low_side(FaceSide side) {
    return static_cast<int>(side) % 2 == 0;
}

/// Copies the stored populations of the current set that point into the block through the face (e_axis =
/// inward: the 5 that the step pulls from a ghost node into the block; on an edge or a corner the others
/// come through the fills of the other faces, taken after this one) of the layer `from` along `axis` into
/// the layer `to`, over the block's whole extent in the other two axes: the raw stored values, so that the
/// copy is exact in either precision.
template <class Real>
void copy_layer(Block& block, int axis, int from, int to, int inward) {
    Real* f = block.population_array<Real>();
    const std::array<int, 3> n = block.geometry().extent;
    const int a = axis == 0 ? 1 : 0;
    const int b = axis == 2 ? 1 : 2;
    const std::int64_t stride = block.population_stride();
    for (int jb = 0; jb < n[b]; ++jb) {
        for (int ia = 0; ia < n[a]; ++ia) {
            std::array<int, 3> source{};
            source[axis] = from;
            source[a] = ia;
            source[b] = jb;
            std::array<int, 3> target = source;
            target[axis] = to;
            const std::int64_t s = block.population_index(source[0], source[1], source[2]);
            const std::int64_t t = block.population_index(target[0], target[1], target[2]);
            for (int q = 0; q < d3q19::Q; ++q) {
                if (d3q19::e[q][axis] == inward) {
                    f[q * stride + t] = f[q * stride + s];
                }
            }
        }
    }
}

/// Calls visit(ghost, owner) with the frame indices of every ghost cell beyond `side` of `frame` (over the
/// frame's whole extent in the other axes) and of the cell the periodic wrap makes it.
template <class Visit>
void for_each_wrapped_ghost(const GhostFrame& frame, FaceSide side, Visit visit) {
    const int axis = axis_of(side);
    const int m = frame.margin(side);
    const int low_margin = frame.margin(static_cast<FaceSide>(2 * axis));
    const int n = frame.block().extent[axis];
    const std::array<int, 3> extent = frame.geometry().extent;
    // Frame indices along the axis: the ghost cells, and the owned cell one period away.
    const int first = low_side(side) ? 0 : low_margin + n;
    const int shift = low_side(side) ? n : -n;
    const BlockGeometry& g = frame.geometry();
    std::array<int, 3> lo{0, 0, 0};
    std::array<int, 3> hi = extent;
    lo[axis] = first;
    hi[axis] = first + m;
    std::array<int, 3> c{};
    for (c[2] = lo[2]; c[2] < hi[2]; ++c[2]) {
        for (c[1] = lo[1]; c[1] < hi[1]; ++c[1]) {
            for (c[0] = lo[0]; c[0] < hi[0]; ++c[0]) {
                std::array<int, 3> owner = c;
                owner[axis] += shift;
                visit(g.cell_index(c[0], c[1], c[2]), g.cell_index(owner[0], owner[1], owner[2]));
            }
        }
    }
}

} // namespace

PeriodicFill::PeriodicFill(FaceSide side, PeriodicLayout layout)
    : side_(side)
    , layout_(layout) {}

StepFill PeriodicFill::before_step(Block& block) {
    if (layout_ == PeriodicLayout::in_kernel) {
        CAPSIM_VERIFY(block.faces()[static_cast<int>(side_)].kind == FaceKind::periodic,
                      "the periodic fill of face " << face_name(side_)
                                                   << " wraps in the kernel, but that face is not periodic");
        return {}; // the gather wraps by index arithmetic (collide_stream.cpp)
    }
    const int axis = axis_of(side_);
    const int n = block.geometry().extent[axis];
    CAPSIM_VERIFY(block.faces()[static_cast<int>(side_)].kind == FaceKind::interface && n >= 3,
                  "the periodic fill of face " << face_name(side_)
                                               << " as a ghost layer needs an interface face there");
    // Ghost 0 is owned node n - 2 (one period, n - 2 nodes, below it), ghost n - 1 is owned node 1.
    const int to = low_side(side_) ? 0 : n - 1;
    const int from = low_side(side_) ? n - 2 : 1;
    const int inward = low_side(side_) ? 1 : -1;
    if (block.precision() == PopulationPrecision::single_precision) {
        copy_layer<float>(block, axis, from, to, inward);
    } else {
        copy_layer<double>(block, axis, from, to, inward);
    }
    return {};
}

void PeriodicFill::fill_cells(const GhostFrame& frame, FaceSide side, std::span<double> field) const {
    const std::int64_t cells = frame.cells();
    for_each_wrapped_ghost(frame, side, [&](std::int64_t ghost, std::int64_t owner) {
        for (int c = 0; c < 3; ++c) {
            field[c * cells + ghost] = field[c * cells + owner];
        }
    });
}

void PeriodicFill::sum_cells(const GhostFrame& frame, FaceSide side, std::span<double> field) const {
    const std::int64_t cells = frame.cells();
    for_each_wrapped_ghost(frame, side, [&](std::int64_t ghost, std::int64_t owner) {
        for (int c = 0; c < 3; ++c) {
            field[c * cells + owner] += field[c * cells + ghost];
            field[c * cells + ghost] = 0.0;
        }
    });
}

FaceFills default_fills(const BlockFaces& faces, GhostFill* interface) {
    static PeriodicFill wraps[6] = {
        {FaceSide::x_low, PeriodicLayout::in_kernel}, {FaceSide::x_high, PeriodicLayout::in_kernel},
        {FaceSide::y_low, PeriodicLayout::in_kernel}, {FaceSide::y_high, PeriodicLayout::in_kernel},
        {FaceSide::z_low, PeriodicLayout::in_kernel}, {FaceSide::z_high, PeriodicLayout::in_kernel}};
    FaceFills fills{};
    for (int f = 0; f < 6; ++f) {
        switch (faces[f].kind) {
        case FaceKind::periodic:
            fills[f] = &wraps[f];
            break;
        case FaceKind::interface:
            fills[f] = interface;
            break;
        case FaceKind::moving_wall:
            fills[f] = nullptr;
            break;
        }
    }
    return fills;
}

namespace {

/// Whether fills[f] already appeared at a lower face (a fill serving several faces runs once).
bool seen_before(const FaceFills& fills, int f) {
    return std::find(fills.begin(), fills.begin() + f, fills[f]) != fills.begin() + f;
}

} // namespace

StepFill fill_before_step(const FaceFills& fills, Block& block) {
    StepFill merged;
    for (int f = 0; f < 6; ++f) {
        if (fills[f] == nullptr || seen_before(fills, f)) {
            continue;
        }
        const StepFill s = fills[f]->before_step(block);
        CAPSIM_VERIFY((s.capture == nullptr || merged.capture == nullptr) &&
                          (s.overlay == nullptr || merged.overlay == nullptr),
                      "two fills of one block both give the step a capture or an overlay");
        if (s.capture != nullptr) {
            merged.capture = s.capture;
        }
        if (s.overlay != nullptr) {
            merged.overlay = s.overlay;
            merged.overlay_set = s.overlay_set;
        }
    }
    return merged;
}

void fill_after_step(const FaceFills& fills, Block& block) {
    for (int f = 0; f < 6; ++f) {
        if (fills[f] != nullptr && !seen_before(fills, f)) {
            fills[f]->after_step(block);
        }
    }
}

GhostFrame::GhostFrame(const BlockGeometry& block, const FaceFills& fills)
    : block_(block)
    , frame_(block) {
    const auto half = static_cast<int>(kernel_half_width);
    for (int f = 0; f < 6; ++f) {
        margin_[f] = fills[f] != nullptr && fills[f]->stencils_cross() ? half : 0;
    }
    for (int a = 0; a < 3; ++a) {
        CAPSIM_VERIFY(margin_[2 * a] + margin_[2 * a + 1] == 0 || block.extent[a] >= half,
                      "a ghost frame needs at least " << half
                                                      << " cells along an axis whose faces it crosses");
        frame_.extent[a] = block.extent[a] + margin_[2 * a] + margin_[2 * a + 1];
        frame_.origin[a] = block.origin[a] - margin_[2 * a] * block.spacing;
    }
}

void GhostFrame::copy_in(std::span<const double> block_field, std::span<double> frame_field) const {
    CAPSIM_VERIFY(static_cast<std::int64_t>(block_field.size()) == 3 * block_.cells() &&
                      static_cast<std::int64_t>(frame_field.size()) == 3 * cells(),
                  "ghost frame copy got fields of " << block_field.size() << " and " << frame_field.size()
                                                    << " values");
    std::fill(frame_field.begin(), frame_field.end(), 0.0);
    const std::array<int, 3> n = block_.extent;
    for (int c = 0; c < 3; ++c) {
        for (int k = 0; k < n[2]; ++k) {
            for (int j = 0; j < n[1]; ++j) {
                const double* from = block_field.data() + c * block_.cells() + block_.cell_index(0, j, k);
                std::copy_n(from, n[0], frame_field.data() + c * cells() + frame_cell(0, j, k));
            }
        }
    }
}

void GhostFrame::copy_out(std::span<const double> frame_field, std::span<double> block_field) const {
    CAPSIM_VERIFY(static_cast<std::int64_t>(block_field.size()) == 3 * block_.cells() &&
                      static_cast<std::int64_t>(frame_field.size()) == 3 * cells(),
                  "ghost frame copy got fields of " << frame_field.size() << " and " << block_field.size()
                                                    << " values");
    const std::array<int, 3> n = block_.extent;
    for (int c = 0; c < 3; ++c) {
        for (int k = 0; k < n[2]; ++k) {
            for (int j = 0; j < n[1]; ++j) {
                const double* from = frame_field.data() + c * cells() + frame_cell(0, j, k);
                std::copy_n(from, n[0], block_field.data() + c * block_.cells() + block_.cell_index(0, j, k));
            }
        }
    }
}

void GhostFrame::fill(const FaceFills& fills, std::span<double> frame_field) const {
    for (int f = 0; f < 6; ++f) {
        if (margin_[f] > 0) {
            fills[f]->fill_cells(*this, static_cast<FaceSide>(f), frame_field);
        }
    }
}

void GhostFrame::sum(const FaceFills& fills, std::span<double> frame_field) const {
    for (int f = 5; f >= 0; --f) {
        if (margin_[f] > 0) {
            fills[f]->sum_cells(*this, static_cast<FaceSide>(f), frame_field);
        }
    }
}

} // namespace capsim::fluid
