// Lattice Boltzmann throughput against the memory roofline (docs/performance.md).
//
// For periodic boxes of 64^3 and 128^3, the paper's block sizes (60^3 coarse, 48^3 fine) and a box that fits
// in cache (32^3: the kernel's rate without the memory), at 1 and 2
// threads, it measures million lattice updates per second (MLUPS) of collide_stream and compares them with
// a STREAM-like copy bandwidth measured in the same run:
//   roofline ratio = MLUPS * bytes moved per update / copy bandwidth.
// Bytes per update: 19 populations read + 19 written (8 bytes each) = 304 for the bare step; the step the
// solver runs also reads the force density (3 doubles) and writes the velocity (3 doubles): 352.
// Goal: ratio >= 0.8 at 2 threads.
//
// Beside the kernel, the memory access alone (no arithmetic) of the two-set pull and of the in-place AA
// pattern, and what the goal asks of each thread against what one thread does in cache and from memory
// (the kernel runs no faster in cache than from memory; docs/performance.md).
//
// `bench_lbm ghost-layer` runs only the last part: the kernel's periodic wrap against a ghost layer.
//
// Single-precision populations (docs/fluid.md): the same steps with the populations stored as floats
// (152 bytes per bare update, 200 for the solver's step), in the same run, as MLUPS, roofline ratio and the
// speed-up over double.

#include "bench_util.hpp"
#include "copy_bandwidth.hpp"

#include "capsim/fluid/block.hpp"
#include "capsim/fluid/ghost_fill.hpp"
#include "capsim/fluid/lattice.hpp"
#include "capsim/fluid/lattice_boltzmann.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <omp.h>
#include <string>
#include <vector>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

using namespace capsim::fluid;

