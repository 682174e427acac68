// Helfrich bending in Juelicher's discretisation (see bending.hpp for the energy and its gradient).

#include "capsim/membrane/bending.hpp"

#include "hinges.hpp"

#include "capsim/core/error.hpp"
#include "capsim/core/names.hpp"
#include "capsim/membrane/roughness.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace capsim::membrane {
namespace {

using detail::add;
using detail::area_gradient;
using detail::at;
using detail::cross;
using detail::Dihedral;
using detail::dihedral;
using detail::norm;
using detail::sub;
using detail::Vec;

/// The bending angle theta of the hinge h = (i, j, k, l), the angle between the outward normals of its two
/// triangles, positive where the surface is convex, and its gradient. Blondel & Karplus's phi is pi on a flat
/// hinge (hinges.hpp) and, with the mesh's orientation, pi + theta on a bent one, so theta = phi - pi, taken
/// in (-pi, pi] across the jump of phi from pi to -pi; its gradient is phi's.
double bending_angle(double phi) {
    const double pi = std::numbers::pi;
    return phi > 0.0 ? phi - pi : phi + pi;
}

Dihedral hinge_dihedral(std::span<const double> x, const std::int32_t* h) {
    return dihedral(at(x, h[0]), at(x, h[1]), at(x, h[2]), at(x, h[3]));
}

/// The vertex areas A_v (a third of each adjacent triangle) and integrated mean curvatures M_v (a quarter of
/// l_e theta_e of each edge at v) of positions x. The angle alone, without its gradient (hinges.hpp,
/// hinge_angle): the force pass's phi to round-off, not to the bit.
void vertex_curvatures(std::span<const std::int32_t> hinges, std::span<const std::int32_t> triangles,
                       std::span<const double> x, std::span<double> area, std::span<double> curvature) {
    std::fill(area.begin(), area.end(), 0.0);
    std::fill(curvature.begin(), curvature.end(), 0.0);
    for (std::size_t t = 0; t < triangles.size(); t += 3) {
        const std::int32_t* v = &triangles[t];
        const Vec a = at(x, v[0]);
        const double third = norm(cross(sub(at(x, v[1]), a), sub(at(x, v[2]), a))) / 6.0;
        for (int c = 0; c < 3; ++c) {
            area[static_cast<std::size_t>(v[c])] += third;
        }
    }
    for (std::size_t e = 0; e < hinges.size(); e += 4) {
        const std::int32_t* h = &hinges[e];
        const double quarter =
            0.25 * norm(sub(at(x, h[1]), at(x, h[2]))) * bending_angle(detail::hinge_angle(x, h));
        curvature[static_cast<std::size_t>(h[1])] += quarter;
        curvature[static_cast<std::size_t>(h[2])] += quarter;
    }
}

/// F = -dE/dX added to `forces` from dE/dM_v and dE/dA_v: through l_e theta_e / 4 for both ends of every
/// edge, and through A_t / 3 for the three corners of every triangle.
void add_bending_forces(std::span<const std::int32_t> hinges, std::span<const std::int32_t> triangles,
                        std::span<const double> x, std::span<const double> dE_dM,
                        std::span<const double> dE_dA, std::span<double> forces) {
    for (std::size_t e = 0; e < hinges.size(); e += 4) {
        const std::int32_t* h = &hinges[e];
        const double w =
            0.25 * (dE_dM[static_cast<std::size_t>(h[1])] + dE_dM[static_cast<std::size_t>(h[2])]);
        const Vec edge = sub(at(x, h[1]), at(x, h[2]));
        const double l = norm(edge);
        const Dihedral d = hinge_dihedral(x, h);
        const double theta = bending_angle(d.phi);
        // d(l theta) = theta dl + l dtheta, dl/dx_j = edge / l = -dl/dx_k.
        add(forces, h[0], d.d_i, -w * l);
        add(forces, h[3], d.d_l, -w * l);
        add(forces, h[1], d.d_j, -w * l);
        add(forces, h[2], d.d_k, -w * l);
        add(forces, h[1], edge, -w * theta / l);
        add(forces, h[2], edge, w * theta / l);
    }
    for (std::size_t t = 0; t < triangles.size(); t += 3) {
        const std::int32_t* v = &triangles[t];
        const Vec p[3] = {at(x, v[0]), at(x, v[1]), at(x, v[2])};
        const Vec n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
        const double twice = norm(n);
        const Vec unit{n[0] / twice, n[1] / twice, n[2] / twice};
        double dE_dAt = 0.0;
        for (int c = 0; c < 3; ++c) {
            dE_dAt += dE_dA[static_cast<std::size_t>(v[c])] / 3.0;
        }
        for (int c = 0; c < 3; ++c) {
            add(forces, v[c], area_gradient(unit, p[(c + 1) % 3], p[(c + 2) % 3]), -dE_dAt);
        }
    }
}

/// E = 2 kappa sum_v (M_v - h_v A_v)^2 / A_v and, when `forces` is not empty, F = -dE/dX added to it.
double evaluate_bending(std::span<const std::int32_t> hinges, std::span<const std::int32_t> triangles,
                        std::span<const double> spontaneous, double kappa, std::span<const double> x,
                        std::span<double> forces) {
    const std::size_t n = spontaneous.size();
    std::vector<double> area(n), curvature(n);
    vertex_curvatures(hinges, triangles, x, area, curvature);
    double energy = 0.0;
    std::vector<double> dE_dM(n), dE_dA(n);
    for (std::size_t v = 0; v < n; ++v) {
        const double h = spontaneous[v];
        const double excess = curvature[v] - h * area[v];
        energy += 2.0 * kappa * excess * excess / area[v];
        const double H = curvature[v] / area[v];
        dE_dM[v] = 4.0 * kappa * (H - h);
        dE_dA[v] = 2.0 * kappa * (h * h - H * H);
    }
    if (!forces.empty()) {
        add_bending_forces(hinges, triangles, x, dE_dM, dE_dA, forces);
    }
    return energy;
}

void verify_positions(std::span<const double> positions, std::size_t n) {
    CAPSIM_VERIFY(positions.size() == 3 * n,
                  "bending got " << positions.size() << " position values for " << n << " nodes");
}

} // namespace

