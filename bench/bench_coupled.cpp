// The coupled step at the paper's size and beside it the bare lattice, in one run, for the default case (two
// grids, a/dx_f = 8, 2562 nodes) and the paper's sphere case (two grids, a/dx_f = 12, 4098 nodes), at 2
// threads:
//   - bare: the lattice steps alone (coarse and fine collide-stream, no interface, no forcing);
//   - fluid: the fluid participant's whole step (ShearFlowSolver::advance: stencils, spreading, both
//     blocks, the interface, interpolation) with a capsule's nodes and forces, in this process (libgomp's
//     default: threads spin a while after a region) and in one whose threads sleep at once (PASSIVE, the
//     launcher's policy for the three processes);
//   - coupled: the whole coupling step through the real three processes (./capsim run of the case cut to
//     about 2000 steps, with the paper's case file's diagnostics every 40 steps), from the run's timing.txt,
//     with its split.
// The paper's case as capsim-fluid stores it by default (single-precision populations: numerics.precision
// left to the fluid) carries the goals of docs/performance.md, each part beside its own:
// the immersed boundary <= 0.30 ms, the interface <= 0.15 ms, the coupler <= 0.10 ms and the exchange wait
// <= 0.25 ms per step, and the paper's run to kt = 8 (69,120 steps) projected from the coupled step <= 180 s.
// Beside them, as figures: the bare ZeroMQ round trip of the same bytes (bare_zeromq.hpp), measured after
// each coupled run, and the coupled step over the bare lattice (a goal no longer: three processes taking
// turns on two cores cannot reach 1.3 x). Each case in double and in single-precision populations
// (numerics.precision, docs/fluid.md), with the speed-up of single over double of each of the three.

#include "bare_futex.hpp"
#include "bare_zeromq.hpp"
#include "bench_util.hpp"
#include "capsim_runs.hpp"

#include "capsim/fluid/lattice_boltzmann.hpp"
#include "capsim/fluid/refinement.hpp"
#include "capsim/fluid/shear_flow.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>
#include <unistd.h>
#include <vector>

using namespace capsim::fluid;

