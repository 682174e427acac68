// The coupled step against the number of capsules: ./capsim run of one box on one grid (a/dx = 8, a 12 a
// box: 96^3 nodes, the same lattice for every count) holding 1, 8 and 64 spheres of 642 nodes (icosahedron,
// level 3), each run cut to a fixed number of steps, from its timing.txt. Printed per coupling step: the
// membrane, the coupler (its own work: the contact between capsules, the node update, the diagnostics),
// the fluid's immersed boundary and lattice, and the exchange wait; then per capsule what grows with the
// count, (t(N) - t_lattice) / N of the whole step and each part over N, and the marginal cost of one more
// capsule between 8 and 64. t_lattice, the fixed cost, is the lattice of the one-capsule run: the lattice's
// own time grows with the count too, since only the rows the stencils reach pay for the forcing (one
// capsule reaches a few percent of them, 64 about half), and that growth is the capsules' cost.
//
// The capsules sit on a regular cubic lattice of centres 3 a apart (1: the box's centre; 8: 2 x 2 x 2; 64:
// 4 x 4 x 4, which fills the periodic x and y at that spacing), not where the suspension generator draws
// them: every capsule then has the same neighbours at every count, no pair comes within the contact's reach
// during the run (so the contact costs its search alone, not the accidents of one random draw), and the
// counts are exact rather than rounded from a volume fraction.
//
// The diagnostics are written only at the first and the last step (output.diagnostics_every above the
// steps): a row computes each capsule's figures and the overlap of every pair of capsules with winding
// numbers, all in the coupler's time, and at the default every 20 steps that would be measured with the
// rest. What the rows cost is measured apart: one more run of the 64 capsules with the default rows, and
// the overlap count alone in this process, beside the contact's.
//
// Goal: the cost per capsule beyond the fixed lattice stays flat, the 64 capsules' within 1.5 x the 8's.
// Each count runs twice (rounds); the faster run of the two gives its figures, the other having more likely
// shared the cores with other work (the load before each run is printed).

#include "bench_util.hpp"
#include "capsim_runs.hpp"

#include "capsim/membrane/contact.hpp"
#include "capsim/membrane/mesh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <malloc.h>
#include <optional>
#include <sstream>
#include <string>
#include <unistd.h>
#include <utility>
#include <vector>

