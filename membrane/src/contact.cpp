// Contact forces between capsules and with the walls: the law, its cell lists and the kernel
// (docs/contact.md).

#include "capsim/membrane/contact.hpp"

#include "capsim/core/error.hpp"

#include <algorithm>
#include <cmath>

namespace capsim::membrane {
namespace {

/// Bins are at least r_c (1 + margin) wide, so that two nodes closer than r_c can never be binned two
/// bins apart by the round-off of (x - origin) / size (a few 1e-16 relative).
constexpr double bin_margin = 1e-9;

/// One axis of the bins: `count` bins of `size` from `origin`, or wrapped by `period` when it is > 0.
struct BinAxis {
    double origin = 0.0;
    double size = 1.0;
    double period = 0.0;
    std::int64_t count = 1;

    std::int64_t bin_of(double x) const {
        double u = x - origin;
        if (period > 0.0) {
            u -= period * std::floor(u / period);
        }
        const auto b = static_cast<std::int64_t>(std::floor(u / size));
        return std::clamp<std::int64_t>(b, 0, count - 1);
    }

    /// The bins along this axis within one bin of b, each once (a periodic axis of one or two bins would
    /// otherwise list a bin twice), into `out`; returns how many.
    int neighbours(std::int64_t b, std::array<std::int64_t, 3>& out) const {
        int n = 0;
        for (std::int64_t offset = -1; offset <= 1; ++offset) {
            std::int64_t c = b + offset;
            if (period > 0.0) {
                c = (c + count) % count;
            } else if (c < 0 || c >= count) {
                continue;
            }
            if (std::find(out.begin(), out.begin() + n, c) == out.begin() + n) {
                out[n++] = c;
            }
        }
        return n;
    }
};

/// Cell lists: the nodes sorted by bin (counting sort, so ascending node index within a bin).
struct CellLists {
    std::array<BinAxis, 3> axes;
    std::vector<std::int64_t> node_bin; ///< bin of each node, (bx * ny + by) * nz + bz
    std::vector<std::int64_t> start;    ///< bins + 1 offsets into members
    std::vector<std::int32_t> members;  ///< node indices, bin after bin
};

void verify_parameters(const ContactParameters& p) {
    CAPSIM_VERIFY(std::isfinite(p.cutoff) && p.cutoff > 0.0, "contact cut-off " << p.cutoff << " is not > 0");
    CAPSIM_VERIFY(std::isfinite(p.strength) && p.strength >= 0.0,
                  "contact strength " << p.strength << " is not >= 0");
    for (const double period : {p.period_x, p.period_y}) {
        CAPSIM_VERIFY(std::isfinite(period) && (period == 0.0 || period >= 2.0 * p.cutoff),
                      "contact periodic length "
                          << period << " is neither 0 (not periodic) nor >= 2 x cut-off " << 2.0 * p.cutoff
                          << " (one image within reach)");
    }
    if (p.walls) {
        CAPSIM_VERIFY(std::isfinite(p.z_lower) && std::isfinite(p.z_upper) && p.z_lower < p.z_upper,
                      "contact walls z_lower = " << p.z_lower << ", z_upper = " << p.z_upper
                                                 << " are not finite with z_lower < z_upper");
    }
}

void verify_inputs(std::span<const double> x, std::span<const std::int32_t> ids, const ContactParameters& p,
                   std::span<double> forces) {
    verify_parameters(p);
    CAPSIM_VERIFY(x.size() % 3 == 0, "contact positions have " << x.size() << " values, not 3 per node");
    const std::size_t n = x.size() / 3;
    CAPSIM_VERIFY(n <= static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()),
                  "contact has " << n << " nodes, more than int32 indices hold");
    CAPSIM_VERIFY(ids.size() == n, "contact has " << ids.size() << " capsule ids for " << n << " nodes");
    CAPSIM_VERIFY(forces.size() == x.size(),
                  "contact forces have " << forces.size() << " values for " << x.size() << " coordinates");
    for (std::size_t i = 0; i < n; ++i) {
        const double z = x[3 * i + 2];
        CAPSIM_VERIFY(std::isfinite(x[3 * i]) && std::isfinite(x[3 * i + 1]) && std::isfinite(z),
                      "contact node " << i << " (capsule " << ids[i] << ") has a non-finite position");
        CAPSIM_VERIFY(!p.walls || (z > p.z_lower && z < p.z_upper),
                      "contact node " << i << " (capsule " << ids[i] << ") at z = " << z
                                      << " lies on or beyond a wall (z_lower = " << p.z_lower
                                      << ", z_upper = " << p.z_upper << ")");
    }
}

/// Bins no smaller than r_c (1 + margin), over the period on a periodic axis and over the nodes' extent
/// on the others; widened together until there are at most 8N + 27 of them, which bounds the memory and
/// the cost of clearing them by the number of nodes even when capsules are far apart.
std::array<BinAxis, 3> bin_axes(std::span<const double> x, const ContactParameters& p) {
    const std::size_t n = x.size() / 3;
    std::array<BinAxis, 3> axes;
    std::array<double, 3> extent{};
    for (int d = 0; d < 3; ++d) {
        axes[d].period = d == 0 ? p.period_x : (d == 1 ? p.period_y : 0.0);
        if (axes[d].period > 0.0 || n == 0) {
            extent[d] = axes[d].period;
            continue;
        }
        double lo = x[d], hi = x[d];
        for (std::size_t i = 0; i < n; ++i) {
            lo = std::min(lo, x[3 * i + d]);
            hi = std::max(hi, x[3 * i + d]);
        }
        axes[d].origin = lo;
        extent[d] = hi - lo;
    }
    const double limit = 8.0 * static_cast<double>(n) + 27.0;
    double width = p.cutoff * (1.0 + bin_margin);
    for (;;) {
        double bins = 1.0;
        for (int d = 0; d < 3; ++d) {
            bins *= std::max(1.0, std::floor(extent[d] / width));
        }
        if (bins <= limit) {
            break;
        }
        width *= 1.25;
    }
    for (int d = 0; d < 3; ++d) {
        axes[d].count = static_cast<std::int64_t>(std::max(1.0, std::floor(extent[d] / width)));
        // A period is split evenly; an extent narrower than one bin keeps the bin `width` wide.
        axes[d].size = std::max(extent[d] / static_cast<double>(axes[d].count), width);
        if (axes[d].period > 0.0) {
            axes[d].size = axes[d].period / static_cast<double>(axes[d].count);
        }
    }
    return axes;
}

CellLists build_cell_lists(std::span<const double> x, const ContactParameters& p) {
    const std::size_t n = x.size() / 3;
    CellLists cells;
    cells.axes = bin_axes(x, p);
    const auto& a = cells.axes;
    const std::int64_t bins = a[0].count * a[1].count * a[2].count;
    cells.node_bin.resize(n);
    cells.start.assign(static_cast<std::size_t>(bins) + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
        const std::int64_t b = (a[0].bin_of(x[3 * i]) * a[1].count + a[1].bin_of(x[3 * i + 1])) * a[2].count +
                               a[2].bin_of(x[3 * i + 2]);
        cells.node_bin[i] = b;
        ++cells.start[static_cast<std::size_t>(b) + 1];
    }
    for (std::int64_t b = 0; b < bins; ++b) {
        cells.start[b + 1] += cells.start[b];
    }
    cells.members.resize(n);
    std::vector<std::int64_t> next(cells.start.begin(), cells.start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
        cells.members[next[cells.node_bin[i]]++] = static_cast<std::int32_t>(i);
    }
    return cells;
}

/// The up to 27 bins around bin b, each once.
int neighbour_bins(const CellLists& cells, std::int64_t b, std::array<std::int64_t, 27>& out) {
    const auto& a = cells.axes;
    const std::int64_t bz = b % a[2].count;
    const std::int64_t by = (b / a[2].count) % a[1].count;
    const std::int64_t bx = b / (a[2].count * a[1].count);
    std::array<std::int64_t, 3> nx{}, ny{}, nz{};
    const int cx = a[0].neighbours(bx, nx), cy = a[1].neighbours(by, ny), cz = a[2].neighbours(bz, nz);
    int n = 0;
    for (int i = 0; i < cx; ++i) {
        for (int j = 0; j < cy; ++j) {
            for (int k = 0; k < cz; ++k) {
                out[n++] = (nx[i] * a[1].count + ny[j]) * a[2].count + nz[k];
            }
        }
    }
    return n;
}

std::array<double, 3> node(std::span<const double> x, std::size_t i) {
    return {x[3 * i], x[3 * i + 1], x[3 * i + 2]};
}

} // namespace