BendingReference bending_reference_of(std::string_view name) {
    return entry_named(bending_references, "bending reference", name).reference;
}

HelfrichBending::HelfrichBending(const TriangleMesh& reference, const BendingParameters& p)
    : parameters_(p)
    , triangles_(reference.triangles) {
    CAPSIM_VERIFY(std::isfinite(p.modulus) && p.modulus >= 0.0,
                  "bending modulus " << p.modulus << " must be finite and not negative");
    CAPSIM_VERIFY(std::isfinite(p.spontaneous_curvature),
                  "spontaneous curvature " << p.spontaneous_curvature << " is not finite");
    CAPSIM_VERIFY(p.reference == BendingReference::flat || p.spontaneous_curvature == 0.0,
                  "spontaneous curvature " << p.spontaneous_curvature
                                           << " with the rest reference, whose curvature is the rest "
                                              "shape's: use the flat reference");
    hinges_ = mesh_hinges(reference);
    const std::size_t n = reference.node_count();
    spontaneous_.assign(n, 0.5 * p.spontaneous_curvature);
    if (p.reference == BendingReference::rest) {
        mean_curvatures(reference.nodes, spontaneous_);
    }
}

double HelfrichBending::add_forces(std::span<const double> positions, std::span<double> forces) const {
    verify_positions(positions, node_count());
    CAPSIM_VERIFY(forces.size() == positions.size(),
                  "bending forces array has " << forces.size() << " values, expected " << positions.size());
    return evaluate_bending(hinges_, triangles_, spontaneous_, parameters_.modulus, positions, forces);
}

double HelfrichBending::energy(std::span<const double> positions) const {
    verify_positions(positions, node_count());
    return evaluate_bending(hinges_, triangles_, spontaneous_, parameters_.modulus, positions, {});
}

void HelfrichBending::mean_curvatures(std::span<const double> positions, std::span<double> curvature) const {
    verify_positions(positions, node_count());
    CAPSIM_VERIFY(curvature.size() == node_count(),
                  "curvature array has " << curvature.size() << " values for " << node_count() << " nodes");
    std::vector<double> area(node_count());
    vertex_curvatures(hinges_, triangles_, positions, area, curvature);
    for (std::size_t v = 0; v < area.size(); ++v) {
        curvature[v] /= area[v];
    }
}

} // namespace capsim::membrane