namespace {

using capsim::bench::copy_bandwidth;
using capsim::bench::load_average;
using capsim::bench::now;

constexpr int in_cache_size = 32;

/// MLUPS of `call`, which updates `updates` nodes each time: after `warm_up` calls (pages mapped, caches and
/// TLB in steady state), calls are timed until at least `calls` of them and 0.25 s have passed.
template <class Call>
double timed_mlups(double updates, int warm_up, int calls, Call call) {
    for (int w = 0; w < warm_up; ++w) {
        call();
    }
    int done = 0;
    const double t0 = now();
    double t = t0;
    while (done < calls || t - t0 < 0.25) {
        call();
        ++done;
        t = now();
    }
    return updates * done / (t - t0) / 1e6;
}

/// MLUPS of collide_stream on the block (with the force and velocity arrays when `coupled`), whose
/// populations are stored as Real.
template <class Real = double>
double measure(Block& block, bool coupled, bool streaming) {
    CollideStreamArraysOf<Real> arrays;
    arrays.population_stride = block.population_stride();
    arrays.population_row = block.population_row();
    arrays.force = coupled ? block.force().data() : nullptr;
    arrays.velocity = coupled ? block.velocity().data() : nullptr;
    KernelOptions options;
    options.threads = block.threads();
    options.streaming_stores = streaming;
    const auto step = [&] {
        arrays.source = block.population_array<Real>();
        arrays.destination = block.scratch_population_array<Real>();
        collide_stream(block.geometry(), block.faces(), block.tau(), arrays, options);
        block.swap_populations();
    };
    return timed_mlups(static_cast<double>(block.cells()), 2, 3, step);
}

/// The lattice Boltzmann step's memory access without its arithmetic: every population array is copied
/// from the source set, shifted by -e_i like the pull, into the destination set with non-temporal stores
/// (304 bytes per node). Its rate is the ceiling of the 19-in, 19-out stream pattern on this machine.
double pull_copy_mlups(Block& block) {
    const auto& g = block.geometry();
    const int ny = g.extent[1];
    const int nz = g.extent[2];
    const int prow = block.population_row();
    const std::int64_t stride = block.population_stride();
    const auto sweep = [&] {
        const double* src = block.population_array<double>();
        double* dst = block.scratch_population_array<double>();
#pragma omp parallel for schedule(static) num_threads(block.threads())
        for (std::int64_t r = 0; r < static_cast<std::int64_t>(ny) * nz; ++r) {
            const int j = static_cast<int>(r % ny);
            const int k = static_cast<int>(r / ny);
            for (int q = 0; q < 19; ++q) {
                const int js = (j - d3q19::e[q][1] + ny) % ny;
                const int ks = (k - d3q19::e[q][2] + nz) % nz;
                const double* s =
                    src + q * stride + (js + static_cast<std::int64_t>(ny) * ks) * prow - d3q19::e[q][0];
                double* d = dst + q * stride + r * prow;
                for (int i = 0; i < prow; i += 8) {
                    // the kernel's software prefetch (4 KiB ahead), so that this is a fair ceiling
                    __builtin_prefetch(
                        reinterpret_cast<const void*>(reinterpret_cast<std::uintptr_t>(s + i) + 4096), 0, 0);
#if defined(__AVX512F__)
                    _mm512_stream_pd(d + i, _mm512_loadu_pd(s + i));
#else
                    std::memcpy(d + i, s + i, 8 * sizeof(double));
#endif
                }
            }
        }
        block.swap_populations();
    };
    return timed_mlups(static_cast<double>(block.cells()), 1, 3, sweep);
}

/// The memory access of the AA pattern (Bailey et al. 2009) without its arithmetic, for comparison with the
/// two-set pull above: one population set, updated in place. An even step reads and writes each node's own 19
/// values (stream q at the node); an odd step reads and writes, for each node x, stream q at x + e_q (the
/// values its neighbours left for it and it leaves for them). Each value is read once and written back once
/// per step, to a line just read (no read for ownership): 304 bytes per update, as for the pull. Rows of
/// nodes are split among the threads as in the kernel; every line belongs to one node row, so the threads
/// share none. Returns MLUPS over pairs of even and odd steps.
double aa_pattern_mlups(Block& block) {
    const auto& g = block.geometry();
    const int ny = g.extent[1];
    const int nz = g.extent[2];
    const int prow = block.population_row();
    const std::int64_t stride = block.population_stride();
    double* const a = block.population_array<double>();
    const auto sweep = [&](bool odd) {
#pragma omp parallel num_threads(block.threads())
        {
            std::vector<double> buffer(static_cast<std::size_t>(19) * prow + 8);
#pragma omp for schedule(static)
            for (std::int64_t r = 0; r < static_cast<std::int64_t>(ny) * nz; ++r) {
                const int j = static_cast<int>(r % ny);
                const int k = static_cast<int>(r / ny);
                double* at[19];
                for (int q = 0; q < 19; ++q) {
                    const int sx = odd ? d3q19::e[q][0] : 0;
                    const int js = odd ? (j + d3q19::e[q][1] + ny) % ny : j;
                    const int ks = odd ? (k + d3q19::e[q][2] + nz) % nz : k;
                    // The x-shift reaches one value into the neighbouring row's padding or end, as the pull
                    // does; a pattern without arithmetic writes back what it read, so nothing changes.
                    at[q] = a + q * stride + (js + static_cast<std::int64_t>(ny) * ks) * prow + sx;
                }
                for (int q = 0; q < 19; ++q) {
                    double* b = buffer.data() + q * prow;
                    for (int i = 0; i < prow; i += 8) {
                        __builtin_prefetch(
                            reinterpret_cast<const void*>(reinterpret_cast<std::uintptr_t>(at[q] + i) + 4096),
                            1, 0);
                        std::memcpy(b + i, at[q] + i, 8 * sizeof(double));
                    }
                }
                for (int q = 0; q < 19; ++q) {
                    std::memcpy(at[q], buffer.data() + q * prow,
                                sizeof(double) * static_cast<std::size_t>(prow));
                }
            }
        }
    };
    return timed_mlups(2.0 * static_cast<double>(block.cells()), 1, 2, [&] {
        sweep(false);
        sweep(true);
    });
}

} // namespace

