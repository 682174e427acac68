// The lists of nodes a collide-stream step copies populations out of (PopulationCapture, the two-level
// interface's planes and covered layer) or stores given populations into (PopulationOverlay, its ghost
// layer): both exact to the bit, at walls, periodic faces, chunk boundaries and row ends.

#include "capsim/core/error.hpp"
#include "capsim/fluid/lattice.hpp"
#include "capsim/fluid/lattice_boltzmann.hpp"
#include "capsim/fluid/refinement.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

using namespace capsim::fluid;
using d3q19::Q;

TEST_CASE("A step's captured populations are the pull of the set it read, to the bit") {
    // The interface takes its plane and restriction states from what the steps capture (PopulationCapture)
    // instead of pulling them again: the two must agree exactly, at walls, periodic faces, corners and
    // inside, in both storages, with the rows split between threads.
    // Rows of 150 nodes span three of the kernel's 64-node chunks, so that nodes at and next to the chunk
    // boundaries (63, 64, 127, 128) are captured from chunks that do not start the row.
    for (const auto precision :
         {PopulationPrecision::double_precision, PopulationPrecision::single_precision}) {
        Block block({{150, 7, 9}, {0.0, 0.0, 0.0}, 1.0}, shear_faces({-0.02, 0.01, 0}, {0.03, 0, 0.0}), 0.8,
                    2, precision);
        std::mt19937 rng(11);
        std::uniform_real_distribution<double> noise(-0.01, 0.01);
        const PopulationsOut f = block.populations();
        const auto& g = block.geometry();
        for (int k = 0; k < g.extent[2]; ++k) {
            for (int j = 0; j < g.extent[1]; ++j) {
                for (int i = 0; i < g.extent[0]; ++i) {
                    for (int q = 0; q < Q; ++q) {
                        f.set(q, block.population_index(i, j, k), d3q19::w[q] * (1.0 + noise(rng)));
                    }
                }
            }
        }
        const std::vector<std::array<int, 3>> nodes = {
            {0, 0, 0},  {149, 6, 8}, {5, 3, 4},   {0, 3, 8},   {149, 0, 0}, {6, 6, 0},  {5, 3, 4},
            {63, 2, 5}, {64, 2, 5},  {127, 4, 1}, {128, 4, 1}, {65, 0, 8},  {100, 6, 3}};
        PopulationCapture capture(g, nodes);
        collide_stream(block, false, nullptr, &capture);
        const PopulationsIn read = block.previous_populations();
        for (std::size_t n = 0; n < nodes.size(); ++n) {
            double pulled[Q];
            pull_node(block, read, nodes[n][0], nodes[n][1], nodes[n][2], pulled);
            for (int q = 0; q < Q; ++q) {
                INFO("node " << n << " population " << q);
                CHECK(capture.populations(n)[q] == pulled[q]);
            }
        }
    }
    Block other({{4, 4, 4}, {0.0, 0.0, 0.0}, 1.0}, periodic_faces(), 1.0, 1);
    // Same rows (ny nz), another row length: still another block.
    PopulationCapture wrong({{5, 4, 4}, {0.0, 0.0, 0.0}, 1.0}, std::vector<std::array<int, 3>>{{1, 1, 1}});
    CHECK_THROWS_WITH(collide_stream(other, false, nullptr, &wrong),
                      Catch::Contains("the population capture was built for another block"));
    CHECK_THROWS_WITH(PopulationCapture(other.geometry(), std::vector<std::array<int, 3>>{{4, 0, 0}}),
                      Catch::Contains("captured node (4, 0, 0) lies outside the block"));
}