namespace {

struct Case {
    const char* name;
    int radius;       // a / dx_f
    const char* mesh; // mesh_base, level
    int level;
    int nodes;
    PopulationPrecision precision;
};

constexpr int threads = 2;

double shear_rate(int radius) {
    return 0.1 * (1.0 / 6.0) / (radius * radius); // Re nu / a^2 with Re = 0.1, tau = 1
}

ShearFlowConfig fluid_config(const Case& c) {
    ShearFlowConfig f;
    f.nx = f.ny = f.nz = 10 * c.radius;
    f.tau = 1.0;
    f.shear_rate = shear_rate(c.radius);
    f.threads = threads;
    f.precision = c.precision;
    f.refinement =
        RefinementBox{{3 * c.radius, 3 * c.radius, 3 * c.radius}, {7 * c.radius, 7 * c.radius, 7 * c.radius}};
    return f;
}

/// ms per fine step of the two blocks' bare collide-stream (a coarse step every other fine step).
double bare_step(const Case& c) {
    const int n = 10 * c.radius;
    const double U = shear_rate(c.radius) * n / 2.0;
    TwoLevelLattice lattice({{n / 2, n / 2, n / 2}, {0, 0, 0}, 2.0}, shear_faces({-U, 0, 0}, {U, 0, 0}), 1.0,
                            *fluid_config(c).refinement, threads, c.precision);
    lattice.initialize([](const std::array<double, 3>&) { return FlowState{}; });
    std::vector<double> rounds;
    for (int r = 0; r < 3; ++r) {
        const double t0 = capsim::bench::now();
        for (int s = 0; s < 200; s += 2) {
            collide_stream(lattice.coarse(), false);
            collide_stream(lattice.fine(), false);
            collide_stream(lattice.fine(), false);
        }
        rounds.push_back((capsim::bench::now() - t0) / 200 * 1e3);
    }
    return capsim::bench::median(rounds);
}

/// The fluid participant's whole step: ms per step, and its split (ShearFlowSolver::last_step_times) in ms,
/// to set beside the split of the same step inside the coupled run.
struct FluidStep {
    double ms = 0.0;
    FluidStepTimes split;
};

FluidStep fluid_step(const Case& c) {
    ShearFlowSolver solver(fluid_config(c));
    std::vector<double> X, F;
    capsim::bench::sphere_nodes(c.nodes, 5.0 * c.radius, c.radius, X, F);
    std::vector<double> U(X.size(), 0.0);
    for (int s = 0; s < 20; ++s) {
        solver.advance(X, F, U);
    }
    constexpr int steps = 200;
    FluidStep result;
    const double t0 = capsim::bench::now();
    for (int s = 0; s < steps; ++s) {
        solver.advance(X, F, U);
        const FluidStepTimes& t = solver.last_step_times();
        result.split.immersed_boundary += t.immersed_boundary * 1e3 / steps;
        result.split.lattice += t.lattice * 1e3 / steps;
        result.split.interface += t.interface * 1e3 / steps;
    }
    result.ms = (capsim::bench::now() - t0) / steps * 1e3;
    return result;
}

/// The coupled run's timing.txt line, or "" when the run failed. `environment` goes before the launcher's
/// command (the OpenMP wait policy of the processes); `numerics` goes into the case's [numerics] table,
/// `tables` after its last one.
std::string coupled_run(const Case& c, const std::filesystem::path& dir, const std::string& environment = "",
                        const std::string& numerics = "", const std::string& tables = "") {
    // The paper's case file writes a diagnostics row every 40 steps (cases/two-grids/sphere-nh-G0.05.toml);
    // no snapshots: a whole run spreads its few over 69,120 steps, these 2000 would carry the last step's
    // blocks (0.3 s, bench_io) as 0.15 ms a step of the coupler's.
    std::filesystem::create_directories(dir);
    const double k = shear_rate(c.radius);
    const double kt_end = 2000 * k; // about 2000 coupling steps
    const auto case_file = dir / (std::string(c.name) + ".toml");
    std::ofstream(case_file)
        << "[capsule]\nshape = \"sphere\"\nlaw = \"neo-hookean\"\nG = 0.05\nmesh_base = \"" << c.mesh
        << "\"\nmesh_level = " << c.level << "\n\n[flow]\nRe = 0.1\nkt_end = " << kt_end
        << "\nbox = 10\n\n[numerics]\nradius = " << c.radius
        << "\ntau = 1.0\nrefinement = [3, 7]\nprecision = \"" << population_precision_name(c.precision)
        << "\"\n"
        << numerics
        << "\n[output]\ndiagnostics_every = 40\n"
           "flush_every = 1000\nsurface_every_kt = 0\nfluid_every_kt = 0\n"
           // Not the first 100 steps in exchange.h5 (the default): writing them costs about 0.7 s once per
           // run, which a run of 70,000 steps spreads thinly but these 2000 steps would carry as 0.35 ms
           // each.
           "\n[record]\nfirst = 0\n"
        << tables;
    return capsim::bench::run_timing(case_file, dir, environment);
}

/// ms per bare ZeroMQ round trip of a step's bytes for `nodes` nodes (median of 1000), between this program
/// and a copy of it run as the echo.
double bare_round_trip(const std::filesystem::path& dir, int nodes) {
    std::filesystem::create_directories(dir);
    const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
    return 1e3 *
           capsim::bench::median(capsim::bench::bare_round_trips(
               self.c_str(), "ipc://" + (dir / "bare.sock").string(), static_cast<std::size_t>(nodes), 1000));
}

constexpr auto dp = PopulationPrecision::double_precision;
constexpr auto sp = PopulationPrecision::single_precision;
constexpr Case cases[] = {{"default", 8, "icosahedron", 4, 2562, dp},
                          {"default-single", 8, "icosahedron", 4, 2562, sp},
                          {"paper", 12, "octahedron", 5, 4098, dp},
                          {"paper-single", 12, "octahedron", 5, 4098, sp}};

/// fluid_step(cases[index]) in a process of its own under the launcher's OpenMP policy, PASSIVE (threads
/// sleep as soon as a region ends), which libgomp reads when a process starts: this program run with
/// --fluid-step INDEX. -1 when that failed.
double fluid_step_passive(int index) {
    const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
    const std::string command =
        "OMP_WAIT_POLICY=PASSIVE '" + self + "' --fluid-step " + std::to_string(index);
    double ms = -1;
    if (FILE* pipe = popen(command.c_str(), "r")) {
        if (std::fscanf(pipe, "%lf", &ms) != 1) {
            ms = -1;
        }
        pclose(pipe);
    }
    return ms;
}

constexpr int paper_index = 3;
static_assert(
    cases[paper_index].radius == 12 && cases[paper_index].precision == sp,
    "the goals are the paper's case's, in capsim-fluid's own storage (protocol::capsim_fluid_precision)");
constexpr double paper_steps = 69120; // kt = 8 at k = Re nu / a^2 = 0.1 (1/6) / 144

/// The goals of the paper's case, each part of its coupled step beside its own (docs/performance.md,
/// "bench_coupled"), from `split`, a run whose fluid does not work ahead (working ahead, part of the fluid's
/// step is done beside the membrane's, and what is left of it is waited for as exchange); and the whole run
/// to kt = 8 projected from `as_run`, the step of the case as it runs by default.
void paper_goals(const capsim::bench::StepSplit& split, const capsim::bench::StepSplit& as_run) {
    auto& goals = capsim::bench::goals();
    const struct {
        const char* part;
        double ms, goal;
    } parts[] = {{"immersed boundary", split.immersed_boundary, 0.30},
                 {"interface", split.interface, 0.15},
                 {"coupler", split.coupler, 0.10},
                 {"exchange wait (both exchanges)", split.exchange, 0.25}};
    for (const auto& p : parts) {
        std::printf("  goal %-31s <= %.2f ms per step: %.3f ms, %s\n", p.part, p.goal, p.ms,
                    goals.verdict(p.ms <= p.goal));
    }
    const double projected = paper_steps * as_run.total / 1e3;
    std::printf(
        "  goal the paper's case to kt 8 (%.0f steps) <= 180 s: projected %.0f s from the default's step "
        "(%.3f ms, the fluid working ahead; %.3f ms not), %s; the snapshots and recorded steps of a whole "
        "run are not in it (bench_io prices them)\n",
        paper_steps, projected, as_run.total, split.total, goals.verdict(projected <= 180.0));
}

} // namespace

