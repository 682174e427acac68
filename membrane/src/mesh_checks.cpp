// Validation of closed surfaces and the topology hash of the handshake.

#include "capsim/core/error.hpp"
#include "capsim/core/fingerprint.hpp"
#include "capsim/membrane/diagnostics.hpp"
#include "capsim/membrane/mesh.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace capsim::membrane {
namespace {

struct DirectedEdge {
    std::uint64_t key; // (from << 32) | to
    std::int32_t triangle;
};

std::uint64_t edge_key(std::int32_t from, std::int32_t to) {
    return (static_cast<std::uint64_t>(from) << 32) | static_cast<std::uint64_t>(to);
}

std::int32_t edge_from(std::uint64_t key) {
    return static_cast<std::int32_t>(key >> 32);
}
std::int32_t edge_to(std::uint64_t key) {
    return static_cast<std::int32_t>(key & 0xffffffffu);
}

void verify_nodes_and_indices(const TriangleMesh& mesh) {
    CAPSIM_VERIFY(mesh.nodes.size() % 3 == 0, "mesh node array has "
                                                  << mesh.nodes.size()
                                                  << " values, not a multiple of 3 (x y z per node)");
    CAPSIM_VERIFY(mesh.triangles.size() % 3 == 0,
                  "mesh triangle array has " << mesh.triangles.size() << " indices, not a multiple of 3");
    CAPSIM_VERIFY(!mesh.triangles.empty(), "mesh has no triangles");
    for (std::size_t i = 0; i < mesh.nodes.size(); ++i) {
        CAPSIM_VERIFY(std::isfinite(mesh.nodes[i]),
                      "mesh node " << i / 3 << " has a non-finite coordinate " << mesh.nodes[i]);
    }
    const auto n = static_cast<std::int64_t>(mesh.node_count());
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        const std::int32_t* v = &mesh.triangles[3 * t];
        for (int k = 0; k < 3; ++k) {
            CAPSIM_VERIFY(v[k] >= 0 && v[k] < n,
                          "triangle " << t << " refers to node " << v[k] << ", outside [0, " << n << ")");
        }
        CAPSIM_VERIFY(v[0] != v[1] && v[1] != v[2] && v[0] != v[2],
                      "triangle " << t << " repeats a node (" << v[0] << ", " << v[1] << ", " << v[2] << ")");
    }
}

void verify_non_degenerate(const TriangleMesh& mesh) {
    using Vec3 = Eigen::Vector3d;
    const auto x = [&](std::int32_t i) { return Vec3(&mesh.nodes[3 * static_cast<std::size_t>(i)]); };
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        const std::int32_t* v = &mesh.triangles[3 * t];
        const Vec3 a = x(v[1]) - x(v[0]);
        const Vec3 b = x(v[2]) - x(v[0]);
        const double longest2 = std::max({a.squaredNorm(), b.squaredNorm(), (b - a).squaredNorm()});
        const double twice_area = a.cross(b).norm();
        CAPSIM_VERIFY(twice_area > 1e-10 * longest2, "triangle " << t << " (nodes " << v[0] << ", " << v[1]
                                                                 << ", " << v[2] << ") is degenerate: area "
                                                                 << 0.5 * twice_area << " for longest edge "
                                                                 << std::sqrt(longest2));
    }
}