namespace {

namespace fs = std::filesystem;

constexpr int radius = 8;       // a / dx
constexpr int box = 12;         // in units of a: 96^3 lattice nodes
constexpr double spacing = 3.0; // between centres, in units of a: a gap of 1 a = 8 dx between surfaces
constexpr int mesh_level = 3;   // icosahedron: 642 nodes
constexpr int counts[] = {1, 8, 64};
constexpr int rounds = 2;
constexpr double goal_factor = 1.5;
constexpr int no_rows = 1000000000; // output.diagnostics_every: rows at the first and the last step only
constexpr int default_rows = 20;    // output.diagnostics_every's default

/// Centres in units of a from the box's centre: a cube of `count` = side^3 centres `spacing` apart.
std::vector<std::array<double, 3>> centres(int count) {
    const int side = static_cast<int>(std::lround(std::cbrt(count)));
    std::vector<std::array<double, 3>> out;
    for (int i = 0; i < side; ++i) {
        for (int j = 0; j < side; ++j) {
            for (int k = 0; k < side; ++k) {
                const auto at = [side](int m) { return (m - (side - 1) / 2.0) * spacing; };
                out.push_back({at(i), at(j), at(k)});
            }
        }
    }
    return out;
}

std::string case_text(int count, int steps, int diagnostics_every) {
    const double shear_rate = 0.1 * (1.0 / 6.0) / (radius * radius); // Re nu / a^2, Re = 0.1, tau = 1
    std::ostringstream s;
    s.precision(17);
    s << "[capsule]\nshape = \"sphere\"\nlaw = \"neo-hookean\"\nG = 0.05\nmesh_base = \"icosahedron\"\n"
      << "mesh_level = " << mesh_level << "\n\n[flow]\nRe = 0.1\nkt_end = " << steps * shear_rate
      << "\nbox = " << box << "\n\n[numerics]\nradius = " << radius
      << "\ntau = 1.0\nrefinement = \"none\"\n\n"
      << "[output]\ndiagnostics_every = " << diagnostics_every
      << "\nflush_every = 1000000000\nsurface_every_kt = 0\n"
      << "fluid_every_kt = 0\ncheckpoint_every_kt = 0\n\n"
      // No exchange.h5: its writes would be the coupler's time, and grow with the nodes.
      << "[record]\nenabled = false\n";
    for (const auto& c : centres(count)) {
        s << "\n[[capsules]]\ncentre = [" << c[0] << ", " << c[1] << ", " << c[2] << "]\n";
    }
    return s.str();
}

using capsim::bench::StepSplit;

/// ./capsim run of `count` capsules for `steps` steps in `dir`: its split, or nothing when it failed.
std::optional<StepSplit> run_case(int count, int steps, const fs::path& dir, int diagnostics_every) {
    fs::create_directories(dir);
    const fs::path case_file = dir / ("capsules-" + std::to_string(count) + ".toml");
    std::ofstream(case_file) << case_text(count, steps, diagnostics_every);
    return capsim::bench::parse_split(capsim::bench::run_timing(case_file, dir));
}

/// The nodes of `count` capsules in lattice units, as the coupler places them, and each node's capsule.
struct Nodes {
    std::vector<double> x;
    std::vector<std::int32_t> ids;
    capsim::membrane::TriangleMesh mesh;
};

Nodes place_nodes(int count) {
    Nodes nodes;
    nodes.mesh = capsim::membrane::make_sphere(capsim::membrane::BasePolyhedron::icosahedron, mesh_level,
                                               static_cast<double>(radius));
    const double middle = box * radius / 2.0;
    std::int32_t id = 0;
    for (const auto& c : centres(count)) {
        for (std::size_t i = 0; i < nodes.mesh.nodes.size(); ++i) {
            nodes.x.push_back(middle + c[i % 3] * radius + nodes.mesh.nodes[i]);
        }
        nodes.ids.insert(nodes.ids.end(), nodes.mesh.node_count(), id++);
    }
    return nodes;
}

/// ms per call of the coupler's contact on `nodes` (median of 15), and what the last call found.
std::pair<double, capsim::membrane::ContactStats> time_contact(const Nodes& nodes) {
    capsim::membrane::ContactParameters p; // the case's defaults: r_c = 1, walls, periodic x and y
    p.cutoff = 1.0;
    p.strength = 0.1;
    p.walls = true;
    p.z_upper = p.period_x = p.period_y = box * radius;
    std::vector<double> forces(nodes.x.size(), 0.0);
    std::vector<double> ms;
    capsim::membrane::ContactStats stats;
    for (int r = 0; r < 15; ++r) {
        const double t0 = capsim::bench::now();
        stats = capsim::membrane::add_contact_forces(nodes.x, nodes.ids, p, forces);
        ms.push_back((capsim::bench::now() - t0) * 1e3);
    }
    return {capsim::bench::median(ms), stats};
}

/// ms per overlap count of a diagnostics row on `count` capsules (median of 3).
double time_overlap(const Nodes& nodes, int count) {
    std::vector<capsim::membrane::CapsuleSurface> surfaces;
    const std::size_t per = 3 * nodes.mesh.node_count();
    for (int c = 0; c < count; ++c) {
        surfaces.push_back({std::span<const double>(nodes.x).subspan(c * per, per), nodes.mesh.triangles});
    }
    std::vector<double> ms;
    for (int r = 0; r < 3; ++r) {
        const double t0 = capsim::bench::now();
        capsim::membrane::nodes_inside_other_capsules(surfaces);
        ms.push_back((capsim::bench::now() - t0) * 1e3);
    }
    return capsim::bench::median(ms);
}

/// In this process, on the nodes of each count: the contact per call and its candidate pairs per node, and
/// a diagnostics row's overlap count. Then the contact again with the allocator keeping the pages it frees,
/// the figure that matches the coupler's: each call allocates its bins (up to 8N + 27, in two arrays of 8
/// bytes a bin) afresh, and where freed pages go back to the system (here, a process that has allocated
/// little else) their page faults cost as much as the search on this VM, where the coupler's heap keeps
/// them (perf counted a few page faults in its steps).
void contact_alone(std::initializer_list<int> counts_alone) {
    std::vector<double> fresh;
    for (const int count : counts_alone) {
        const Nodes nodes = place_nodes(count);
        const auto [ms, stats] = time_contact(nodes);
        fresh.push_back(ms);
        const double n = static_cast<double>(nodes.ids.size());
        std::printf("  %2d capsules: contact %.3f ms per step (%.3f us per node, %.1f candidate pairs per "
                    "node, %lld pairs acting); a diagnostics row's overlap count %.3f ms\n",
                    count, ms, ms * 1e3 / n, static_cast<double>(stats.candidate_pairs) / n,
                    static_cast<long long>(stats.pairs), time_overlap(nodes, count));
    }
    ::mallopt(M_MMAP_THRESHOLD, 1 << 30);
    ::mallopt(M_TRIM_THRESHOLD, 1 << 30);
    std::size_t k = 0;
    for (const int count : counts_alone) {
        std::printf(
            "  %2d capsules, the freed pages kept: contact %.3f ms per step (%.3f with fresh pages)\n", count,
            time_contact(place_nodes(count)).first, fresh[k++]);
    }
}

struct Measured {
    int count = 0;
    std::optional<StepSplit> split;
    bool failed = false; // a round's run failed: its folder is kept
};

/// Every count `rounds` times, the load before each run printed; per count the faster run.
std::vector<Measured> measure(int steps, const fs::path& scratch) {
    std::vector<Measured> best;
    for (const int count : counts) {
        best.push_back({count, std::nullopt, false});
    }
    for (int r = 0; r < rounds; ++r) {
        for (Measured& m : best) {
            const std::string load = capsim::bench::load_average();
            const auto dir = scratch / ("round" + std::to_string(r) + "-" + std::to_string(m.count));
            const std::optional<StepSplit> s = run_case(m.count, steps, dir, no_rows);
            if (!s) {
                std::printf("  round %d, %2d capsules: the run failed (see %s)\n", r + 1, m.count,
                            (dir / "run.log").c_str());
                m.failed = true;
                continue;
            }
            std::printf("  round %d, %2d capsules (load before %s): %.3f ms per step\n", r + 1, m.count,
                        load.c_str(), s->total);
            if (!m.split || s->total < m.split->total) {
                m.split = s;
            }
        }
    }
    return best;
}

/// What lies beyond the fixed lattice, ms per step: the whole step less the one-capsule run's lattice.
double beyond_lattice(const StepSplit& s, double fixed_lattice) {
    return s.total - fixed_lattice;
}

void print_table(const std::vector<Measured>& measured, int nodes_per_capsule, double fixed_lattice) {
    std::printf("ms per coupling step (the faster round; the fixed lattice: the one capsule's, %.3f ms):\n"
                "%9s %7s %8s %9s %8s %9s %8s %9s %15s\n",
                fixed_lattice, "capsules", "nodes", "step", "membrane", "coupler", "imm.bdry", "lattice",
                "exchange", "beyond fixed/N");
    for (const Measured& m : measured) {
        if (!m.split) {
            continue;
        }
        const StepSplit& s = *m.split;
        std::printf("%9d %7d %8.3f %9.3f %8.3f %9.3f %8.3f %9.3f %15.3f\n", m.count,
                    m.count * nodes_per_capsule, s.total, s.membrane, s.coupler, s.immersed_boundary,
                    s.lattice, s.exchange, beyond_lattice(s, fixed_lattice) / m.count);
    }
    std::printf("per capsule, part / N:\n");
    for (const Measured& m : measured) {
        if (m.split) {
            const StepSplit& s = *m.split;
            const double n = m.count;
            std::printf("%9d   membrane %.3f, coupler %.3f, immersed boundary %.3f, exchange wait %.3f, "
                        "lattice beyond the fixed one %.3f ms\n",
                        m.count, s.membrane / n, s.coupler / n, s.immersed_boundary / n, s.exchange / n,
                        (s.lattice - fixed_lattice) / n);
        }
    }
}

/// One more capsule between 8 and 64 (the slope), and what stays at 8 when the slope is taken off (the
/// part beyond the fixed lattice that does not grow with the count).
void print_marginal(const StepSplit& s8, const StepSplit& s64, double fixed_lattice) {
    const auto slope = [](double a, double b) { return (b - a) / 56.0; };
    const double total = slope(s8.total, s64.total);
    std::printf("one more capsule, from 8 to 64: %.3f ms = membrane %.3f + coupler %.3f + immersed boundary "
                "%.3f + exchange wait %.3f + lattice %.3f ms; beyond the fixed lattice, what does not grow "
                "with the count: %.3f ms\n",
                total, slope(s8.membrane, s64.membrane), slope(s8.coupler, s64.coupler),
                slope(s8.immersed_boundary, s64.immersed_boundary), slope(s8.exchange, s64.exchange),
                slope(s8.lattice, s64.lattice), beyond_lattice(s8, fixed_lattice) - 8 * total);
}

/// The 64 capsules again with a diagnostics row every default_rows steps: what the rows add to the
/// coupler's time (and the membrane's, which computes the tensions for them), per step and per row. False
/// when a run failed.
bool diagnostics_cost(int steps, const fs::path& scratch, const std::optional<StepSplit>& without) {
    const std::string load = capsim::bench::load_average();
    const auto dir = scratch / "rows-64";
    const std::optional<StepSplit> with = run_case(64, steps, dir, default_rows);
    if (!with || !without) {
        std::printf("diagnostics every %d steps, 64 capsules: a run failed (see %s)\n", default_rows,
                    (dir / "run.log").c_str());
        return false;
    }
    // The rows come at every multiple of diagnostics_every and at the last step; without, at 0 and the last.
    const double rows = std::ceil(steps / static_cast<double>(default_rows)) +
                        ((steps - 1) % default_rows == 0 ? 0.0 : 1.0) - 2.0;
    std::printf("diagnostics every %d steps, 64 capsules (load before %s): %.3f ms per step, coupler %.3f "
                "ms (%.3f without), membrane %.3f ms (%.3f without): a row costs the coupler %.1f ms\n",
                default_rows, load.c_str(), with->total, with->coupler, without->coupler, with->membrane,
                without->membrane, (with->coupler - without->coupler) * steps / std::max(rows, 1.0));
    return true;
}

/// The goal: per capsule beyond the fixed lattice, 64 capsules within goal_factor of 8.
void judge(const std::vector<Measured>& measured) {
    const std::optional<StepSplit>& s1 = measured[0].split;
    const std::optional<StepSplit>& s8 = measured[1].split;
    const std::optional<StepSplit>& s64 = measured[2].split;
    if (!s1 || !s8 || !s64) {
        std::printf("goal per capsule at 64 <= %.1f x at 8: a run failed, %s\n", goal_factor,
                    capsim::bench::goals().verdict(false));
        return;
    }
    print_marginal(*s8, *s64, s1->lattice);
    const double per8 = beyond_lattice(*s8, s1->lattice) / 8;
    const double per64 = beyond_lattice(*s64, s1->lattice) / 64;
    std::printf("goal per capsule beyond the fixed lattice at 64 <= %.1f x at 8: %.3f against %.3f ms, %.2f "
                "x, %s\n",
                goal_factor, per64, per8, per64 / per8,
                capsim::bench::goals().verdict(per64 <= goal_factor * per8));
}

} // namespace

