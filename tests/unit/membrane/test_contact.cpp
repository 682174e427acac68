// The contact kernel (docs/contact.md): its law against its energy, momentum, the cut-off, the walls, the
// periodic images, the cell lists against all N^2 pairs and their cost; the inside-surface test on meshes.

#include "capsim/core/error.hpp"
#include "capsim/membrane/contact.hpp"
#include "capsim/membrane/mesh.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

using namespace capsim::membrane;

namespace {

/// Nodes and the capsule of each.
struct Nodes {
    std::vector<double> x;
    std::vector<std::int32_t> ids;
    void add(double px, double py, double pz, std::int32_t id) {
        x.insert(x.end(), {px, py, pz});
        ids.push_back(id);
    }
    std::size_t size() const { return ids.size(); }
};

/// `n` nodes uniform in [0, lx] x [0, ly] x [z0, z1], capsule ids drawn from [0, capsules) (fixed seed).
Nodes random_nodes(std::size_t n, double lx, double ly, double z0, double z1, int capsules, unsigned seed) {
    std::mt19937 generator(seed);
    std::uniform_real_distribution<double> ux(0.0, lx), uy(0.0, ly), uz(z0, z1);
    std::uniform_int_distribution<std::int32_t> id(0, capsules - 1);
    Nodes nodes;
    for (std::size_t i = 0; i < n; ++i) {
        const double px = ux(generator), py = uy(generator), pz = uz(generator);
        nodes.add(px, py, pz, id(generator));
    }
    return nodes;
}

ContactStats forces_of(const Nodes& nodes, const ContactParameters& p, std::vector<double>& f) {
    f.assign(nodes.x.size(), 0.0);
    return add_contact_forces(nodes.x, nodes.ids, p, f);
}

double energy_of(const Nodes& nodes, const ContactParameters& p) {
    std::vector<double> f;
    return forces_of(nodes, p, f).energy;
}

/// The same sums as the kernel, over all N^2 pairs in ascending index, with no cell lists.
ContactStats brute_force(const Nodes& nodes, const ContactParameters& p, std::vector<double>& f) {
    f.assign(nodes.x.size(), 0.0);
    ContactStats stats;
    const std::size_t n = nodes.size();
    for (std::size_t i = 0; i < n; ++i) {
        const std::array<double, 3> xi{nodes.x[3 * i], nodes.x[3 * i + 1], nodes.x[3 * i + 2]};
        std::array<double, 3> sum{};
        for (std::size_t j = 0; j < n; ++j) {
            if (j == i || nodes.ids[j] == nodes.ids[i]) {
                continue;
            }
            const ContactInteraction pair =
                contact_pair(xi, {nodes.x[3 * j], nodes.x[3 * j + 1], nodes.x[3 * j + 2]}, p);
            if (!(pair.distance < p.cutoff)) {
                continue;
            }
            for (int k = 0; k < 3; ++k) {
                sum[k] += pair.force[k];
            }
            if (i < j) {
                ++stats.pairs;
                stats.energy += pair.energy;
                stats.min_distance = std::min(stats.min_distance, pair.distance);
                stats.max_force =
                    std::max(stats.max_force, contact_force(pair.distance, p.cutoff, p.strength));
            }
        }
        if (p.walls) {
            int contacts = 0;
            const ContactInteraction wall = contact_walls(xi[2], p, contacts);
            sum[2] += wall.force[2];
            stats.wall_contacts += contacts;
            stats.energy += wall.energy;
            stats.max_force =
                std::max({stats.max_force, contact_force(xi[2] - p.z_lower, p.cutoff, p.strength),
                          contact_force(p.z_upper - xi[2], p.cutoff, p.strength)});
        }
        for (int k = 0; k < 3; ++k) {
            f[3 * i + k] += sum[k];
        }
    }
    return stats;
}

/// Removes each node closer than `gap` to a node of another capsule already kept (minimum image).
Nodes thinned(const Nodes& nodes, const ContactParameters& p, double gap) {
    Nodes kept;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        const std::array<double, 3> xi{nodes.x[3 * i], nodes.x[3 * i + 1], nodes.x[3 * i + 2]};
        bool clear = true;
        for (std::size_t j = 0; j < kept.size() && clear; ++j) {
            clear =
                kept.ids[j] == nodes.ids[i] ||
                contact_pair(xi, {kept.x[3 * j], kept.x[3 * j + 1], kept.x[3 * j + 2]}, p).distance >= gap;
        }
        if (clear) {
            kept.add(xi[0], xi[1], xi[2], nodes.ids[i]);
        }
    }
    return kept;
}

