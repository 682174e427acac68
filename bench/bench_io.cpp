// Cost of capsim's outputs at the paper's sizes, beside the goals. A coupling step of the paper's case
// (coarse 60^3 and fine 49^3 lattice nodes, 4098 membrane nodes) takes a few milliseconds on two cores,
// so the per-step outputs (the exchange recording, the diagnostics row) must stay well under a
// millisecond; the VTK snapshots are written every few hundred steps, so tens of milliseconds are fine.
//   ./capsim bench io

#include "bench_util.hpp"

#include "capsim/io/hdf5.hpp"
#include "capsim/io/pvd.hpp"
#include "capsim/io/time_series.hpp"
#include "capsim/io/vtk.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace {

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

void bench_recording(const std::string& folder, int flush_every, double goal_ms) {
    const std::size_t nodes = 4098;
    capsim::io::Hdf5Recorder recorder(folder + "/exchange.h5");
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
    const std::string figure =
        numbered("exchange recording per step (3 x 4098 x 3, flush every %ld)", flush_every);
    report(figure.c_str(), 1e3 * seconds_since(start) / steps, "ms", goal_ms);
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
    std::printf("bench_io: files in %s (removed afterwards)\n", folder.c_str());
    bench_surface(folder);
    bench_image(folder, "fine", 49, 500.0);
    bench_image(folder, "coarse", 60, 1000.0);
    for (const int flush_every : {1, 10, 100}) {
        bench_recording(folder, flush_every, 0.5);
    }
    bench_diagnostics(folder, 1);
    bench_diagnostics(folder, 10);
    std::filesystem::remove_all(folder);
    return capsim::bench::goals().finish();
}