double minimum_image(double d, double period) {
    return period > 0.0 ? d - period * std::round(d / period) : d;
}

double contact_energy(double distance, double cutoff, double strength) {
    if (!(distance < cutoff)) {
        return 0.0;
    }
    const double gap = cutoff - distance;
    return strength * gap * gap / distance;
}

double contact_force(double distance, double cutoff, double strength) {
    if (!(distance < cutoff)) {
        return 0.0;
    }
    // eps (r_c - r)(r_c + r) / r^2: no cancellation near the cut-off, where the force tends to 0.
    return strength * (cutoff - distance) * (cutoff + distance) / (distance * distance);
}

// Not inlined: the kernel and any O(N^2) reference then add the very same rounded force vector, where an
// inlined copy could let the compiler fuse that addition with the product inside (an FMA), which would
// change the last bit between the two.
[[gnu::noinline]] ContactInteraction contact_pair(const std::array<double, 3>& xi,
                                                  const std::array<double, 3>& xj,
                                                  const ContactParameters& parameters) {
    const std::array<double, 3> d{minimum_image(xi[0] - xj[0], parameters.period_x),
                                  minimum_image(xi[1] - xj[1], parameters.period_y), xi[2] - xj[2]};
    ContactInteraction result;
    result.distance = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (result.distance < parameters.cutoff && result.distance > 0.0) {
        const double scale =
            contact_force(result.distance, parameters.cutoff, parameters.strength) / result.distance;
        for (int k = 0; k < 3; ++k) {
            result.force[k] = scale * d[k];
        }
        result.energy = contact_energy(result.distance, parameters.cutoff, parameters.strength);
    }
    return result;
}