/// The periodic wrap of the kernel's gather against the same box as a ghost layer (ghost_fill.hpp,
/// PeriodicLayout::ghost_layer: a block one node longer on each side of every axis, its faces filled by a
/// copy of the 5 inward populations before each step), for the solver's step at 48^3 (the paper's fine
/// block) on 2 threads, in alternating rounds; MLUPS counted over the 48^3 owned nodes in both. This
/// decided that the lattice keeps the in-kernel wrap (docs/performance.md).
void ghost_layer_comparison() {
    const int n = 48;
    const int threads = std::min(2, omp_get_max_threads());
    const auto flow = [](const std::array<double, 3>& x) {
        FlowState s;
        s.velocity = {0.01 * std::sin(0.1 * x[2]), 0.0, 0.005 * std::cos(0.1 * x[0])};
        return s;
    };
    Block wrapped(BlockGeometry{{n, n, n}, {0, 0, 0}, 1.0}, periodic_faces(), 0.8, threads);
    BlockFaces ghost_faces;
    for (Face& f : ghost_faces) {
        f.kind = FaceKind::interface;
    }
    Block ghosted(BlockGeometry{{n + 2, n + 2, n + 2}, {-1, -1, -1}, 1.0}, ghost_faces, 0.8, threads);
    std::vector<PeriodicFill> fills;
    FaceFills face_fills{};
    for (int f = 0; f < 6; ++f) {
        fills.emplace_back(static_cast<FaceSide>(f), PeriodicLayout::ghost_layer);
    }
    for (int f = 0; f < 6; ++f) {
        face_fills[f] = &fills[f];
    }
    for (Block* b : {&wrapped, &ghosted}) {
        initialize_flow(*b, flow);
        std::fill(b->force().begin(), b->force().end(), 1e-7);
    }
    const double owned = static_cast<double>(n) * n * n;
    double best[3] = {0, 0, 0}; // in-kernel step, ghost fill + step, the ghost fill alone
    std::printf(
        "\nThe periodic wrap in the kernel's gather against a ghost layer (48^3, %d threads, solver's "
        "step, MLUPS of the owned nodes; load average %s):\n",
        threads, load_average().c_str());
    for (int round = 0; round < 5; ++round) {
        const double a = timed_mlups(owned, 2, 3, [&] { collide_stream(wrapped, true); });
        const double b = timed_mlups(owned, 2, 3, [&] {
            fill_before_step(face_fills, ghosted);
            collide_stream(ghosted, true);
        });
        const double c = timed_mlups(owned, 2, 3, [&] { fill_before_step(face_fills, ghosted); });
        std::printf(
            "  round %d: in the kernel %.1f, ghost layer %.1f (%+.1f%% time per step), the fill alone "
            "%.1f%% of the in-kernel step\n",
            round, a, b, 100.0 * (a / b - 1.0), 100.0 * a / c);
        best[0] = std::max(best[0], a);
        best[1] = std::max(best[1], b);
        best[2] = std::max(best[2], c);
    }
    std::printf(
        "best: in the kernel %.1f MLUPS, ghost layer %.1f MLUPS: the ghost layer takes %+.1f%% time per "
        "step, its fill alone %.1f%%; load average %s\n",
        best[0], best[1], 100.0 * (best[0] / best[1] - 1.0), 100.0 * best[0] / best[2],
        load_average().c_str());
}