// The measurements in the order they are printed, each a few lines: long because it is the list of them.
int main(int argc, char** argv) {
    capsim::bench::goals().take_flag(argc, argv);
    if (argc == 3 && std::string(argv[1]) == "--bare-echo") {
        return capsim::bench::bare_echo(argv[2]);
    }
    if (argc == 3 && std::string(argv[1]) == "--fluid-step") {
        std::printf("%.6f\n", fluid_step(cases[std::stoi(argv[2])]).ms);
        return 0;
    }
    std::printf("bench_coupled: the coupled step against the bare lattice, %d threads, load average %s\n",
                threads, capsim::bench::load_average().c_str());
    double last_double[3] = {0, 0, 0}; // bare, fluid, coupled of the double run of the same case
    const auto scratch =
        std::filesystem::temp_directory_path() / ("capsim-bench-coupled-" + std::to_string(::getpid()));
    for (int index = 0; index < static_cast<int>(std::size(cases)); ++index) {
        const Case& c = cases[index];
        const ShearFlowConfig f = fluid_config(c);
        const int n = f.nx;
        const int fine = 4 * c.radius - 1;
        const double updates =
            static_cast<double>(fine) * fine * fine + (n / 2.0) * (n / 2.0) * (n / 2.0) / 2.0;
        const double bare = bare_step(c);
        const FluidStep alone = fluid_step(c);
        const double fluid = alone.ms;
        const double fluid_passive = fluid_step_passive(index);
        // Each part alone in the step: the fluid does not work ahead here (the default does, on two grids).
        const std::string timing = coupled_run(c, scratch / c.name, "", "fluid_works_ahead = false\n");
        const std::optional<capsim::bench::StepSplit> split = capsim::bench::parse_split(timing);
        if (!split) {
            std::printf("%s: the coupled run failed (see %s)\n", c.name,
                        (scratch / c.name / "run.log").c_str());
            continue;
        }
        const double coupled = split->total;
        const double round_trip = bare_round_trip(scratch / (std::string(c.name) + "-bare"), c.nodes);
        if (c.precision == dp) {
            last_double[0] = bare;
            last_double[1] = fluid;
            last_double[2] = coupled;
        }
        std::printf(
            "%s (a/dx_f = %d, %d nodes, %.0f node updates per step): bare lattice %.3f ms (%.1f MLUPS); "
            "fluid participant %.3f ms (%.1f MLUPS, %.2f x bare; immersed boundary %.3f + lattice %.3f + "
            "interface %.3f ms; %.3f ms with its threads PASSIVE, as the launcher starts it); coupled %.3f "
            "ms "
            "(%.1f MLUPS)\n  %s\n",
            c.name, c.radius, c.nodes, updates, bare, updates / bare / 1e3, fluid, updates / fluid / 1e3,
            fluid / bare, alone.split.immersed_boundary, alone.split.lattice, alone.split.interface,
            fluid_passive, coupled, updates / coupled / 1e3, timing.c_str());
        const double exchange = split->exchange / 2; // two exchanges per step: membrane, fluid
        std::printf(
            "  coupled over the bare lattice %.2f x; exchange wait %.3f ms per exchange against %.3f ms "
            "for a bare ZeroMQ round trip of the same bytes between two idle processes, measured now\n",
            coupled / bare, exchange, round_trip);
        if (index == paper_index) {
            const std::string default_timing = coupled_run(c, scratch / "paper-default");
            const std::optional<capsim::bench::StepSplit> as_run = capsim::bench::parse_split(default_timing);
            std::printf("  as it runs by default (the fluid working ahead, the membrane on one thread): %s\n",
                        default_timing.empty() ? "the run failed" : default_timing.c_str());
            paper_goals(*split, as_run ? *as_run : *split);
            // What the passing alone costs: four one-way messages a step, each through two I/O threads.
            const double zeromq = bare_round_trip(scratch / "bare-small", 1);
            const double futex = 1e3 * capsim::bench::median(capsim::bench::bare_futex_round_trips(2000));
            std::printf(
                "  the passing alone, measured now: a ZeroMQ round trip of 48 bytes %.3f ms (two a step: "
                "%.3f ms), a futex round trip through shared memory %.3f ms\n",
                zeromq, 2 * zeromq, futex);
        }
        if (c.precision == sp && last_double[2] > 0) {
            std::printf(
                "  single over double: bare %.2f x, fluid participant %.2f x, coupled %.2f x faster\n",
                last_double[0] / bare, last_double[1] / fluid, last_double[2] / coupled);
        }
    }
    // The processes take turns on the cores. OpenMP threads that sleep at once when a parallel region ends
    // (PASSIVE, the launcher's default) leave the cores to the other processes, but each of the fluid's many
    // regions per step then pays a wake-up; threads that spin a while first (GOMP_SPINCOUNT iterations, then
    // sleep) catch the next region of the same step. The default case's coupled step under each policy:
    std::printf("OpenMP wait policy of the three processes, default case, coupled step:\n");
    const std::pair<const char*, const char*> policies[] = {
        {"PASSIVE (the launcher's default)", "OMP_WAIT_POLICY=PASSIVE"},
        {"spin 10^4, then sleep", "OMP_WAIT_POLICY=ACTIVE GOMP_SPINCOUNT=10000"},
        {"spin 10^5, then sleep", "OMP_WAIT_POLICY=ACTIVE GOMP_SPINCOUNT=100000"},
        {"spin 10^6, then sleep", "OMP_WAIT_POLICY=ACTIVE GOMP_SPINCOUNT=1000000"}};
    int k = 0;
    for (const auto& [what, environment] : policies) {
        const std::string timing =
            coupled_run(cases[0], scratch / ("policy-" + std::to_string(k++)), environment);
        std::printf("  %-34s %s\n", what, timing.empty() ? "the run failed" : timing.c_str());
    }
    // The data path and the threads of each process, paper case (as the goals'), coupled step. The step
    // arrays through shared segments (the default over ipc) or inside the ZeroMQ messages; the steps whole
    // through the segment, rung by its futex doorbell (the default), or their headers over ZeroMQ; the fluid
    // doing the coarse step and the interface pass of its even steps while it waits (the default on two
    // grids, with the membrane then on one thread), or not, or with the membrane on two; the fluid's threads
    // spinning a while before they sleep (only the fluid's: the first section above spins all three
    // processes' threads, and the membrane's then take the fluid's cores).
    std::printf("Data path and threads, paper case, coupled step:\n");
    const std::string fluid_program = CAPSIM_BENCH_BUILD_DIR "/bin/capsim-fluid";
    const std::tuple<const char*, std::string, std::string> layouts[] = {
        {"arrays inside the messages", "", "[transport]\nshared_memory = false\n"},
        {"shared memory, no doorbell", "", "[transport]\ndoorbell = false\n"},
        {"doorbell, no work ahead", "fluid_works_ahead = false\n", ""},
        {"work ahead, membrane 2 threads", "membrane_threads = 2\n", ""},
        {"the default (ahead, membrane 1)", "", ""},
        {"as the default, fluid spins 10^5", "",
         "[fluid]\ncommand = \"/usr/bin/env OMP_WAIT_POLICY=ACTIVE GOMP_SPINCOUNT=100000 " + fluid_program +
             "\"\n"}};
    for (const auto& [what, numerics, tables] : layouts) {
        const std::string timing = coupled_run(
            cases[paper_index], scratch / ("layout-" + std::to_string(k++)), "", numerics, tables);
        std::printf("  %-34s %s\n", what, timing.empty() ? "the run failed" : timing.c_str());
    }
    std::filesystem::remove_all(scratch);
    std::printf("load average at the end %s\n", capsim::bench::load_average().c_str());
    return capsim::bench::goals().finish();
}