TEST_CASE("A step stores an overlay's values in place of its own, and changes nothing else") {
    // The fine step writes the ghost layer the interface built before it (PopulationOverlay): at the
    // overlay's nodes its populations of the node's group are the overlay's values, every other value is
    // the plain step's to the bit. Nodes at x faces, inside a row, at chunk boundaries (63, 64) and at the
    // end of a row of three chunks, in both storages, with the rows split between threads.
    for (const auto precision :
         {PopulationPrecision::double_precision, PopulationPrecision::single_precision}) {
        const BlockGeometry g{{150, 6, 5}, {0.0, 0.0, 0.0}, 1.0};
        Block plain(g, periodic_faces(), 0.9, 2, precision);
        Block overlaid(g, periodic_faces(), 0.9, 2, precision);
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> noise(-0.01, 0.01);
        for (int k = 0; k < g.extent[2]; ++k) {
            for (int j = 0; j < g.extent[1]; ++j) {
                for (int i = 0; i < g.extent[0]; ++i) {
                    for (int q = 0; q < Q; ++q) {
                        const double v = d3q19::w[q] * (1.0 + noise(rng));
                        plain.populations().set(q, plain.population_index(i, j, k), v);
                        overlaid.populations().set(q, overlaid.population_index(i, j, k), v);
                    }
                }
            }
        }
        const std::vector<std::array<int, 3>> nodes = {{0, 0, 0},  {149, 0, 0}, {0, 5, 4},  {63, 2, 3},
                                                       {64, 2, 3}, {149, 3, 1}, {70, 1, 2}, {1, 0, 0}};
        const std::vector<std::uint8_t> group = {0, 1, 0, 1, 0, 1, 1, 0};
        const std::vector<PopulationOverlay::Group> groups = {{1, 7, 8, 11, 13}, {2, 9, 10, 12, 14}};
        PopulationOverlay overlay(g, nodes, group, groups, 2);
        for (std::size_t n = 0; n < nodes.size(); ++n) {
            for (int m = 0; m < PopulationOverlay::width; ++m) {
                overlay.values(1, n)[m] = 0.01 * static_cast<double>(n + 1) + 0.001 * m; // exact in float too
                overlay.values(0, n)[m] = -1.0;                                          // not the set used
            }
        }
        collide_stream(plain, false);
        collide_stream(overlaid, false, nullptr, nullptr, &overlay, 1);
        const PopulationsIn a = std::as_const(plain).populations();
        const PopulationsIn b = std::as_const(overlaid).populations();
        std::size_t replaced = 0;
        for (int k = 0; k < g.extent[2]; ++k) {
            for (int j = 0; j < g.extent[1]; ++j) {
                for (int i = 0; i < g.extent[0]; ++i) {
                    const std::int64_t p = plain.population_index(i, j, k);
                    for (int q = 0; q < Q; ++q) {
                        double expected = a.get(q, p);
                        for (std::size_t n = 0; n < nodes.size(); ++n) {
                            const auto& qs = groups[group[n]];
                            const auto at = std::find(qs.begin(), qs.end(), q);
                            if (nodes[n] == std::array<int, 3>{i, j, k} && at != qs.end()) {
                                const double value = overlay.values(1, n)[at - qs.begin()];
                                expected =
                                    precision == PopulationPrecision::single_precision
                                        ? static_cast<double>(static_cast<float>(value - d3q19::w[q])) +
                                              d3q19::w[q]
                                        : value;
                                ++replaced;
                            }
                        }
                        INFO("node (" << i << ", " << j << ", " << k << ") population " << q);
                        REQUIRE(b.get(q, p) == expected);
                    }
                }
            }
        }
        CHECK(replaced == nodes.size() * PopulationOverlay::width);
    }
    const BlockGeometry small{{4, 4, 4}, {0.0, 0.0, 0.0}, 1.0};
    const std::vector<PopulationOverlay::Group> one = {{1, 7, 8, 11, 13}};
    CHECK_THROWS_WITH(PopulationOverlay(small, std::vector<std::array<int, 3>>{{1, 1, 1}, {1, 1, 1}},
                                        std::vector<std::uint8_t>{0, 0}, one, 1),
                      Catch::Contains("overlay node 1 is listed twice"));
    CHECK_THROWS_WITH(PopulationOverlay(small, std::vector<std::array<int, 3>>{{1, 1, 1}},
                                        std::vector<std::uint8_t>{1}, one, 1),
                      Catch::Contains("overlay node 0 names group 1 of 1"));
}