ContactParameters unit_parameters() {
    ContactParameters p;
    p.cutoff = 1.0;
    p.strength = 0.5;
    return p;
}

} // namespace

TEST_CASE("the contact law: F = -dU/dr, both zero from the cut-off on, continuous there, steep below") {
    const double c = 1.5, e = 0.2;
    for (int step = 0; step < 80; ++step) {
        const double r = (0.2 + 0.01 * step) * c; // up to 0.99 r_c: the step h stays below the cut-off
        // Central differences with h = 1e-5 r_c: truncation h^2 U''' / 6 < 1e-7 e at r = 0.2 r_c, where
        // U''' = 6 e r_c^2 / r^4; round-off 1e-16 U / h < 1e-10 e. 1e-8 relative to e + F leaves margin.
        const double h = 1e-5 * c;
        const double numeric = -(contact_energy(r + h, c, e) - contact_energy(r - h, c, e)) / (2.0 * h);
        CHECK(contact_force(r, c, e) == Approx(numeric).margin(1e-8 * (e + contact_force(r, c, e))));
        CHECK(contact_force(r, c, e) > 0.0);
    }
    CHECK(contact_force(c, c, e) == 0.0);
    CHECK(contact_energy(c, c, e) == 0.0);
    CHECK(contact_force(2.0 * c, c, e) == 0.0);
    CHECK(contact_energy(2.0 * c, c, e) == 0.0);
    // Just inside: F ~ 2 e delta and U ~ e r_c delta^2 for r = r_c (1 - delta).
    const double delta = 1e-6;
    CHECK(contact_force(c * (1.0 - delta), c, e) == Approx(2.0 * e * delta).epsilon(1e-5));
    CHECK(contact_energy(c * (1.0 - delta), c, e) == Approx(e * c * delta * delta).epsilon(1e-5));
    CHECK(contact_force(c / 2.0, c, e) == Approx(3.0 * e).epsilon(1e-15));
    CHECK(contact_force(c / 10.0, c, e) == Approx(99.0 * e).epsilon(1e-14));
}

TEST_CASE("contact forces are minus the gradient of the contact energy") {
    ContactParameters p = unit_parameters();
    p.walls = true;
    p.z_lower = 0.0;
    p.z_upper = 3.0;
    p.period_x = 3.0;
    p.period_y = 2.5;
    // Nodes no closer than r_c / 4 to another capsule's node or to a wall, so that the energy's third
    // derivative stays moderate (below 1600 e / r_c^2).
    const Nodes nodes = thinned(random_nodes(120, 3.0, 2.5, 0.25, 2.75, 3, 11), p, 0.25);
    REQUIRE(nodes.size() > 30);
    std::vector<double> f;
    const ContactStats stats = forces_of(nodes, p, f);
    REQUIRE(stats.pairs > 20);
    REQUIRE(stats.wall_contacts > 5);
    REQUIRE(stats.energy < 200.0 * p.strength);
    // h = 1e-6 r_c: truncation h^2 U''' / 6 < 1e-9 e; round-off 1e-16 x (total energy, below 200 e) / h
    // = 2e-8 e; a pair crossing the cut-off during the step (U'' jumps by 2 e / r_c there) errs by up to
    // h x 2 e / r_c = 2e-6 e. Hence 1e-5 e.
    const double h = 1e-6;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        for (int k = 0; k < 3; ++k) {
            Nodes plus = nodes, minus = nodes;
            plus.x[3 * i + k] += h;
            minus.x[3 * i + k] -= h;
            const double numeric = -(energy_of(plus, p) - energy_of(minus, p)) / (2.0 * h);
            CHECK(f[3 * i + k] == Approx(numeric).margin(1e-5 * p.strength));
        }
    }
}

