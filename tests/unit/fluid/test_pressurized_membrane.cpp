// The leak of the immersed boundary (docs/validation.md, volume of stiff membranes), isolated: a spherical
// membrane held still in fluid at rest, with nodal forces -P dV/dX (a uniform tension's inward pull, which a
// pressure jump P balances). The fluid keeps its mass, but the velocity interpolated at the nodes has a
// steady inward flux: the membrane would leak. docs/validation.md ("Volume of stiff membranes") gives the
// study; this test guards its law.
#include "capsim/fluid/shear_flow.hpp"
#include "capsim/membrane/diagnostics.hpp"
#include "capsim/membrane/mesh.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

using namespace capsim;

namespace {

struct Leak {
    double velocity;   ///< mean inward speed of the interpolated flux, -sum g.U / A, over the last half
    double mass_drift; ///< of the fluid at the end
};

struct Sphere {
    double P = 1e-4; ///< the pressure jump the forces hold up, lattice units
    double a = 4.0;  ///< radius in fine spacings; the box is 8a, the fine block (if any) [2.5a, 5.5a]
    int level = 3;   ///< icosahedron subdivision (3 at a = 4: edges of 0.5 spacings)
    double tau = 1.0;
    fluid::DeltaKernel kernel = fluid::DeltaKernel::cosine;
    bool two_grids = false;
    int steps = 3000;
};

Leak leak_of_pressurized_sphere(const Sphere& sphere) {
    const int L = static_cast<int>(8 * sphere.a);
    fluid::ShearFlowConfig c;
    c.nx = c.ny = c.nz = L;
    c.tau = sphere.tau;
    c.shear_rate = 0.0; // walls at rest
    c.threads = 1;
    c.kernel = sphere.kernel;
    if (sphere.two_grids) {
        fluid::RefinementBox box;
        for (int d = 0; d < 3; ++d) {
            box.lower[d] = 2 * static_cast<int>(1.25 * sphere.a);
            box.upper[d] = 2 * static_cast<int>(2.75 * sphere.a);
        }
        c.refinement = box;
    }
    fluid::ShearFlowSolver solver(c);
    membrane::TriangleMesh mesh =
        membrane::make_sphere(membrane::BasePolyhedron::icosahedron, sphere.level, sphere.a);
    for (std::size_t i = 0; i < mesh.nodes.size(); ++i) {
        mesh.nodes[i] += L / 2.0 + 0.3 + 0.1 * static_cast<double>(i % 3); // off the lattice's symmetry
    }
    const std::vector<double>& X = mesh.nodes;
    std::vector<double> g(X.size()), F(X.size()), U(X.size());
    membrane::volume_gradient(X, mesh.triangles, g);
    for (std::size_t i = 0; i < X.size(); ++i) {
        F[i] = -sphere.P * g[i];
    }
    const double area = membrane::surface_area(X, mesh.triangles);
    double flux = 0.0;
    for (int s = 0; s < sphere.steps; ++s) {
        solver.advance(X, F, U);
        if (s >= sphere.steps / 2) {
            for (std::size_t i = 0; i < X.size(); ++i) {
                flux += g[i] * U[i];
            }
        }
    }
    return {-flux / (sphere.steps / 2) / area, solver.health().relative_mass_drift};
}

} // namespace

TEST_CASE("a pressurized membrane at rest leaks inward at a speed proportional to the pressure jump") {
    const auto kernel = GENERATE(fluid::DeltaKernel::cosine, fluid::DeltaKernel::peskin4);
    Sphere sphere;
    sphere.kernel = kernel;
    const Leak low = leak_of_pressurized_sphere(sphere);
    sphere.P = 2e-4;
    const Leak high = leak_of_pressurized_sphere(sphere);
    // The fluid loses nothing (round-off over 3000 steps: 1e-12); the leak is the interpolated velocity's.
    CHECK(std::abs(low.mass_drift) < 1e-12);
    // Linear in P: the flow is slow (|u| ~ 1e-7), so the ratio is 2 to 1e-3 (measured 2.000).
    CHECK(high.velocity / low.velocity == Approx(2.0).epsilon(1e-3));
    // w = kappa P with kappa = 8.3e-4 (lattice units), measured for the cosine kernel at a/dx = 4, 6, 8 and
    // 12 alike (within 2%), the same with Peskin's kernel, 9% higher at tau = 0.8, 20% lower at 1.5. The band
    // [7e-4, 1e-3] holds both kernels at tau = 1; a change of the immersed boundary that doubled the leak, or
    // removed it, fails here.
    CHECK(low.velocity / 1e-4 > 7e-4);
    CHECK(low.velocity / 1e-4 < 1e-3);
}

// The study behind the law (docs/validation.md, "Volume of stiff membranes"); hidden, about 10 minutes on
// one core: build/tests/test_fluid_leak "[.study]"
TEST_CASE("study: kappa against the radius, the mesh, tau, the kernel and the grids", "[.study]") {
    const auto row = [](const char* what, const Sphere& s) {
        const Leak leak = leak_of_pressurized_sphere(s);
        std::printf("| %s | a = %g, level %d, tau %g, %s, %s | %.3e |\n", what, s.a, s.level, s.tau,
                    fluid::delta_kernel_name(s.kernel).c_str(), s.two_grids ? "two grids" : "one grid",
                    leak.velocity / s.P);
    };
    std::printf("| varied | sphere | kappa = w / P |\n| --- | --- | --- |\n");
    Sphere s;
    row("base", s);
    for (double a : {6.0, 8.0, 12.0}) {
        Sphere r = s;
        r.a = a;
        r.level = a < 7 ? 4 : (a < 10 ? 4 : 5);
        r.steps = 4000;
        row("radius", r);
    }
    Sphere r = s;
    r.a = 8.0;
    r.steps = 4000;
    for (int level : {3, 5}) {
        Sphere m = r;
        m.level = level;
        row("mesh", m);
    }
    for (double tau : {0.8, 1.5}) {
        Sphere t = r;
        t.level = 4;
        t.tau = tau;
        row("tau", t);
    }
    Sphere k = r;
    k.level = 4;
    k.kernel = fluid::DeltaKernel::peskin4;
    row("kernel", k);
    Sphere two = r;
    two.level = 4;
    two.two_grids = true;
    row("grids", two);
}