[[gnu::noinline]] ContactInteraction contact_walls(double z, const ContactParameters& parameters,
                                                   int& contacts) {
    ContactInteraction result;
    contacts = 0;
    result.distance = std::numeric_limits<double>::infinity();
    if (!parameters.walls) {
        return result;
    }
    const double below = z - parameters.z_lower, above = parameters.z_upper - z;
    CAPSIM_VERIFY(below > 0.0 && above > 0.0,
                  "contact wall: z = " << z << " lies on or beyond a wall (z_lower = " << parameters.z_lower
                                       << ", z_upper = " << parameters.z_upper << ")");
    const double c = parameters.cutoff, e = parameters.strength;
    contacts = (below < c ? 1 : 0) + (above < c ? 1 : 0);
    result.distance = std::min(below, above);
    result.force[2] = contact_force(below, c, e) - contact_force(above, c, e);
    result.energy = contact_energy(below, c, e) + contact_energy(above, c, e);
    return result;
}

ContactStats add_contact_forces(std::span<const double> positions, std::span<const std::int32_t> capsule_ids,
                                const ContactParameters& parameters, std::span<double> forces) {
    verify_inputs(positions, capsule_ids, parameters, forces);
    const CellLists cells = build_cell_lists(positions, parameters);
    const double c = parameters.cutoff, e = parameters.strength;
    // The prefilter lets through what might be within r_c; contact_pair decides exactly.
    const double reach2 = c * c * (1.0 + 1e-12);
    ContactStats stats;
    std::vector<std::int32_t> partners;
    std::array<std::int64_t, 27> bins{};
    const std::size_t n = positions.size() / 3;
    for (std::size_t i = 0; i < n; ++i) {
        const std::array<double, 3> xi = node(positions, i);
        partners.clear();
        const int nb = neighbour_bins(cells, cells.node_bin[i], bins);
        for (int b = 0; b < nb; ++b) {
            for (std::int64_t m = cells.start[bins[b]]; m < cells.start[bins[b] + 1]; ++m) {
                const std::int32_t j = cells.members[m];
                if (static_cast<std::size_t>(j) == i) {
                    continue;
                }
                ++stats.candidate_pairs;
                if (capsule_ids[j] == capsule_ids[i]) {
                    continue;
                }
                const double dx = minimum_image(xi[0] - positions[3 * j], parameters.period_x);
                const double dy = minimum_image(xi[1] - positions[3 * j + 1], parameters.period_y);
                const double dz = xi[2] - positions[3 * j + 2];
                if (dx * dx + dy * dy + dz * dz < reach2) {
                    partners.push_back(j);
                }
            }
        }
        // Ascending partner index: the order of the O(N^2) loop, whatever the bins.
        std::sort(partners.begin(), partners.end());
        std::array<double, 3> sum{};
        for (const std::int32_t j : partners) {
            const ContactInteraction pair = contact_pair(xi, node(positions, j), parameters);
            if (!(pair.distance < c)) {
                continue;
            }
            CAPSIM_VERIFY(pair.distance > 0.0,
                          "contact nodes " << i << " (capsule " << capsule_ids[i] << ") and " << j
                                           << " (capsule " << capsule_ids[j] << ") are at the same place");
            for (int k = 0; k < 3; ++k) {
                sum[k] += pair.force[k];
            }
            if (i < static_cast<std::size_t>(j)) {
                ++stats.pairs;
                stats.energy += pair.energy;
                stats.min_distance = std::min(stats.min_distance, pair.distance);
                stats.max_force = std::max(stats.max_force, contact_force(pair.distance, c, e));
            }
        }
        if (parameters.walls) {
            int contacts = 0;
            const ContactInteraction wall = contact_walls(xi[2], parameters, contacts);
            sum[2] += wall.force[2];
            stats.wall_contacts += contacts;
            stats.energy += wall.energy;
            stats.max_force = std::max({stats.max_force, contact_force(xi[2] - parameters.z_lower, c, e),
                                        contact_force(parameters.z_upper - xi[2], c, e)});
        }
        for (int k = 0; k < 3; ++k) {
            forces[3 * i + k] += sum[k];
        }
    }
    return stats;
}

} // namespace capsim::membrane