TEST_CASE("contact pair forces conserve momentum and angular momentum") {
    const ContactParameters p = unit_parameters();
    const Nodes nodes = random_nodes(600, 6.0, 6.0, 0.0, 6.0, 5, 3);
    std::vector<double> f;
    const ContactStats stats = forces_of(nodes, p, f);
    REQUIRE(stats.pairs > 500);
    std::array<double, 3> total{}, torque{};
    double magnitude = 0.0, moment = 0.0;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        const double* x = &nodes.x[3 * i];
        const double* g = &f[3 * i];
        const double size = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        for (int k = 0; k < 3; ++k) {
            total[k] += g[k];
        }
        torque[0] += x[1] * g[2] - x[2] * g[1];
        torque[1] += x[2] * g[0] - x[0] * g[2];
        torque[2] += x[0] * g[1] - x[1] * g[0];
        magnitude += size;
        moment += size * std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    }
    // Pair forces cancel bit for bit (contact_pair); what remains is the round-off of summing each node's
    // partners and then the nodes: a few 1e-16 of the sum of magnitudes. 1e-13 allows for 600 nodes.
    for (int k = 0; k < 3; ++k) {
        CHECK(std::abs(total[k]) <= 1e-13 * magnitude);
        // Central forces: no torque either (no periodic images here), to the same round-off.
        CHECK(std::abs(torque[k]) <= 1e-13 * moment);
    }
}

TEST_CASE("contact acts only within the cut-off and only between different capsules") {
    const ContactParameters p = unit_parameters();
    std::vector<double> f;
    for (const double gap : {1.0, 1.5, 40.0}) {
        Nodes two;
        two.add(0.0, 0.0, 0.0, 0);
        two.add(gap, 0.0, 0.0, 1);
        const ContactStats stats = forces_of(two, p, f);
        CHECK(stats.pairs == 0);
        CHECK(std::isinf(stats.min_distance));
        CHECK(stats.energy == 0.0);
        for (const double v : f) {
            CHECK(v == 0.0);
        }
    }
    Nodes two;
    two.add(0.0, 0.0, 0.0, 0);
    two.add(0.999, 0.0, 0.0, 1);
    ContactStats stats = forces_of(two, p, f);
    CHECK(stats.pairs == 1);
    CHECK(stats.min_distance == 0.999);
    CHECK(f[0] == Approx(-contact_force(0.999, 1.0, 0.5)).epsilon(1e-15));
    CHECK(f[3] == -f[0]);
    // Fifty nodes of one capsule crowded within r_c of each other: examined, never repelled.
    Nodes same = random_nodes(50, 0.5, 0.5, 0.0, 0.5, 1, 5);
    for (auto& id : same.ids) {
        id = 7;
    }
    stats = forces_of(same, p, f);
    CHECK(stats.candidate_pairs == 50 * 49);
    CHECK(stats.pairs == 0);
    CHECK(stats.energy == 0.0);
    for (const double v : f) {
        CHECK(v == 0.0);
    }
    // Coincident nodes of different capsules have no direction to repel along: refused, naming them.
    Nodes coincident;
    coincident.add(1.0, 2.0, 3.0, 0);
    coincident.add(1.0, 2.0, 3.0, 1);
    CHECK_THROWS_WITH(forces_of(coincident, p, f), Catch::Contains("nodes 0 (capsule 0) and 1 (capsule 1)"));
}

