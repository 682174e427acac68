// Inside or outside a closed triangulated surface, by its winding number; the overlap counts of a set of
// capsules built on it (docs/contact.md, "Checking for overlap").

#include "capsim/core/error.hpp"
#include "capsim/membrane/contact.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace capsim::membrane {
namespace {

void verify_surface(std::span<const double> x, std::span<const std::int32_t> triangles, std::size_t capsule) {
    CAPSIM_VERIFY(x.size() % 3 == 0 && !x.empty(),
                  "surface " << capsule << " has " << x.size() << " coordinates, not 3 per node");
    CAPSIM_VERIFY(triangles.size() % 3 == 0 && !triangles.empty(),
                  "surface " << capsule << " has " << triangles.size() << " indices, not 3 per triangle");
    const auto n = static_cast<std::int64_t>(x.size() / 3);
    for (std::size_t t = 0; t < triangles.size(); ++t) {
        CAPSIM_VERIFY(triangles[t] >= 0 && triangles[t] < n, "surface " << capsule << ": triangle " << t / 3
                                                                        << " refers to node " << triangles[t]
                                                                        << ", outside [0, " << n << ")");
    }
}

std::array<double, 3> corner(std::span<const double> x, std::int32_t i, const std::array<double, 3>& p) {
    const auto k = 3 * static_cast<std::size_t>(i);
    return {x[k] - p[0], x[k + 1] - p[1], x[k + 2] - p[2]};
}

double dot(const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

double norm(const std::array<double, 3>& a) {
    return std::sqrt(dot(a, a));
}

/// The signed solid angle that the triangle (a, b, c), corners relative to the point, subtends:
/// tan(Omega / 2) = a . (b x c) / (|a||b||c| + (a.b)|c| + (a.c)|b| + (b.c)|a|) (Van Oosterom & Strackee,
/// IEEE Trans. Biomed. Eng. 30, 125, 1983). atan2 keeps the quadrant, so Omega lies in (-2 pi, 2 pi].
double solid_angle(const std::array<double, 3>& a, const std::array<double, 3>& b,
                   const std::array<double, 3>& c) {
    const std::array<double, 3> bxc{b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2],
                                    b[0] * c[1] - b[1] * c[0]};
    const double la = norm(a), lb = norm(b), lc = norm(c);
    const double numerator = dot(a, bxc);
    const double denominator = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
    return 2.0 * std::atan2(numerator, denominator);
}

/// The axis-aligned box of a surface's nodes: a point outside it is outside the surface.
struct Box {
    std::array<double, 3> lo, hi;
    bool contains(std::span<const double> x, std::size_t i) const {
        for (int d = 0; d < 3; ++d) {
            if (x[3 * i + d] < lo[d] || x[3 * i + d] > hi[d]) {
                return false;
            }
        }
        return true;
    }
};

Box bounding_box(std::span<const double> x) {
    Box box{{x[0], x[1], x[2]}, {x[0], x[1], x[2]}};
    for (std::size_t i = 0; i < x.size() / 3; ++i) {
        for (int d = 0; d < 3; ++d) {
            box.lo[d] = std::min(box.lo[d], x[3 * i + d]);
            box.hi[d] = std::max(box.hi[d], x[3 * i + d]);
        }
    }
    return box;
}

} // namespace

double winding_number(const std::array<double, 3>& point, std::span<const double> x,
                      std::span<const std::int32_t> triangles) {
    verify_surface(x, triangles, 0);
    double total = 0.0;
    for (std::size_t t = 0; t < triangles.size(); t += 3) {
        total += solid_angle(corner(x, triangles[t], point), corner(x, triangles[t + 1], point),
                             corner(x, triangles[t + 2], point));
    }
    return total / (4.0 * std::numbers::pi);
}

bool inside_surface(const std::array<double, 3>& point, std::span<const double> x,
                    std::span<const std::int32_t> triangles) {
    return winding_number(point, x, triangles) > 0.5;
}

std::vector<std::int64_t> nodes_inside_other_capsules(std::span<const CapsuleSurface> capsules) {
    const std::size_t count = capsules.size();
    for (std::size_t c = 0; c < count; ++c) {
        verify_surface(capsules[c].nodes, capsules[c].triangles, c);
    }
    std::vector<std::int64_t> inside(count * count, 0);
    for (std::size_t b = 0; b < count; ++b) {
        const Box box = bounding_box(capsules[b].nodes);
        for (std::size_t a = 0; a < count; ++a) {
            if (a == b) {
                continue;
            }
            const std::span<const double> x = capsules[a].nodes;
            for (std::size_t i = 0; i < x.size() / 3; ++i) {
                if (box.contains(x, i) && inside_surface({x[3 * i], x[3 * i + 1], x[3 * i + 2]},
                                                         capsules[b].nodes, capsules[b].triangles)) {
                    ++inside[a * count + b];
                }
            }
        }
    }
    return inside;
}

} // namespace capsim::membrane
