// The lists of nodes a collide-stream step copies pulled populations out of (PopulationCapture) or stores
// given populations into (PopulationOverlay) (lattice_boltzmann.hpp): sorted into the kernel's order (row by
// row, x within a row) so that the kernel finds a chunk's nodes by a look at its row.

#include "capsim/core/error.hpp"
#include "capsim/fluid/lattice.hpp"
#include "capsim/fluid/lattice_boltzmann.hpp"

#include <algorithm>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace capsim::fluid {

using d3q19::Q;

namespace {

/// Node (i, j, k)'s place in the kernel's order, (j + ny k) nx + i; refuses, as `what`, a node outside the
/// block.
std::int64_t kernel_key(const BlockGeometry& g, const std::array<int, 3>& node, const char* what) {
    for (int a = 0; a < 3; ++a) {
        CAPSIM_VERIFY(node[a] >= 0 && node[a] < g.extent[a], what << " (" << node[0] << ", " << node[1]
                                                                  << ", " << node[2]
                                                                  << ") lies outside the block");
    }
    return (node[1] + static_cast<std::int64_t>(g.extent[1]) * node[2]) * g.extent[0] + node[0];
}

/// The kernel's view of distinct nodes given by their keys in ascending order: the offset of each row's
/// first node (ny nz + 1 values) and every node's x.
void index_rows(const BlockGeometry& g, std::span<const std::int64_t> sorted,
                std::vector<std::int32_t>& row_start, std::vector<std::int32_t>& x) {
    const std::int64_t rows = static_cast<std::int64_t>(g.extent[1]) * g.extent[2];
    row_start.assign(static_cast<std::size_t>(rows) + 1, 0);
    x.resize(sorted.size());
    for (std::size_t n = 0; n < sorted.size(); ++n) {
        x[n] = static_cast<std::int32_t>(sorted[n] % g.extent[0]);
        ++row_start[static_cast<std::size_t>(sorted[n] / g.extent[0]) + 1];
    }
    for (std::int64_t r = 0; r < rows; ++r) {
        row_start[static_cast<std::size_t>(r) + 1] += row_start[static_cast<std::size_t>(r)];
    }
}

} // namespace

PopulationCapture::PopulationCapture(const BlockGeometry& g, std::span<const std::array<int, 3>> nodes)
    : extent_(g.extent) {
    std::vector<std::int64_t> keys; // of the listed nodes
    keys.reserve(nodes.size());
    for (const auto& node : nodes) {
        keys.push_back(kernel_key(g, node, "captured node"));
    }
    std::vector<std::int64_t> distinct = keys;
    std::sort(distinct.begin(), distinct.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    index_rows(g, distinct, row_start_, x_);
    slot_.resize(keys.size());
    for (std::size_t n = 0; n < keys.size(); ++n) {
        slot_[n] = static_cast<std::size_t>(std::lower_bound(distinct.begin(), distinct.end(), keys[n]) -
                                            distinct.begin());
    }
    values_.assign(distinct.size() * Q, 0.0);
}

PopulationOverlay::PopulationOverlay(const BlockGeometry& g, std::span<const std::array<int, 3>> nodes,
                                     std::span<const std::uint8_t> group, std::span<const Group> groups,
                                     int sets)
    : extent_(g.extent) {
    CAPSIM_VERIFY(group.size() == nodes.size() && sets >= 1,
                  "an overlay needs one group per node (" << nodes.size() << " nodes, " << group.size()
                                                          << " groups) and at least one set of values");
    std::vector<std::pair<std::int64_t, std::size_t>> keys; // each node's key, and its number in the list
    keys.reserve(nodes.size());
    for (std::size_t n = 0; n < nodes.size(); ++n) {
        CAPSIM_VERIFY(group[n] < groups.size(),
                      "overlay node " << n << " names group " << int{group[n]} << " of " << groups.size());
        keys.emplace_back(kernel_key(g, nodes[n], "overlay node"), n);
    }
    std::sort(keys.begin(), keys.end());
    std::vector<std::int64_t> sorted(keys.size());
    group_.resize(keys.size());
    slot_.resize(keys.size());
    for (std::size_t s = 0; s < keys.size(); ++s) {
        CAPSIM_VERIFY(s == 0 || keys[s].first != keys[s - 1].first,
                      "overlay node " << keys[s].second << " is listed twice");
        sorted[s] = keys[s].first;
        group_[s] = group[keys[s].second];
        slot_[keys[s].second] = s;
    }
    index_rows(g, sorted, row_start_, x_);
    for (const Group& populations : groups) {
        for (const std::int8_t q : populations) {
            CAPSIM_VERIFY(q >= 0 && q < Q, "overlay population " << int{q} << " is not one of the " << Q);
            populations_.push_back(q);
        }
    }
    values_.assign(static_cast<std::size_t>(sets), std::vector<double>(keys.size() * width, 0.0));
}

} // namespace capsim::fluid