TEST_CASE("the walls repel nodes within the cut-off, along z") {
    ContactParameters p = unit_parameters();
    p.walls = true;
    p.z_lower = -2.0;
    p.z_upper = 4.0;
    Nodes nodes;
    nodes.add(0.0, 0.0, -1.5, 0); // 0.5 above the lower wall
    nodes.add(5.0, 0.0, 3.75, 0); // 0.25 below the upper wall
    nodes.add(10.0, 0.0, 1.0, 1); // 3 from both
    std::vector<double> f;
    ContactStats stats = forces_of(nodes, p, f);
    CHECK(stats.wall_contacts == 2);
    CHECK(stats.pairs == 0);
    CHECK(f[2] == Approx(3.0 * p.strength).epsilon(1e-15));
    CHECK(f[5] == Approx(-15.0 * p.strength).epsilon(1e-15));
    CHECK(f[8] == 0.0);
    CHECK(f[0] == 0.0);
    CHECK(f[1] == 0.0);
    CHECK(stats.max_force == Approx(15.0 * p.strength).epsilon(1e-15));
    CHECK(
        stats.energy ==
        Approx(contact_energy(0.5, 1.0, p.strength) + contact_energy(0.25, 1.0, p.strength)).epsilon(1e-15));
    p.walls = false;
    stats = forces_of(nodes, p, f);
    CHECK(stats.wall_contacts == 0);
    CHECK(f[2] == 0.0);
    p.walls = true;
    nodes.x[2] = -2.0;
    CHECK_THROWS_WITH(forces_of(nodes, p, f), Catch::Contains("node 0 (capsule 0) at z = -2"));
    p.z_upper = -3.0;
    CHECK_THROWS_WITH(forces_of(nodes, p, f), Catch::Contains("z_lower < z_upper"));
}

TEST_CASE("contact takes the minimum image across the periodic x and y") {
    ContactParameters p = unit_parameters();
    p.period_x = 10.0;
    p.period_y = 7.0;
    Nodes nodes;
    nodes.add(0.2, 3.0, 0.0, 0);
    nodes.add(9.9, 3.0, 0.0, 1); // 0.3 away through x = 0
    nodes.add(4.0, 6.8, 5.0, 2);
    nodes.add(4.0, 0.4, 5.0, 3); // 0.6 away through y = 0
    std::vector<double> f;
    const ContactStats stats = forces_of(nodes, p, f);
    CHECK(stats.pairs == 2);
    CHECK(stats.min_distance == Approx(0.3).epsilon(1e-13));
    CHECK(f[0] == Approx(contact_force(0.3, 1.0, 0.5)).epsilon(1e-12));
    CHECK(f[3] == -f[0]);
    CHECK(f[7] == Approx(-contact_force(0.6, 1.0, 0.5)).epsilon(1e-12));
    CHECK(f[10] == -f[7]);
    // The same nodes shifted by whole periods (unwrapped coordinates) feel the same forces.
    Nodes shifted = nodes;
    shifted.x[0] += 3.0 * p.period_x;
    shifted.x[4] -= 2.0 * p.period_y;
    std::vector<double> g;
    forces_of(shifted, p, g);
    for (std::size_t k = 0; k < f.size(); ++k) {
        CHECK(g[k] == Approx(f[k]).epsilon(1e-12)); // the shift costs round-off of 30 in the differences
    }
    // Without the periods the pairs are far apart.
    p.period_x = p.period_y = 0.0;
    CHECK(forces_of(nodes, p, f).pairs == 0);
    p.period_x = 1.5;
    CHECK_THROWS_WITH(forces_of(nodes, p, f), Catch::Contains(">= 2 x cut-off"));
}