int main(int argc, char** argv) {
    std::setvbuf(stdout, nullptr, _IOLBF, 0); // each run's line as it ends, into a pipe or a file too
    capsim::bench::goals().take_flag(argc, argv);
    const int steps = argc > 1 ? std::atoi(argv[1]) : 300;
    if (steps < 10) {
        std::fprintf(stderr, "usage: bench_capsules [--require-goals] [STEPS >= 10, default 300]\n");
        return 64;
    }
    const int nodes_per_capsule = static_cast<int>(place_nodes(1).ids.size());
    std::printf(
        "bench_capsules: the coupled step against the number of capsules (%d nodes each), one grid of "
        "%d^3, a/dx = %d, %d steps per run, load average %s\n",
        nodes_per_capsule, box * radius, radius, steps, capsim::bench::load_average().c_str());
    const fs::path scratch =
        fs::temp_directory_path() / ("capsim-bench-capsules-" + std::to_string(::getpid()));
    const std::vector<Measured> measured = measure(steps, scratch);
    print_table(measured, nodes_per_capsule, measured[0].split ? measured[0].split->lattice : 0.0);
    judge(measured);
    bool all_ran = diagnostics_cost(steps, scratch, measured[2].split);
    for (const Measured& m : measured) {
        all_ran = all_ran && !m.failed;
    }
    std::printf("the coupler's contact and a diagnostics row's overlap count alone, in this process:\n");
    contact_alone({8, 64});
    if (all_ran) {
        fs::remove_all(scratch);
    } else {
        std::printf("the failed runs' folders are kept in %s\n", scratch.c_str());
    }
    std::printf("load average at the end %s\n", capsim::bench::load_average().c_str());
    return capsim::bench::goals().finish();
}
