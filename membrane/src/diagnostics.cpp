// Volume, area, moments, equivalent ellipsoid and shear-plane deformation of a closed membrane.

#include "capsim/membrane/diagnostics.hpp"

#include "capsim/core/error.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace capsim::membrane {
namespace {

using Vec3 = Eigen::Vector3d;

void verify_arrays(std::span<const double> x, std::span<const std::int32_t> triangles) {
    CAPSIM_VERIFY(x.size() % 3 == 0 && !x.empty(),
                  "membrane positions have " << x.size() << " values, not 3 per node");
    CAPSIM_VERIFY(triangles.size() % 3 == 0 && !triangles.empty(),
                  "membrane triangles have " << triangles.size() << " indices, not 3 per triangle");
    const auto n = static_cast<std::int64_t>(x.size() / 3);
    // The bounds first (a vectorised pass: the coupler checks every step), the culprit only when they fail.
    std::int32_t lowest = 0, highest = 0;
    for (const std::int32_t t : triangles) { // values, not positions (minmax_element): a vector loop
        lowest = std::min(lowest, t);
        highest = std::max(highest, t);
    }
    if (lowest >= 0 && highest < n) {
        return;
    }
    for (std::size_t i = 0; i < triangles.size(); ++i) {
        CAPSIM_VERIFY(triangles[i] >= 0 && triangles[i] < n,
                      "membrane triangle " << i / 3 << " refers to node " << triangles[i] << ", outside [0, "
                                           << n << ")");
    }
}

Vec3 position(std::span<const double> x, std::int32_t i) {
    return Vec3(&x[3 * static_cast<std::size_t>(i)]);
}

/// Volume, centroid and central second-moment tensor of the enclosed solid.
struct VolumeMoments {
    double volume;
    Vec3 centroid;
    Eigen::Matrix3d second_moment; // about the centroid
};

VolumeMoments volume_moments(std::span<const double> x, std::span<const std::int32_t> triangles) {
    verify_arrays(x, triangles);
    Vec3 origin = Vec3::Zero();
    for (std::size_t i = 0; i < x.size() / 3; ++i) {
        origin += position(x, static_cast<std::int32_t>(i));
    }
    origin /= static_cast<double>(x.size() / 3);
    double volume = 0.0;
    Vec3 first = Vec3::Zero();
    Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
    for (std::size_t t = 0; t < triangles.size() / 3; ++t) {
        // Tetrahedron (origin, a, b, c): signed volume v = a.(b x c)/6, first moment v s/4 with s = a+b+c,
        // second moment (v/20) (a a^T + b b^T + c c^T + s s^T).
        const Vec3 a = position(x, triangles[3 * t]) - origin;
        const Vec3 b = position(x, triangles[3 * t + 1]) - origin;
        const Vec3 c = position(x, triangles[3 * t + 2]) - origin;
        const double v = a.dot(b.cross(c)) / 6.0;
        const Vec3 s = a + b + c;
        volume += v;
        first += v / 4.0 * s;
        second += v / 20.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
    }
    CAPSIM_VERIFY(volume > 0.0,
                  "membrane encloses a volume " << volume << " <= 0: the surface is open or oriented inward");
    const Vec3 centre = first / volume;
    return {volume, origin + centre, second - volume * centre * centre.transpose()};
}

/// D and inclination from a symmetric 2x2 second-moment tensor [[m_xx, m_xz], [m_xz, m_zz]] of a body
/// whose half-axes are proportional to the square roots of its eigenvalues.
ShearPlaneDeformation deformation_from_moments(double m_xx, double m_xz, double m_zz) {
    const double half_sum = 0.5 * (m_xx + m_zz);
    const double radius = std::hypot(0.5 * (m_xx - m_zz), m_xz);
    const double long_axis = std::sqrt(half_sum + radius);
    const double short_axis = std::sqrt(std::max(half_sum - radius, 0.0));
    return {(long_axis - short_axis) / (long_axis + short_axis), 0.5 * std::atan2(2.0 * m_xz, m_xx - m_zz)};
}

} // namespace