TEST_CASE("the cell lists give the bits of the sum over all N^2 pairs") {
    ContactParameters p = unit_parameters();
    auto same_bits = [&](const Nodes& nodes) {
        std::vector<double> f, g;
        const ContactStats cells = forces_of(nodes, p, f);
        const ContactStats all = brute_force(nodes, p, g);
        CHECK(cells.pairs == all.pairs);
        CHECK(cells.wall_contacts == all.wall_contacts);
        CHECK(cells.energy == all.energy);
        CHECK(cells.max_force == all.max_force);
        CHECK(cells.min_distance == all.min_distance);
        std::size_t differ = 0;
        for (std::size_t k = 0; k < f.size(); ++k) {
            differ += f[k] != g[k] ? 1 : 0;
        }
        CHECK(differ == 0);
        return cells;
    };
    SECTION("periodic in x and y, with walls") {
        p.walls = true;
        p.z_lower = -0.5;
        p.z_upper = 8.5;
        p.period_x = 12.0;
        p.period_y = 10.0;
        // x and y spill over the periods: the bins must wrap them.
        const Nodes nodes = random_nodes(2500, 12.0, 10.0, 0.0, 8.0, 6, 17);
        const ContactStats stats = same_bits(nodes);
        CHECK(stats.pairs > 1000);
        CHECK(stats.candidate_pairs < static_cast<std::int64_t>(nodes.size() * nodes.size() / 10));
    }
    SECTION("periods of two and three cut-offs (one and two bins)") {
        p.period_x = 2.0;
        p.period_y = 3.0;
        same_bits(random_nodes(400, 2.0, 3.0, -3.0, 3.0, 4, 23));
    }
    SECTION("two clusters far apart (the bins widen to stay within 8N + 27)") {
        Nodes nodes = random_nodes(300, 3.0, 3.0, 0.0, 3.0, 3, 29);
        const Nodes far = random_nodes(300, 3.0, 3.0, 0.0, 3.0, 3, 31);
        for (std::size_t i = 0; i < far.size(); ++i) {
            nodes.add(far.x[3 * i] + 1e4, far.x[3 * i + 1] - 5e3, far.x[3 * i + 2] + 2e4, far.ids[i]);
        }
        const ContactStats stats = same_bits(nodes);
        CHECK(stats.pairs > 100);
    }
}

TEST_CASE("the cost of the cell lists is linear in the number of nodes") {
    ContactParameters p = unit_parameters();
    // The same density (2 nodes per r_c^3) in a box twice as wide each way: 8 times the nodes. Periods of
    // 10.5 and 21 r_c give bins of 1.05 r_c in both, so a node examines the same volume around it.
    const auto candidates = [&](std::size_t n, double side, unsigned seed) {
        p.period_x = p.period_y = side;
        std::vector<double> f;
        return forces_of(random_nodes(n, side, side, 0.0, side, 8, seed), p, f).candidate_pairs;
    };
    const auto small = candidates(2315, 10.5, 41);
    const auto large = candidates(8 * 2315, 21.0, 43);
    const double ratio = static_cast<double>(large) / static_cast<double>(small);
    // z is not periodic: a bin on a z face has 2/3 of the neighbours, which is 2 of 10 bin layers in the
    // small box and 2 of 20 in the large one: the ratio comes out near 8 x 0.967 / 0.933 = 8.3. The band
    // +-10% about 8 holds that and sampling noise (1% here), and excludes the O(N^2) ratio 64.
    CHECK(ratio > 7.2);
    CHECK(ratio < 8.8);
}

