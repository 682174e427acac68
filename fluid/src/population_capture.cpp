// The lists of nodes a collide-stream step copies pulled populations out of (PopulationCapture) or stores
// given populations into (PopulationOverlay) (lattice_boltzmann.hpp): sorted into the kernel's order (row by
// row, x within a row) so that the kernel finds a chunk's nodes by a look at its row.

#include "capsim/core/error.hpp"
#include "capsim/fluid/lattice.hpp"
#include "capsim/fluid/lattice_boltzmann.hpp"

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace capsim::fluid {

using d3q19::Q;

PopulationCapture::PopulationCapture(const BlockGeometry& g, std::span<const std::array<int, 3>> nodes)
    : extent_(g.extent) {
    const std::int64_t rows = static_cast<std::int64_t>(g.extent[1]) * g.extent[2];
    std::vector<std::int64_t> keys; // (row, x) of the distinct nodes, in the kernel's order
    keys.reserve(nodes.size());
    for (const auto& node : nodes) {
        for (int a = 0; a < 3; ++a) {
            CAPSIM_VERIFY(node[a] >= 0 && node[a] < g.extent[a],
                          "captured node (" << node[0] << ", " << node[1] << ", " << node[2]
                                            << ") lies outside the block");
        }
        keys.push_back((node[1] + static_cast<std::int64_t>(g.extent[1]) * node[2]) * g.extent[0] + node[0]);
    }
    std::vector<std::int64_t> distinct = keys;
    std::sort(distinct.begin(), distinct.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    row_start_.assign(static_cast<std::size_t>(rows) + 1, 0);
    x_.resize(distinct.size());
    for (std::size_t n = 0; n < distinct.size(); ++n) {
        x_[n] = static_cast<std::int32_t>(distinct[n] % g.extent[0]);
        ++row_start_[static_cast<std::size_t>(distinct[n] / g.extent[0]) + 1];
    }
    for (std::int64_t r = 0; r < rows; ++r) {
        row_start_[static_cast<std::size_t>(r) + 1] += row_start_[static_cast<std::size_t>(r)];
    }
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
    const std::int64_t rows = static_cast<std::int64_t>(g.extent[1]) * g.extent[2];
    std::vector<std::pair<std::int64_t, std::size_t>> keys; // (row, x) key of each node, and its number
    keys.reserve(nodes.size());
    for (std::size_t n = 0; n < nodes.size(); ++n) {
        const auto& node = nodes[n];
        for (int a = 0; a < 3; ++a) {
            CAPSIM_VERIFY(node[a] >= 0 && node[a] < g.extent[a],
                          "overlay node (" << node[0] << ", " << node[1] << ", " << node[2]
                                           << ") lies outside the block");
        }
        CAPSIM_VERIFY(group[n] < groups.size(),
                      "overlay node " << n << " names group " << int{group[n]} << " of " << groups.size());
        keys.emplace_back(
            (node[1] + static_cast<std::int64_t>(g.extent[1]) * node[2]) * g.extent[0] + node[0], n);
    }
    std::sort(keys.begin(), keys.end());
    row_start_.assign(static_cast<std::size_t>(rows) + 1, 0);
    x_.resize(keys.size());
    group_.resize(keys.size());
    slot_.resize(keys.size());
    for (std::size_t s = 0; s < keys.size(); ++s) {
        CAPSIM_VERIFY(s == 0 || keys[s].first != keys[s - 1].first,
                      "overlay node " << keys[s].second << " is listed twice");
        x_[s] = static_cast<std::int32_t>(keys[s].first % g.extent[0]);
        group_[s] = group[keys[s].second];
        slot_[keys[s].second] = s;
        ++row_start_[static_cast<std::size_t>(keys[s].first / g.extent[0]) + 1];
    }
    for (std::int64_t r = 0; r < rows; ++r) {
        row_start_[static_cast<std::size_t>(r) + 1] += row_start_[static_cast<std::size_t>(r)];
    }
    for (const Group& populations : groups) {
        for (const std::int8_t q : populations) {
            CAPSIM_VERIFY(q >= 0 && q < Q, "overlay population " << int{q} << " is not one of the " << Q);
            populations_.push_back(q);
        }
    }
    values_.assign(static_cast<std::size_t>(sets), std::vector<double>(keys.size() * width, 0.0));
}

} // namespace capsim::fluid