// The measurements in the order they are printed, each a few lines: long because it is the list of them.
int main(int argc, char** argv) {
    capsim::bench::goals().take_flag(argc, argv);
    if (argc > 1 && std::string(argv[1]) == "ghost-layer") {
        ghost_layer_comparison();
        return 0;
    }
    std::printf("bench_lbm: D3Q19 collide_stream (pull scheme, Guo forcing) against the copy bandwidth\n");
    std::printf("load average at start: %s (other work on the machine lowers every figure)\n",
                load_average().c_str());
    const int max_threads = std::min(2, omp_get_max_threads());
    // 32^3 (10 MB in both sets) is the box that stays in the host's last-level cache: its rate is the
    // kernel's own, without the memory; it is left out of the goal, which is about the memory roofline.
    const int sizes[] = {64, 128, 60, 48, in_cache_size};
    struct Case {
        int size = 0;
        int threads = 1;
        std::unique_ptr<Block> block;
        bool default_streaming = true;
        double mlups[2][2] = {{0, 0}, {0, 0}}; // [streaming][coupled], best over the rounds
        double pull_copy = 0.0;                // MLUPS of the access pattern alone
        double aa_pattern = 0.0;               // MLUPS of the AA pattern's access alone
        std::unique_ptr<Block> single;         // the same block with single-precision populations
        bool single_streaming = true;
        double single_mlups[2] = {0, 0}; // [coupled], with the solver's choice of stores
    };
    std::vector<Case> cases;
    for (const int size : sizes) {
        for (int t = 1; t <= max_threads; ++t) {
            const auto make = [&](PopulationPrecision precision) {
                auto block = std::make_unique<Block>(BlockGeometry{{size, size, size}, {0, 0, 0}, 1.0},
                                                     periodic_faces(), 0.8, t, precision);
                initialize_flow(*block, [](const std::array<double, 3>& x) {
                    FlowState s;
                    s.velocity = {0.01 * std::sin(0.1 * x[2]), 0.0, 0.005 * std::cos(0.1 * x[0])};
                    return s;
                });
                std::fill(block->force().begin(), block->force().end(), 1e-7);
                return block;
            };
            Case c;
            c.size = size;
            c.threads = t;
            c.block = make(PopulationPrecision::double_precision);
            c.default_streaming = uses_streaming_stores(*c.block); // the solver's choice
            c.single = make(PopulationPrecision::single_precision);
            c.single_streaming = uses_streaming_stores(*c.single);
            cases.push_back(std::move(c));
        }
    }
    // Rounds that interleave the copy and the lattice Boltzmann measurements; the best of each is kept
    // (other work can only lower a figure), so a busy moment does not bias the ratio one way.
    const int rounds = 3;
    double copy_plain[3] = {0, 0, 0};
    double copy_nt[3] = {0, 0, 0};
    for (int round = 0; round < rounds; ++round) {
        for (int t = 1; t <= max_threads; ++t) {
            copy_plain[t] = std::max(copy_plain[t], copy_bandwidth(t, false));
            copy_nt[t] = std::max(copy_nt[t], copy_bandwidth(t, true));
        }
        for (Case& c : cases) {
            c.pull_copy = std::max(c.pull_copy, pull_copy_mlups(*c.block));
            c.aa_pattern = std::max(c.aa_pattern, aa_pattern_mlups(*c.block));
            for (const int streaming : {1, 0}) {
                for (const int coupled : {1, 0}) {
                    c.mlups[streaming][coupled] = std::max(c.mlups[streaming][coupled],
                                                           measure(*c.block, coupled != 0, streaming != 0));
                }
            }
            for (const int coupled : {1, 0}) {
                c.single_mlups[coupled] = std::max(
                    c.single_mlups[coupled], measure<float>(*c.single, coupled != 0, c.single_streaming));
            }
        }
    }
    double bandwidth[3] = {0, 0, 0};
    for (int t = 1; t <= max_threads; ++t) {
        bandwidth[t] = std::max(copy_plain[t], copy_nt[t]);
        std::printf("copy bandwidth, %d thread(s): %.1f GB/s with normal stores, %.1f GB/s with non-temporal "
                    "stores; the ratios below use the larger\n",
                    t, copy_plain[t], copy_nt[t]);
    }
    std::printf("(best of %d rounds for every figure)\n", rounds);
    std::printf("\n%-6s %-7s %-8s %12s %7s %12s %7s\n", "box", "threads", "stores", "MLUPS(352B)", "ratio",
                "MLUPS(304B)", "ratio");
    double worst_goal_ratio = 1e30;
    double one_thread_in_cache = 0.0;    // solver's step, 1 thread, the in-cache box
    double one_thread_from_memory = 0.0; // the same, best of the boxes that live in memory
    for (const Case& c : cases) {
        for (const int streaming : {1, 0}) {
            const double r_coupled = c.mlups[streaming][1] * 352e-3 / bandwidth[c.threads];
            const double r_bare = c.mlups[streaming][0] * 304e-3 / bandwidth[c.threads];
            const bool is_default = (streaming != 0) == c.default_streaming;
            std::printf("%-6s %-7d %-8s %12.1f %7.2f %12.1f %7.2f%s\n",
                        (std::to_string(c.size) + "^3").c_str(), c.threads, streaming != 0 ? "NT" : "normal",
                        c.mlups[streaming][1], r_coupled, c.mlups[streaming][0], r_bare,
                        is_default ? "   <- used by the solver" : "");
            if (is_default && c.threads == 2 && c.size != in_cache_size) {
                worst_goal_ratio = std::min(worst_goal_ratio, r_coupled);
            }
            if (c.threads == 1 && c.size == in_cache_size && streaming == 0) { // normal stores stay in cache
                one_thread_in_cache = c.mlups[streaming][1];
            } else if (c.threads == 1 && c.size != in_cache_size && is_default) {
                one_thread_from_memory = std::max(one_thread_from_memory, c.mlups[streaming][1]);
            }
        }
    }
    std::printf(
        "\nThe same memory access without the arithmetic (19 shifted streams in, 19 out, non-temporal):\n");
    std::printf("%-6s %-7s %12s %9s %7s %22s %14s %7s\n", "box", "threads", "MLUPS(304B)", "GB/s", "ratio",
                "bare step / this copy", "AA in place", "ratio");
    for (const Case& c : cases) {
        const double gbs = c.pull_copy * 304e-3;
        std::printf("%-6s %-7d %12.1f %9.1f %7.2f %22.2f %14.1f %7.2f\n",
                    (std::to_string(c.size) + "^3").c_str(), c.threads, c.pull_copy, gbs,
                    gbs / bandwidth[c.threads], c.mlups[c.default_streaming ? 1 : 0][0] / c.pull_copy,
                    c.aa_pattern, c.aa_pattern * 304e-3 / bandwidth[c.threads]);
    }
    std::printf("\nSingle-precision populations (floats of f - w_i; 200 B per solver's update, 152 B bare), "
                "the solver's stores:\n");
    std::printf("%-6s %-7s %-8s %12s %7s %12s %7s %22s\n", "box", "threads", "stores", "MLUPS(200B)", "ratio",
                "MLUPS(152B)", "ratio", "speed-up over double");
    for (const Case& c : cases) {
        const int ds = c.default_streaming ? 1 : 0;
        std::printf("%-6s %-7d %-8s %12.1f %7.2f %12.1f %7.2f %10.2f / %.2f\n",
                    (std::to_string(c.size) + "^3").c_str(), c.threads, c.single_streaming ? "NT" : "normal",
                    c.single_mlups[1], c.single_mlups[1] * 200e-3 / bandwidth[c.threads], c.single_mlups[0],
                    c.single_mlups[0] * 152e-3 / bandwidth[c.threads], c.single_mlups[1] / c.mlups[ds][1],
                    c.single_mlups[0] / c.mlups[ds][0]);
    }
    std::printf("(speed-up: solver's step / bare step, against double with the solver's stores)\n");
    std::printf(
        "\nroofline ratio at 2 threads, solver's step (352 B/update), worst box: %.2f   goal >= 0.80: %s\n",
        worst_goal_ratio, capsim::bench::goals().verdict(worst_goal_ratio >= 0.8));
    if (max_threads == 2) {
        // What the goal asks of each thread, against what one thread does with and without the memory.
        std::printf("per thread the goal needs %.1f MLUPS (solver's step); one thread reaches %.1f in cache "
                    "(%d^3, normal stores) and at best %.1f from memory\n",
                    0.8 * bandwidth[2] / 352e-3 / 2.0, one_thread_in_cache, in_cache_size,
                    one_thread_from_memory);
    }
    ghost_layer_comparison();
    std::printf("load average at end: %s\n", load_average().c_str());
    return capsim::bench::goals().finish();
}