TEST_CASE("the winding number tells inside from outside on a sphere and an oblate spheroid") {
    std::mt19937 generator(7);
    std::normal_distribution<double> normal(0.0, 1.0);
    const auto direction = [&] {
        std::array<double, 3> d{normal(generator), normal(generator), normal(generator)};
        const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        return std::array<double, 3>{d[0] / n, d[1] / n, d[2] / n};
    };
    // The polyhedra lie inside the exact surfaces, their faces at most about 0.4% (sphere, icosahedron
    // level 3) and 1% (octahedron level 4) of the radius below them: 0.95 and 1.05 of it are clearly
    // inside and outside. Exact values are 1 and 0; the sum of T solid angles errs by about T x 1e-16.
    const TriangleMesh sphere = make_sphere(BasePolyhedron::icosahedron, 3, 2.0);
    const TriangleMesh spheroid = make_oblate_spheroid(BasePolyhedron::octahedron, 4, 2.0, 0.5);
    const double r = std::pow(0.5, -1.0 / 3.0) * 2.0;
    const std::array<double, 3> sphere_axes{2.0, 2.0, 2.0}, spheroid_axes{r, r, 0.5 * r};
    for (const auto& [mesh, axes] : {std::pair{&sphere, sphere_axes}, std::pair{&spheroid, spheroid_axes}}) {
        CHECK(winding_number({0.0, 0.0, 0.0}, mesh->nodes, mesh->triangles) == Approx(1.0).margin(1e-12));
        for (int n = 0; n < 40; ++n) {
            const auto d = direction();
            for (const double s : {0.3, 0.95, 1.05, 3.0, 1e3}) {
                const std::array<double, 3> point{s * axes[0] * d[0], s * axes[1] * d[1], s * axes[2] * d[2]};
                const double w = winding_number(point, mesh->nodes, mesh->triangles);
                CHECK(w == Approx(s < 1.0 ? 1.0 : 0.0).margin(1e-12));
                CHECK(inside_surface(point, mesh->nodes, mesh->triangles) == (s < 1.0));
            }
        }
    }
}

TEST_CASE("nodes inside other capsules are counted for every pair of capsules") {
    const TriangleMesh unit = make_sphere(BasePolyhedron::icosahedron, 3, 1.0);
    const TriangleMesh small = make_sphere(BasePolyhedron::octahedron, 2, 0.5);
    std::vector<double> shifted = unit.nodes, far = unit.nodes;
    for (std::size_t i = 0; i < shifted.size(); i += 3) {
        shifted[i] += 1.5;
        far[i] += 10.0;
    }
    const std::vector<CapsuleSurface> capsules{{unit.nodes, unit.triangles},
                                               {shifted, unit.triangles},
                                               {small.nodes, small.triangles},
                                               {far, unit.triangles}};
    const std::vector<std::int64_t> inside = nodes_inside_other_capsules(capsules);
    REQUIRE(inside.size() == 16);
    // Nodes of one unit sphere inside the other: those nearer than 0.99 to its centre surely, those
    // farther than 1 surely not (its faces lie within 0.4% inside the exact sphere).
    const auto bounds = [&](const std::vector<double>& x, double centre_x) {
        std::pair<std::int64_t, std::int64_t> sure_possible{0, 0};
        for (std::size_t i = 0; i < x.size(); i += 3) {
            const double d = std::hypot(x[i] - centre_x, x[i + 1], x[i + 2]);
            sure_possible.first += d < 0.99 ? 1 : 0;
            sure_possible.second += d < 1.0 ? 1 : 0;
        }
        return sure_possible;
    };
    const auto [sure01, possible01] = bounds(unit.nodes, 1.5);
    const auto [sure10, possible10] = bounds(shifted, 0.0);
    REQUIRE(sure01 > 50);
    REQUIRE(sure10 > 50);
    CHECK(inside[0 * 4 + 1] >= sure01);
    CHECK(inside[0 * 4 + 1] <= possible01);
    CHECK(inside[1 * 4 + 0] >= sure10);
    CHECK(inside[1 * 4 + 0] <= possible10);
    CHECK(inside[2 * 4 + 0] == static_cast<std::int64_t>(small.node_count())); // all of the small one
    CHECK(inside[0 * 4 + 2] == 0);
    for (std::size_t c = 0; c < 4; ++c) {
        CHECK(inside[c * 4 + c] == 0);
        CHECK(inside[3 * 4 + c] == 0); // the far one overlaps nothing
        CHECK(inside[c * 4 + 3] == 0);
    }
}
