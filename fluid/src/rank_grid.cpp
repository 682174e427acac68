// The split of one block over ranks (rank_grid.hpp).

#include "capsim/fluid/rank_grid.hpp"

#include "capsim/core/error.hpp"
#include "capsim/fluid/lattice.hpp"

#include <algorithm>
#include <limits>
#include <sstream>

namespace capsim::fluid {

std::string describe(const RankGrid& grid) {
    std::ostringstream out;
    out << grid.ranks[0] << " x " << grid.ranks[1] << " x " << grid.ranks[2];
    return out.str();
}

namespace {

std::string describe_box(const std::array<int, 3>& extent) {
    std::ostringstream out;
    out << extent[0] << " x " << extent[1] << " x " << extent[2];
    return out.str();
}

/// The halo cells of the largest rank of `grid`: two layers of whole rows per split axis.
std::int64_t largest_halo(const RankGrid& grid, const std::array<int, 3>& extent) {
    const std::int64_t y = (extent[1] + grid.ranks[1] - 1) / grid.ranks[1];
    const std::int64_t z = (extent[2] + grid.ranks[2] - 1) / grid.ranks[2];
    return extent[0] * ((grid.ranks[1] > 1 ? 2 * z : 0) + (grid.ranks[2] > 1 ? 2 * y : 0));
}

} // namespace

void validate_rank_grid(const RankGrid& grid, int ranks, const std::array<int, 3>& extent) {
    CAPSIM_VERIFY(grid.ranks[0] >= 1 && grid.ranks[1] >= 1 && grid.ranks[2] >= 1,
                  "fluid rank grid " << describe(grid) << " must have at least 1 rank along every axis");
    CAPSIM_VERIFY(grid.size() == ranks, "fluid rank grid " << describe(grid) << " holds " << grid.size()
                                                           << " ranks, but the fluid runs on " << ranks);
    CAPSIM_VERIFY(grid.ranks[0] == 1, "fluid rank grid " << describe(grid)
                                                         << " splits x; only y and z may be split (the "
                                                            "kernel works in whole rows along x): use 1 x "
                                                         << grid.ranks[1] * grid.ranks[0] << " x "
                                                         << grid.ranks[2] << " or another split of y and z");
    const char* names = "xyz";
    for (int a = 1; a < 3; ++a) {
        CAPSIM_VERIFY(grid.ranks[a] == 1 || extent[a] >= min_rank_extent * grid.ranks[a],
                      "fluid rank grid " << describe(grid) << " gives the ranks fewer than "
                                         << min_rank_extent << " nodes along " << names[a] << " of the "
                                         << describe_box(extent) << " lattice; the immersed boundary needs "
                                         << min_rank_extent << " per rank: at most "
                                         << extent[a] / min_rank_extent << " ranks along " << names[a]);
    }
}

RankGrid choose_rank_grid(int ranks, const std::array<int, 3>& extent) {
    CAPSIM_VERIFY(ranks >= 1, "the fluid needs at least 1 rank, got " << ranks);
    RankGrid best;
    std::int64_t best_halo = std::numeric_limits<std::int64_t>::max();
    for (int pz = 1; pz <= ranks; ++pz) {
        if (ranks % pz != 0) {
            continue;
        }
        const RankGrid grid{{1, ranks / pz, pz}};
        if (extent[1] < min_rank_extent * grid.ranks[1] && grid.ranks[1] > 1) {
            continue;
        }
        if (extent[2] < min_rank_extent * grid.ranks[2] && grid.ranks[2] > 1) {
            continue;
        }
        const std::int64_t halo = largest_halo(grid, extent);
        if (halo < best_halo) { // pz grows: a tie keeps fewer ranks along z
            best = grid;
            best_halo = halo;
        }
    }
    CAPSIM_VERIFY(best_halo != std::numeric_limits<std::int64_t>::max(),
                  "the " << describe_box(extent) << " lattice cannot be split over " << ranks
                         << " ranks: each needs at least " << min_rank_extent
                         << " nodes along a split axis (y and z)");
    return best;
}

std::array<int, 2> part_range(int n, int parts, int part) {
    const int base = n / parts;
    const int extra = n % parts;
    const int begin = part * base + (part < extra ? part : extra);
    return {begin, begin + base + (part < extra ? 1 : 0)};
}

RankBox::RankBox(const std::array<int, 3>& extent, const BlockFaces& faces, const RankGrid& grid, int rank)
    : rank_(rank)
    , grid_(grid)
    , extent_(extent)
    , lattice_faces_(faces) {
    validate_rank_grid(grid, grid.size(), extent);
    CAPSIM_VERIFY(rank >= 0 && rank < grid.size(),
                  "rank " << rank << " is not one of the " << grid.size() << " of the fluid");
    const auto& p = grid.ranks;
    coordinates_ = {rank % p[0], (rank / p[0]) % p[1], rank / (p[0] * p[1])};
    const auto rank_at = [&p](std::array<int, 3> c) { return c[0] + p[0] * (c[1] + p[1] * c[2]); };
    faces_ = faces;
    for (int a = 0; a < 3; ++a) {
        const auto [begin, end] = part_range(extent[a], p[a], coordinates_[a]);
        lower_[a] = begin;
        upper_[a] = end;
        first_[a] = begin;
        geometry_.extent[a] = end - begin;
        for (int side = 0; side < 2; ++side) {
            const int face = 2 * a + side;
            neighbours_[face] = -1;
            if (p[a] == 1) {
                continue; // kept whole: the lattice's own face (the kernel's wrap, or a wall)
            }
            std::array<int, 3> c = coordinates_;
            c[a] += side == 0 ? -1 : 1;
            const bool beyond = c[a] < 0 || c[a] >= p[a];
            if (beyond && faces[face].kind != FaceKind::periodic) {
                continue; // a wall of the lattice
            }
            c[a] = (c[a] + p[a]) % p[a];
            neighbours_[face] = rank_at(c);
            faces_[face].kind = FaceKind::interface;
            faces_[face].wall_velocity = {0.0, 0.0, 0.0};
            geometry_.extent[a] += 1;
            if (side == 0) {
                first_[a] -= 1;
            }
        }
        geometry_.origin[a] = first_[a];
    }
    geometry_.spacing = 1.0;
    validate_block(geometry_, faces_);
}

double ranks_peak_bytes(const std::array<int, 3>& extent, PopulationPrecision precision,
                        const RankGrid& grid) {
    const BlockFaces faces = shear_faces({0.0, 0.0, 0.0}, {0.0, 0.0, 0.0});
    double bytes = 0.0;
    double largest_share = 0.0;
    const double value = precision == PopulationPrecision::single_precision ? 4.0 : 8.0;
    for (int r = 0; r < grid.size(); ++r) {
        const RankBox box(extent, faces, grid, r);
        bytes += static_cast<double>(block_storage(box.geometry(), precision).allocated_bytes);
        double frame = 3.0 * 8.0 * extent[0]; // the velocity frame: 3 doubles a cell, 2 more layers a face
        for (int a = 1; a < 3; ++a) {
            frame *= box.split(a) ? box.owned(a) + 4 : extent[a];
        }
        bytes += frame;
        const double cells = static_cast<double>(extent[0]) * box.owned(1) * box.owned(2);
        largest_share = std::max(largest_share, cells * (2.0 * d3q19::Q * value + 6.0 * 8.0));
    }
    const BlockGeometry whole{extent, {0.0, 0.0, 0.0}, 1.0};
    return bytes + static_cast<double>(block_storage(whole, precision).allocated_bytes) + 2.0 * largest_share;
}

int part_of(int n, int parts, int g) {
    const int base = n / parts;
    const int extra = n % parts;
    const int long_cells = extra * (base + 1);
    return g < long_cells ? g / (base + 1) : extra + (g - long_cells) / base;
}

int RankBox::owner_of(int y, int z) const {
    const auto& p = grid_.ranks;
    const int cy = part_of(extent_[1], p[1], y);
    const int cz = part_of(extent_[2], p[2], z);
    return cy + p[1] * cz; // x is never split (validate_rank_grid): every rank's cx is 0
}

std::vector<std::uint8_t> RankBox::owned_rows() const {
    const int ny = geometry_.extent[1];
    const int nz = geometry_.extent[2];
    std::vector<std::uint8_t> rows(static_cast<std::size_t>(ny) * nz, 0);
    for (int k = lower_[2] - first_[2]; k < upper_[2] - first_[2]; ++k) {
        for (int j = lower_[1] - first_[1]; j < upper_[1] - first_[1]; ++j) {
            rows[static_cast<std::size_t>(j + ny * k)] = 1;
        }
    }
    return rows;
}

} // namespace capsim::fluid
