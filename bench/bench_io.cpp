// Cost of capsim's outputs at the paper's sizes, beside the goals. A coupling step of the paper's case
// (coarse 60^3 and fine 49^3 lattice nodes, 4098 membrane nodes) takes a few milliseconds on two cores,
// so the per-step outputs (the exchange recording, the diagnostics row) must stay well under a
// millisecond; the VTK snapshots are written every few hundred steps, so tens of milliseconds are fine.
// The exchange recording is measured where the loop pays for it (ExchangeRecording::exchange: the copy
// into the writer's queue, and any wait on it), and apart from that the writer's own throughput.
//   ./capsim bench [--require-goals] io    (--require-goals: exit 1 when a goal is not met)

#include "bench_util.hpp"

#include "capsim/io/hdf5.hpp"
#include "capsim/io/pvd.hpp"
#include "capsim/io/time_series.hpp"
#include "capsim/io/vtk.hpp"
#include "capsim/protocol/step_messages.hpp"
#include "capsim/recording/exchange_recording.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

namespace {

// The paper-size coupled step (the sphere of 4098 nodes in its two-grid box) as bench_coupled measured it
// on the 2-core development VM, in ms: the recording's goal is a share of it. Measure it again with
// `./capsim bench coupled` when the host or the step changes (docs/performance.md: 3.0 ms on a quiet
// machine, 5.1 ms on a slower host the same day).
constexpr double paper_coupled_step_ms = 3.0;
// A recorded step may cost the loop at most this share of a coupled step.
constexpr double recording_share_goal = 0.10;

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

std::vector<double> wave(std::size_t n, double phase) {
    std::vector<double> values(n);
    for (std::size_t i = 0; i < n; ++i) {
        values[i] = std::sin(phase + 1e-3 * static_cast<double>(i));
    }
    return values;
}

// Names built with snprintf: GCC 12 warns wrongly (-Wrestrict) on "literal" + std::to_string(n).
std::string numbered(const char* format, long n) {
    char text[128];
    std::snprintf(text, sizeof text, format, n);
    return text;
}

void report(const char* figure, double value, const char* unit, double goal) {
    std::printf("%-58s %10.3f %-3s (goal: < %g %s) %s\n", figure, value, unit, goal, unit,
                capsim::bench::goals().verdict(value < goal));
}

void bench_surface(const std::string& folder) {
    // The paper's mesh size: 4098 nodes, 8192 triangles (the connectivity is arbitrary but valid).
    const std::size_t nodes = 4098;
    const std::size_t triangles = 8192;
    const auto positions = wave(3 * nodes, 0.0);
    std::vector<std::int32_t> corners(3 * triangles);
    for (std::size_t i = 0; i < corners.size(); ++i) {
        corners[i] = static_cast<std::int32_t>((i * 7919) % nodes);
    }
    const auto velocity = wave(3 * nodes, 1.0);
    const auto force = wave(3 * nodes, 2.0);
    const auto tensions = wave(2 * triangles, 3.0);
    const auto area = wave(triangles, 4.0);
    const std::vector<capsim::io::FieldView> point_fields{{"velocity", 3, velocity}, {"force", 3, force}};
    const std::vector<capsim::io::FieldView> cell_fields{{"tensions", 2, tensions}, {"area_change", 1, area}};
    capsim::io::PvdSeries series(folder + "/membrane.pvd");
    const int repeats = 20;
    const auto start = Clock::now();
    for (int r = 0; r < repeats; ++r) {
        const std::string name = numbered("membrane_%ld.vtp", r);
        capsim::io::write_surface_vtp(folder + "/" + name, positions, corners, point_fields, cell_fields);
        series.add(r, name);
    }
    report("membrane .vtp + .pvd update (4098 nodes, 8192 triangles)", 1e3 * seconds_since(start) / repeats,
           "ms", 50.0);
}

void bench_image(const std::string& folder, const std::string& label, int n, double goal_ms) {
    const capsim::io::ImageGeometry geometry{{n, n, n}, {0.5, 0.5, 0.5}, 1.0};
    const auto density = wave(geometry.node_count(), 0.0);
    const auto velocity = wave(3 * geometry.node_count(), 1.0);
    const std::vector<capsim::io::FieldView> fields{{"density", 1, density}, {"velocity", 3, velocity}};
    const int repeats = 3;
    const auto start = Clock::now();
    for (int r = 0; r < repeats; ++r) {
        capsim::io::write_image_vti(folder + "/" + label + ".vti", geometry, fields);
    }
    const std::string figure = label + numbered(" block .vti (%ld^3 nodes, 4 values each)", n);
    report(figure.c_str(), 1e3 * seconds_since(start) / repeats, "ms", goal_ms);
}

// The writer's HDF5 part alone (the file, its compression and flushes), in the thread that calls it.
void bench_hdf5_rows(const std::string& folder, int flush_every) {
    const std::size_t nodes = 4098;
    capsim::io::Hdf5Recorder recorder(folder + "/rows.h5");
    recorder.create_extendable("steps/index", {});
    for (const char* name : {"steps/positions", "steps/forces", "steps/velocities"}) {
        recorder.create_extendable(name, {nodes, 3});
    }
    const auto x = wave(3 * nodes, 0.0);
    const int steps = 400;
    const auto start = Clock::now();
    for (int step = 0; step < steps; ++step) {
        const std::array<double, 1> index{static_cast<double>(step)};
        recorder.append("steps/index", index);
        recorder.append("steps/positions", x);
        recorder.append("steps/forces", x);
        recorder.append("steps/velocities", x);
        if (step % flush_every == flush_every - 1) {
            recorder.flush();
        }
    }
    recorder.close();
    std::printf("%-58s %10.3f ms (the writer's HDF5 part, no goal)\n",
                numbered("HDF5 rows per step (3 x 4098 x 3, flush every %ld)", flush_every).c_str(),
                1e3 * seconds_since(start) / steps);
}

/// One coupling step's four messages at the paper's size, with fresh arrays as the coupler's are.
struct PaperStep {
    capsim::protocol::Message membrane_request, membrane_reply, fluid_request, fluid_reply;
};

PaperStep paper_step(std::int64_t n, const std::vector<double>& x, const std::vector<double>& f,
                     const std::vector<double>& u) {
    using capsim::protocol::Message;
    using capsim::protocol::MessageType;
    const double t = static_cast<double>(n);
    PaperStep s{Message(MessageType::step, n, t), Message(MessageType::step_reply, n, t),
                Message(MessageType::step, n, t), Message(MessageType::step_reply, n, t)};
    capsim::protocol::MembraneStepRequest{x}.write(s.membrane_request);
    capsim::protocol::MembraneStepReply membrane;
    membrane.forces = f;
    membrane.energy = 1.25e-3;
    membrane.compute_seconds = 4.1e-4;
    membrane.write(s.membrane_reply);
    capsim::protocol::FluidStepRequest{x, f}.write(s.fluid_request);
    capsim::protocol::FluidStepReply fluid;
    fluid.velocities = u;
    fluid.max_mach = 0.02;
    fluid.mass_drift = 1e-12;
    fluid.compute_seconds = 3.9e-3;
    fluid.write(s.fluid_reply);
    return s;
}

struct LoopFigures {
    double mean_ms = 0.0;  ///< per recorded step (both roles), in the loop
    double worst_ms = 0.0; ///< the longest step
    double close_ms = 0.0; ///< close(): the queue drained, the file closed
    double total_ms = 0.0; ///< from the first step to the end of close()
};

/// `steps` recorded steps of both roles through ExchangeRecording; `pace_ms` > 0 spaces their starts as a
/// run's coupled steps (the loop sleeps the rest of the step, as the coupler waits for its participants).
LoopFigures record_steps(const std::string& path, int steps, double pace_ms) {
    const std::size_t nodes = 4098;
    const auto x = wave(3 * nodes, 0.0), f = wave(3 * nodes, 2.0), u = wave(3 * nodes, 1.0);
    capsim::recording::RecordSchedule schedule;
    schedule.first = steps; // every step, as the default schedule's first 100
    capsim::recording::ExchangeRecording recording(path, schedule, {"bench", "", steps, 4098});
    LoopFigures figures;
    const auto begin = Clock::now();
    for (int n = 0; n < steps; ++n) {
        const auto step_start = Clock::now();
        const PaperStep s = paper_step(n, x, f, u);
        const double before = recording.seconds();
        recording.exchange("membrane", s.membrane_request, s.membrane_reply);
        recording.exchange("fluid", s.fluid_request, s.fluid_reply);
        figures.worst_ms = std::max(figures.worst_ms, 1e3 * (recording.seconds() - before));
        if (pace_ms > 0) {
            std::this_thread::sleep_until(step_start + std::chrono::duration<double, std::milli>(pace_ms));
        }
    }
    figures.mean_ms = 1e3 * recording.seconds() / steps;
    const auto closing = Clock::now();
    recording.close();
    figures.close_ms = 1e3 * seconds_since(closing);
    figures.total_ms = 1e3 * seconds_since(begin);
    return figures;
}

void bench_recording(const std::string& folder) {
    const double goal_ms = recording_share_goal * paper_coupled_step_ms;
    std::printf(
        "exchange recording at the paper's size: both roles, 5 x 4098 x 3 float64 a step; goal <= %.0f%% "
        "of the coupled step (%.1f ms, bench_coupled on this host): %.3f ms\n",
        100 * recording_share_goal, paper_coupled_step_ms, goal_ms);
    const LoopFigures paced = record_steps(folder + "/paced.h5", 100, paper_coupled_step_ms);
    std::printf("%-58s %10.3f ms (goal: <= %.3f ms) %s\n", "recorded step in the loop (100 steps, paced)",
                paced.mean_ms, goal_ms, capsim::bench::goals().verdict(paced.mean_ms <= goal_ms));
    std::printf("%-58s %10.3f ms; close() %.1f ms\n", "  its longest step", paced.worst_ms, paced.close_ms);
    const LoopFigures steady = record_steps(folder + "/every.h5", 400, paper_coupled_step_ms);
    std::printf("%-58s %10.3f ms (longest %.3f ms; no goal: the queue fills where the writer is slower)\n",
                "recorded step in the loop (400 steps, paced)", steady.mean_ms, steady.worst_ms);
    const LoopFigures unpaced = record_steps(folder + "/unpaced.h5", 100, 0.0);
    std::printf("%-58s %10.3f ms (in the loop %.3f ms; no goal)\n",
                "writer's throughput: per step, back to back, to close()", unpaced.total_ms / 100,
                unpaced.mean_ms);
}

void bench_diagnostics(const std::string& folder, int flush_every) {
    std::vector<std::string> columns;
    for (int c = 0; c < 16; ++c) {
        columns.push_back(numbered("c%ld", c));
    }
    capsim::io::Hdf5TimeSeries h5(folder + "/diagnostics.h5", columns);
    capsim::io::CsvTimeSeries csv(folder + "/diagnostics.csv", columns);
    const auto row = wave(columns.size(), 0.5);
    const int rows = 5000;
    const auto start = Clock::now();
    for (int r = 0; r < rows; ++r) {
        h5.append(row);
        csv.append(row);
        if (r % flush_every == flush_every - 1) {
            h5.flush();
            csv.flush();
        }
    }
    h5.close();
    csv.close();
    const std::string figure =
        numbered("diagnostics row to HDF5 + CSV (16 columns, flush every %ld)", flush_every);
    report(figure.c_str(), 1e6 * seconds_since(start) / rows, "us", 100.0);
}

} // namespace

int main(int argc, char** argv) {
    capsim::bench::goals().take_flag(argc, argv);
    std::string pattern = (std::filesystem::temp_directory_path() / "capsim-bench-io-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
        std::perror("mkdtemp");
        return 1;
    }
    const std::string folder = pattern;
    std::printf("bench_io: files in %s (removed afterwards); load average %s\n", folder.c_str(),
                capsim::bench::load_average().c_str());
    bench_surface(folder);
    bench_image(folder, "fine", 49, 500.0);
    bench_image(folder, "coarse", 60, 1000.0);
    bench_recording(folder);
    for (const int flush_every : {1, 10, 100}) {
        bench_hdf5_rows(folder, flush_every);
    }
    bench_diagnostics(folder, 1);
    bench_diagnostics(folder, 10);
    std::filesystem::remove_all(folder);
    std::printf("load average at the end: %s\n", capsim::bench::load_average().c_str());
    return capsim::bench::goals().finish();
}