/// Every undirected edge must appear once in each direction: then it has exactly two triangles and they
/// are consistently oriented. Returns the number of undirected edges.
std::size_t verify_manifold_edges(const TriangleMesh& mesh) {
    std::vector<DirectedEdge> edges;
    edges.reserve(mesh.triangles.size());
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        for (int k = 0; k < 3; ++k) {
            edges.push_back({edge_key(mesh.triangles[3 * t + k], mesh.triangles[3 * t + (k + 1) % 3]),
                             static_cast<std::int32_t>(t)});
        }
    }
    std::sort(edges.begin(), edges.end(), [](const auto& a, const auto& b) { return a.key < b.key; });
    for (std::size_t i = 1; i < edges.size(); ++i) {
        CAPSIM_VERIFY(edges[i].key != edges[i - 1].key,
                      "edge (" << edge_from(edges[i].key) << ", " << edge_to(edges[i].key)
                               << ") is traversed in the same direction by triangles "
                               << edges[i - 1].triangle << " and " << edges[i].triangle
                               << ": inconsistent orientation or more than two triangles on one edge");
    }
    for (const auto& e : edges) {
        const std::uint64_t reverse = edge_key(edge_to(e.key), edge_from(e.key));
        const bool found = std::binary_search(edges.begin(), edges.end(), DirectedEdge{reverse, 0},
                                              [](const auto& a, const auto& b) { return a.key < b.key; });
        CAPSIM_VERIFY(found, "edge (" << edge_from(e.key) << ", " << edge_to(e.key)
                                      << ") belongs only to triangle " << e.triangle
                                      << ": the surface is open there (a closed surface needs "
                                      << "exactly two triangles on every edge)");
    }
    return edges.size() / 2;
}

/// Union-find over nodes joined by triangles: one component, and every node in a triangle.
void verify_connected(const TriangleMesh& mesh) {
    std::vector<std::int32_t> parent(mesh.node_count());
    std::iota(parent.begin(), parent.end(), 0);
    const auto root = [&](std::int32_t i) {
        while (parent[i] != i) {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        return i;
    };
    std::vector<bool> used(mesh.node_count(), false);
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        const std::int32_t* v = &mesh.triangles[3 * t];
        for (int k = 0; k < 3; ++k) {
            used[v[k]] = true;
            parent[root(v[k])] = root(v[(k + 1) % 3]);
        }
    }
    const std::int32_t first = root(mesh.triangles[0]);
    for (std::size_t i = 0; i < mesh.node_count(); ++i) {
        CAPSIM_VERIFY(used[i], "node " << i << " belongs to no triangle");
        CAPSIM_VERIFY(root(static_cast<std::int32_t>(i)) == first,
                      "the mesh is not connected: node " << i << " is not reachable from node "
                                                         << mesh.triangles[0] << " (one capsule per mesh)");
    }
}

} // namespace

void verify_closed_surface(const TriangleMesh& mesh) {
    verify_nodes_and_indices(mesh);
    verify_non_degenerate(mesh);
    const std::size_t edge_count = verify_manifold_edges(mesh);
    verify_connected(mesh);
    const auto euler = static_cast<std::int64_t>(mesh.node_count()) - static_cast<std::int64_t>(edge_count) +
                       static_cast<std::int64_t>(mesh.triangle_count());
    CAPSIM_VERIFY(euler == 2, "mesh has Euler characteristic N - E + T = "
                                  << mesh.node_count() << " - " << edge_count << " + "
                                  << mesh.triangle_count() << " = " << euler
                                  << ", not 2: the surface is not a sphere topologically");
    const double volume = enclosed_volume(mesh.nodes, mesh.triangles);
    CAPSIM_VERIFY(volume > 0.0, "mesh is oriented inward (enclosed volume "
                                    << volume
                                    << " <= 0): triangles must be "
                                       "counter-clockwise seen from outside");
}

namespace {

Fingerprint topology_fingerprint(const TriangleMesh& mesh) {
    Fingerprint hash;
    hash.add_int32(static_cast<std::int32_t>(mesh.node_count()));
    for (const std::int32_t index : mesh.triangles) {
        hash.add_int32(index);
    }
    return hash;
}

} // namespace

std::uint64_t topology_hash(const TriangleMesh& mesh) {
    return topology_fingerprint(mesh).value();
}

std::string topology_hash_text(const TriangleMesh& mesh) {
    return topology_fingerprint(mesh).hex();
}

} // namespace capsim::membrane