namespace {

/// The enclosed volume, relative to one node (a closed surface's V does not depend on the origin, nor does
/// its gradient, and a nearby origin keeps the cross products free of cancellation), and with
/// `with_gradient` its gradient added into `gradient`: V_t = a.(b x c)/6 is linear in each corner, dV_t/da
/// = (b x c)/6, cyclically. One pass serves both, with the arithmetic of each alone.
template <bool with_gradient>
double volume_pass(std::span<const double> x, std::span<const std::int32_t> triangles, double* gradient) {
    const Vec3 origin = position(x, triangles[0]);
    double volume = 0.0;
    for (std::size_t t = 0; t < triangles.size() / 3; ++t) {
        const std::int32_t corner[3] = {triangles[3 * t], triangles[3 * t + 1], triangles[3 * t + 2]};
        const Vec3 p[3] = {position(x, corner[0]) - origin, position(x, corner[1]) - origin,
                           position(x, corner[2]) - origin};
        const Vec3 bc = p[1].cross(p[2]);
        volume += p[0].dot(bc);
        if constexpr (with_gradient) {
            const Vec3 g[3] = {bc / 6.0, p[2].cross(p[0]) / 6.0, p[0].cross(p[1]) / 6.0};
            for (int k = 0; k < 3; ++k) {
                double* at = gradient + 3 * static_cast<std::size_t>(corner[k]);
                at[0] += g[k][0];
                at[1] += g[k][1];
                at[2] += g[k][2];
            }
        }
    }
    return volume / 6.0;
}

} // namespace

void volume_gradient(std::span<const double> x, std::span<const std::int32_t> triangles,
                     std::span<double> gradient) {
    volume_with_gradient(x, triangles, gradient);
}

double volume_with_gradient(std::span<const double> x, std::span<const std::int32_t> triangles,
                            std::span<double> gradient) {
    verify_arrays(x, triangles);
    CAPSIM_VERIFY(gradient.size() == x.size(),
                  "the volume gradient needs " << x.size() << " values, got " << gradient.size());
    std::fill(gradient.begin(), gradient.end(), 0.0);
    return volume_pass<true>(x, triangles, gradient.data());
}

double volume_rate(std::span<const double> x, std::span<const std::int32_t> triangles,
                   std::span<const double> velocities) {
    verify_arrays(x, triangles);
    CAPSIM_VERIFY(velocities.size() == x.size(),
                  "the volume rate needs " << x.size() << " velocity values, got " << velocities.size());
    // Each triangle's corners carry the gradient terms of volume_pass, dotted with their velocities in
    // place: no scattered sums into a gradient array.
    const Vec3 origin = position(x, triangles[0]);
    double rate = 0.0;
    for (std::size_t t = 0; t < triangles.size() / 3; ++t) {
        const std::int32_t corner[3] = {triangles[3 * t], triangles[3 * t + 1], triangles[3 * t + 2]};
        const Vec3 p[3] = {position(x, corner[0]) - origin, position(x, corner[1]) - origin,
                           position(x, corner[2]) - origin};
        rate += p[1].cross(p[2]).dot(position(velocities, corner[0])) +
                p[2].cross(p[0]).dot(position(velocities, corner[1])) +
                p[0].cross(p[1]).dot(position(velocities, corner[2]));
    }
    return rate / 6.0;
}

double enclosed_volume(std::span<const double> x, std::span<const std::int32_t> triangles) {
    verify_arrays(x, triangles);
    return volume_pass<false>(x, triangles, nullptr);
}

double surface_area(std::span<const double> x, std::span<const std::int32_t> triangles) {
    verify_arrays(x, triangles);
    double twice_area = 0.0;
    for (std::size_t t = 0; t < triangles.size() / 3; ++t) {
        const Vec3 a = position(x, triangles[3 * t]);
        twice_area +=
            (position(x, triangles[3 * t + 1]) - a).cross(position(x, triangles[3 * t + 2]) - a).norm();
    }
    return 0.5 * twice_area;
}

std::array<double, 3> centroid(std::span<const double> x, std::span<const std::int32_t> triangles) {
    const Vec3 c = volume_moments(x, triangles).centroid;
    return {c.x(), c.y(), c.z()};
}

std::array<double, 9> second_moment_tensor(std::span<const double> x,
                                           std::span<const std::int32_t> triangles) {
    const Eigen::Matrix3d m = volume_moments(x, triangles).second_moment;
    std::array<double, 9> out;
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(out.data()) = m;
    return out;
}

std::array<double, 9> inertia_tensor(std::span<const double> x, std::span<const std::int32_t> triangles) {
    const Eigen::Matrix3d m = volume_moments(x, triangles).second_moment;
    std::array<double, 9> out;
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(out.data()) =
        m.trace() * Eigen::Matrix3d::Identity() - m;
    return out;
}

EquivalentEllipsoid equivalent_ellipsoid(std::span<const double> x, std::span<const std::int32_t> triangles) {
    const VolumeMoments moments = volume_moments(x, triangles);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(moments.second_moment);
    EquivalentEllipsoid out;
    for (int k = 0; k < 3; ++k) {
        const int j = 2 - k; // the solver sorts ascending
        out.semi_axes[k] = std::sqrt(5.0 * std::max(eigen.eigenvalues()[j], 0.0) / moments.volume);
        Vec3 axis = eigen.eigenvectors().col(j);
        Eigen::Index largest = 0;
        axis.cwiseAbs().maxCoeff(&largest);
        if (axis[largest] < 0.0) {
            axis = -axis;
        }
        out.axes[k] = {axis.x(), axis.y(), axis.z()};
    }
    return out;
}

