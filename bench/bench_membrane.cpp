// Membrane force evaluation on the paper's mesh (octahedron level 5: 8192 elements, 4098 nodes), on 1 and
// 2 threads. Goal (docs/performance.md): >= 10 million element evaluations per second on one core, i.e. <=
// 0.85 ms per force evaluation of the 8192 elements. Beside it, with no goal, the neo-Hookean law with
// Helfrich bending (bending.hpp, evaluated serially) and the bending alone.

#include "bench_util.hpp"

#include "capsim/membrane/fem.hpp"
#include "capsim/membrane/mesh.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <omp.h>
#include <string_view>
#include <vector>

namespace {

using namespace capsim::membrane;

/// A smooth, non-trivial deformation: stretch along x, squeeze along z, a shear and a wobble.
std::vector<double> deformed(const TriangleMesh& mesh) {
    std::vector<double> x = mesh.nodes;
    for (std::size_t i = 0; i < mesh.node_count(); ++i) {
        double* p = &x[3 * i];
        const double px = p[0], py = p[1], pz = p[2];
        p[0] = 1.3 * px + 0.2 * pz + 0.02 * std::sin(5.0 * py);
        p[1] = 0.95 * py;
        p[2] = 0.8 * pz + 0.02 * std::cos(3.0 * px);
    }
    return x;
}

struct Timing {
    double median; ///< seconds per call, median over the batches
    double best;   ///< seconds per call, fastest batch (least disturbed by other load on the machine)
};

/// Wall time of one call of `evaluate` (forces into its second argument, returns an energy) over timed
/// batches of calls.
template <class Evaluate>
Timing time_calls(Evaluate&& evaluate, const std::vector<double>& x, int threads) {
    omp_set_num_threads(threads);
    std::vector<double> forces(x.size());
    double sink = 0.0;
    for (int i = 0; i < 50; ++i) { // warm caches and the thread pool
        sink += evaluate(x, forces);
    }
    constexpr int batches = 21;
    constexpr int calls = 100;
    std::vector<double> per_call;
    for (int b = 0; b < batches; ++b) {
        const auto start = std::chrono::steady_clock::now();
        for (int i = 0; i < calls; ++i) {
            sink += evaluate(x, forces);
        }
        const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
        per_call.push_back(elapsed.count() / calls);
    }
    std::sort(per_call.begin(), per_call.end());
    if (sink == 42.0) { // keeps the calls from being optimised away
        std::puts("");
    }
    return {per_call[batches / 2], per_call.front()};
}

Timing time_forces(const FiniteElementMembrane& membrane, const std::vector<double>& x, int threads) {
    return time_calls(
        [&](const std::vector<double>& at, std::vector<double>& f) { return membrane.compute_forces(at, f); },
        x, threads);
}

/// The neo-Hookean law with bending (kappa / (E a^2) = 0.0005, its value in the grid study), and the
/// bending's own add_forces, each on 1 and 2 threads.
void time_bending(const TriangleMesh& mesh, const std::vector<double>& x) {
    const BendingParameters bending{.modulus = 0.0005 * 12.0 * 12.0};
    const FiniteElementMembrane membrane(mesh, make_law("neo-hookean", {.E = 1.0}), bending);
    for (const int threads : {1, 2}) {
        const Timing with = time_forces(membrane, x, threads);
        const Timing alone = time_calls(
            [&](const std::vector<double>& at, std::vector<double>& f) {
                std::fill(f.begin(), f.end(), 0.0);
                return membrane.bending()->add_forces(at, f);
            },
            x, threads);
        std::printf("  %-11s %d thread%s: median %6.3f ms, best %6.3f ms; the bending alone median %6.3f ms, "
                    "best %6.3f ms\n",
                    "nh+bending", threads, threads == 1 ? " " : "s", 1e3 * with.median, 1e3 * with.best,
                    1e3 * alone.median, 1e3 * alone.best);
    }
    // The bending's energy and a sum over its forces to the last digit: a change meant to keep the bits
    // shows here that it did.
    std::vector<double> forces(x.size(), 0.0);
    const double energy = membrane.bending()->add_forces(x, forces);
    double weighted = 0.0;
    for (std::size_t i = 0; i < forces.size(); ++i) {
        weighted += forces[i] * static_cast<double>(i % 7 + 1);
    }
    std::printf("  bending energy %.17g, weighted force sum %.17g\n", energy, weighted);
}

} // namespace

int main(int argc, char** argv) {
    capsim::bench::goals().take_flag(argc, argv);
    const TriangleMesh mesh = make_sphere(BasePolyhedron::octahedron, 5, 12.0);
    const std::vector<double> x = deformed(mesh);
    const double elements = static_cast<double>(mesh.triangle_count());
    constexpr double goal_rate = 10e6;
    std::printf("membrane force evaluation (compute_forces): octahedron level 5, %zu elements, %zu nodes; "
                "median and best of 21 batches of 100 calls\n",
                mesh.triangle_count(), mesh.node_count());
    std::printf("goal (1 thread): >= %.0f M element evaluations/s, i.e. <= %.3f ms per evaluation\n",
                goal_rate / 1e6, 1e3 * elements / goal_rate);
    for (const char* law_name : {"neo-hookean", "skalak"}) {
        const LawParameters parameters{.E = 1.0, .C = std::string_view(law_name) == "skalak" ? 10.0 : 0.0};
        const FiniteElementMembrane membrane(mesh, make_law(law_name, parameters));
        for (const int threads : {1, 2}) {
            const Timing t = time_forces(membrane, x, threads);
            const char* verdict =
                threads == 1 ? capsim::bench::goals().verdict(elements / t.median >= goal_rate) : "";
            std::printf("  %-11s %d thread%s: median %6.3f ms = %6.2f M/s, best %6.3f ms = %6.2f M/s%s%s\n",
                        law_name, threads, threads == 1 ? " " : "s", 1e3 * t.median,
                        elements / t.median / 1e6, 1e3 * t.best, elements / t.best / 1e6,
                        threads == 1 ? "   goal " : "", verdict);
        }
    }
    time_bending(mesh, x);
    return capsim::bench::goals().finish();
}
