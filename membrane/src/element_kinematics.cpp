#include "capsim/membrane/element_kinematics.hpp"

#include "capsim/core/error.hpp"

#include <algorithm>

namespace capsim::membrane {

namespace detail {

ReferenceElement reference_element(const TriangleMesh& mesh, std::size_t t) {
    ReferenceElement e{static_cast<std::int32_t>(t), {}, 0.0, 0.0, 0.0, 0.0};
    double edge1[3], edge2[3];
    for (int k = 0; k < 3; ++k) {
        e.node[k] = mesh.triangles[3 * t + k];
    }
    for (int d = 0; d < 3; ++d) {
        edge1[d] = mesh.nodes[3 * e.node[1] + d] - mesh.nodes[3 * e.node[0] + d];
        edge2[d] = mesh.nodes[3 * e.node[2] + d] - mesh.nodes[3 * e.node[0] + d];
    }
    // Local frame: x' along edge 1, y' in the plane of the triangle towards node 2.
    const double l = std::sqrt(edge1[0] * edge1[0] + edge1[1] * edge1[1] + edge1[2] * edge1[2]);
    const double p = (edge1[0] * edge2[0] + edge1[1] * edge2[1] + edge1[2] * edge2[2]) / l;
    const double n0 = edge1[1] * edge2[2] - edge1[2] * edge2[1];
    const double n1 = edge1[2] * edge2[0] - edge1[0] * edge2[2];
    const double n2 = edge1[0] * edge2[1] - edge1[1] * edge2[0];
    const double twice_area = std::sqrt(n0 * n0 + n1 * n1 + n2 * n2);
    const double q = twice_area / l;
    const double longest2 = std::max({l * l, p * p + q * q, (p - l) * (p - l) + q * q});
    CAPSIM_VERIFY(twice_area > 1e-10 * longest2, "membrane reference triangle "
                                                     << t << " (nodes " << e.node[0] << ", " << e.node[1]
                                                     << ", " << e.node[2] << ") is degenerate: area "
                                                     << 0.5 * twice_area);
    e.area = 0.5 * twice_area;
    e.inv00 = 1.0 / l;
    e.inv01 = -p / (l * q);
    e.inv11 = 1.0 / q;
    return e;
}

} // namespace detail

void principal_stretches(const TriangleMesh& reference, std::span<const double> x, std::span<double> lambda1,
                         std::span<double> lambda2) {
    const std::size_t T = reference.triangle_count();
    CAPSIM_VERIFY(x.size() == reference.nodes.size() && lambda1.size() == T && lambda2.size() == T,
                  "principal_stretches: " << x.size() << " coordinates and " << lambda1.size() << ", "
                                          << lambda2.size() << " stretches for a mesh of "
                                          << reference.node_count() << " nodes and " << T << " triangles");
    for (std::size_t t = 0; t < T; ++t) {
        const detail::Kinematics k = detail::kinematics(detail::reference_element(reference, t), x.data());
        lambda1[t] = k.lambda1;
        lambda2[t] = k.lambda2;
    }
}

} // namespace capsim::membrane