ShearPlaneDeformation deformation_from_ellipsoid(std::span<const double> x,
                                                 std::span<const std::int32_t> triangles) {
    const Eigen::Matrix3d m = volume_moments(x, triangles).second_moment;
    return deformation_from_moments(m(0, 0), m(0, 2), m(2, 2));
}

ShearPlaneDeformation deformation_from_profile(std::span<const double> x,
                                               std::span<const std::int32_t> triangles) {
    const Vec3 centre = volume_moments(x, triangles).centroid;
    // Every triangle with nodes on both sides of the plane contributes the segment from the point where
    // its boundary (in its own counter-clockwise order) crosses upwards to the point where it crosses
    // downwards; for outward triangles these segments run counter-clockwise around the section in the
    // (x, z) coordinates. The crossing point of an edge is computed from its (above, below) ends in that
    // order, so both triangles of an edge get the same point.
    const auto above = [&](std::int32_t i) { return x[3 * static_cast<std::size_t>(i) + 1] >= centre.y(); };
    const auto crossing = [&](std::int32_t up, std::int32_t down) {
        const Vec3 a = position(x, up) - centre;
        const Vec3 b = position(x, down) - centre;
        const double s = a.y() / (a.y() - b.y());
        return Eigen::Vector2d(a.x() + s * (b.x() - a.x()), a.z() + s * (b.z() - a.z()));
    };
    // Green's theorem over the oriented segments p -> q, coordinates (u, v) = (x, z) from the centroid.
    double area = 0.0, first_u = 0.0, first_v = 0.0, j_uu = 0.0, j_uv = 0.0, j_vv = 0.0;
    for (std::size_t t = 0; t < triangles.size() / 3; ++t) {
        const std::int32_t* v = &triangles[3 * t];
        Eigen::Vector2d start = Eigen::Vector2d::Zero();
        Eigen::Vector2d end = Eigen::Vector2d::Zero();
        int crossings = 0;
        for (int k = 0; k < 3; ++k) {
            const std::int32_t from = v[k];
            const std::int32_t to = v[(k + 1) % 3];
            if (above(from) == above(to)) {
                continue;
            }
            ++crossings;
            if (above(to)) {
                start = crossing(to, from);
            } else {
                end = crossing(from, to);
            }
        }
        if (crossings == 0) {
            continue;
        }
        const double cross = start.x() * end.y() - end.x() * start.y();
        area += cross / 2.0;
        first_u += (start.x() + end.x()) * cross / 6.0;
        first_v += (start.y() + end.y()) * cross / 6.0;
        j_uu += (start.x() * start.x() + start.x() * end.x() + end.x() * end.x()) * cross / 12.0;
        j_vv += (start.y() * start.y() + start.y() * end.y() + end.y() * end.y()) * cross / 12.0;
        j_uv += (start.x() * end.y() + 2.0 * start.x() * start.y() + 2.0 * end.x() * end.y() +
                 end.x() * start.y()) *
                cross / 24.0;
    }
    CAPSIM_VERIFY(area > 0.0, "the cross-section of the membrane by the plane y = "
                                  << centre.y() << " has area " << area << " <= 0");
    const double u = first_u / area;
    const double w = first_v / area;
    return deformation_from_moments(j_uu - area * u * u, j_uv - area * u * w, j_vv - area * w * w);
}

void element_area_changes(std::span<const double> reference_nodes, std::span<const double> x,
                          std::span<const std::int32_t> triangles, std::span<double> area_change) {
    verify_arrays(x, triangles);
    CAPSIM_VERIFY(reference_nodes.size() == x.size(), "membrane reference nodes have "
                                                          << reference_nodes.size() << " values, positions "
                                                          << x.size());
    CAPSIM_VERIFY(area_change.size() == triangles.size() / 3,
                  "membrane area-change array has " << area_change.size() << " values, expected "
                                                    << triangles.size() / 3);
    const auto twice_area = [&](std::span<const double> p, std::size_t t) {
        const Vec3 a = position(p, triangles[3 * t]);
        return (position(p, triangles[3 * t + 1]) - a).cross(position(p, triangles[3 * t + 2]) - a).norm();
    };
    for (std::size_t t = 0; t < area_change.size(); ++t) {
        area_change[t] = twice_area(x, t) / twice_area(reference_nodes, t) - 1.0;
    }
}

double max_principal_stretch(const TriangleMesh& reference, std::span<const double> x) {
    std::vector<double> lambda1(reference.triangle_count());
    std::vector<double> lambda2(reference.triangle_count());
    principal_stretches(reference, x, lambda1, lambda2);
    return *std::max_element(lambda1.begin(), lambda1.end());
}

} // namespace capsim::membrane
