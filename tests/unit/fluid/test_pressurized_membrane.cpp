// The leak of the immersed boundary (issue 12), isolated: a spherical membrane held still in fluid at rest,
// with nodal forces -P dV/dX (a uniform tension's inward pull, which a pressure jump P balances). The fluid
// keeps its mass, but the velocity interpolated at the nodes has a steady inward flux: the membrane would
// leak. docs/validation.md ("Volume of stiff membranes") gives the study; this test guards its law.
#include "capsim/fluid/shear_flow.hpp"
#include "capsim/membrane/diagnostics.hpp"
#include "capsim/membrane/mesh.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace capsim;

namespace {

struct Leak {
    double velocity;   ///< mean inward speed of the interpolated flux, -sum g.U / A, over the last half
    double mass_drift; ///< of the fluid at the end
};

Leak leak_of_pressurized_sphere(double P, fluid::DeltaKernel kernel) {
    constexpr double a = 4.0;
    constexpr int L = 32, steps = 3000;
    fluid::ShearFlowConfig c;
    c.nx = c.ny = c.nz = L;
    c.tau = 1.0;
    c.shear_rate = 0.0; // walls at rest
    c.threads = 1;
    c.kernel = kernel;
    fluid::ShearFlowSolver solver(c);
    membrane::TriangleMesh mesh = membrane::make_sphere(membrane::BasePolyhedron::icosahedron, 3, a);
    for (std::size_t i = 0; i < mesh.nodes.size(); ++i) {
        mesh.nodes[i] += L / 2.0 + 0.3 + 0.1 * static_cast<double>(i % 3); // off the lattice's symmetry
    }
    const std::vector<double>& X = mesh.nodes;
    std::vector<double> g(X.size()), F(X.size()), U(X.size());
    membrane::volume_gradient(X, mesh.triangles, g);
    for (std::size_t i = 0; i < X.size(); ++i) {
        F[i] = -P * g[i];
    }
    const double area = membrane::surface_area(X, mesh.triangles);
    double flux = 0.0;
    for (int s = 0; s < steps; ++s) {
        solver.advance(X, F, U);
        if (s >= steps / 2) {
            for (std::size_t i = 0; i < X.size(); ++i) {
                flux += g[i] * U[i];
            }
        }
    }
    return {-flux / (steps / 2) / area, solver.health().relative_mass_drift};
}

} // namespace

TEST_CASE("a pressurized membrane at rest leaks inward at a speed proportional to the pressure jump") {
    const auto kernel = GENERATE(fluid::DeltaKernel::cosine, fluid::DeltaKernel::peskin4);
    const Leak low = leak_of_pressurized_sphere(1e-4, kernel);
    const Leak high = leak_of_pressurized_sphere(2e-4, kernel);
    // The fluid loses nothing (round-off over 3000 steps: 1e-12); the leak is the interpolated velocity's.
    CHECK(std::abs(low.mass_drift) < 1e-12);
    // Linear in P: the flow is slow (|u| ~ 1e-7), so the ratio is 2 to 1e-3 (measured 2.000).
    CHECK(high.velocity / low.velocity == Approx(2.0).epsilon(1e-3));
    // w = kappa P with kappa = 8.3e-4 (lattice units), measured for the cosine kernel at a/dx = 4, 6, 8 and
    // 12 alike, 1% lower with Peskin's kernel, 20% higher at tau = 0.8 and lower at 1.5. The band
    // [7e-4, 1e-3] holds both kernels at tau = 1; a change of the immersed boundary that doubled the leak, or
    // removed it, fails here.
    CHECK(low.velocity / 1e-4 > 7e-4);
    CHECK(low.velocity / 1e-4 < 1e-3);
}
