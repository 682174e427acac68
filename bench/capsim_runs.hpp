#pragma once
// What the benchmarks that run whole cases share (bench_coupled, bench_capsules): `./capsim run` on this
// build's executables, and the split of a step from the run's timing.txt line. Their targets define
// CAPSIM_BENCH_SOURCE_DIR and CAPSIM_BENCH_BUILD_DIR (bench/CMakeLists.txt).

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <string>

namespace capsim::bench {

/// `./capsim run CASE_FILE` with this build's executables, its run folders under dir/runs and its output in
/// dir/run.log, `environment` (variables for the run's processes) before it: the first line of the run's
/// timing.txt, or "" when the run failed.
inline std::string run_timing(const std::filesystem::path& case_file, const std::filesystem::path& dir,
                              const std::string& environment = "") {
    const std::string command =
        environment + " CAPSIM_NO_BUILD=1 CAPSIM_BUILD_DIR='" CAPSIM_BENCH_BUILD_DIR "' CAPSIM_RUNS_DIR='" +
        (dir / "runs").string() + "' '" CAPSIM_BENCH_SOURCE_DIR "/capsim' run '" + case_file.string() +
        "' > '" + (dir / "run.log").string() + "' 2>&1";
    if (std::system(command.c_str()) != 0 || !std::filesystem::is_directory(dir / "runs")) {
        return "";
    }
    for (const auto& run : std::filesystem::directory_iterator(dir / "runs")) {
        std::ifstream in(run.path() / "timing.txt");
        std::string line;
        if (std::getline(in, line)) {
            return line;
        }
    }
    return "";
}

/// A coupled run's split of its step, ms per step, read from its timing.txt line.
struct StepSplit {
    double total = 0, membrane = 0, fluid = 0, exchange = 0, coupler = 0;
    double immersed_boundary = 0, lattice = 0, interface = 0;
};

inline std::optional<StepSplit> parse_split(const std::string& timing) {
    static const std::regex line(
        "time per step: (-?[0-9.]+) ms = membrane (-?[0-9.]+) ms .* fluid (-?[0-9.]+) ms .* exchange wait "
        "(-?[0-9.]+) ms .* coupler (-?[0-9.]+) ms .* immersed boundary (-?[0-9.]+) ms .* lattice (-?[0-9.]+) "
        "ms .* interface (-?[0-9.]+) ms");
    std::smatch m;
    if (!std::regex_search(timing, m, line)) {
        return std::nullopt;
    }
    const auto v = [&m](int i) { return std::stod(m[i]); };
    return StepSplit{v(1), v(2), v(3), v(4), v(5), v(6), v(7), v(8)};
}

} // namespace capsim::bench
