// Crash safety: a writer process killed with SIGKILL (no destructor, no atexit, no flush of its own)
// must leave files that hold every row up to its last completed flush. The writer is a forked child that
// reports over a pipe how many rows each completed flush made durable; the parent kills it while it is
// still writing and then checks the files.

#include "temp_dir.hpp"

#include "capsim/io/hdf5.hpp"
#include "capsim/io/time_series.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

using capsim::io::test::TempDir;

namespace {

const std::vector<std::string> columns{"step", "kt", "D", "theta", "energy"};
constexpr std::size_t recorded_nodes = 50;

std::array<double, 5> row_of(std::uint64_t step) {
    const double s = static_cast<double>(step);
    return {s, 0.01 * s / 3.0, 1e-7 * std::sin(s), std::atan(1.0) + 1e-3 * std::cos(s), std::exp(-1e-4 * s)};
}

std::vector<double> positions_of(std::uint64_t step) {
    std::vector<double> x(3 * recorded_nodes);
    for (std::size_t i = 0; i < x.size(); ++i) {
        x[i] = std::sin(static_cast<double>(i) + 1e-2 * static_cast<double>(step));
    }
    return x;
}

/// The child: writes rows without end, flushing every 7 rows and reporting each completed flush. Never
/// returns into the test framework.
[[noreturn]] void run_writer(const TempDir& dir, int report_fd) {
    try {
        capsim::io::Hdf5TimeSeries diagnostics(dir.file("diagnostics.h5"), columns);
        diagnostics.set_attribute("G", 0.05);
        diagnostics.set_attribute("law", std::string("neo-hookean"));
        capsim::io::CsvTimeSeries csv(dir.file("diagnostics.csv"), columns);
        capsim::io::Hdf5Recorder recorder(dir.file("exchange.h5"));
        recorder.create_extendable("steps/index", {});
        recorder.create_extendable("steps/positions", {recorded_nodes, 3});
        for (std::uint64_t step = 0; step < 100'000'000; ++step) {
            diagnostics.append(row_of(step));
            csv.append(row_of(step));
            const std::array<double, 1> index{static_cast<double>(step)};
            recorder.append("steps/index", index);
            recorder.append("steps/positions", positions_of(step));
            if (step % 7 == 6) {
                diagnostics.flush();
                csv.flush();
                recorder.flush();
                const std::uint64_t durable = step + 1;
                if (::write(report_fd, &durable, sizeof durable) != sizeof durable) {
                    ::_exit(3);
                }
            }
        }
    } catch (...) {
        ::_exit(2);
    }
    ::_exit(1);
}

/// Reads flush reports until `wanted` have arrived (or the child ends); returns the largest row count.
std::uint64_t read_reports(int fd, int wanted, int& received) {
    std::uint64_t last = 0;
    while (received < wanted) {
        pollfd ready{fd, POLLIN, 0};
        if (::poll(&ready, 1, 30'000) <= 0) {
            break;
        }
        std::uint64_t durable = 0;
        const ssize_t got = ::read(fd, &durable, sizeof durable);
        if (got != sizeof durable) {
            break;
        }
        last = durable;
        ++received;
    }
    return last;
}

} // namespace

TEST_CASE("files of a writer killed with SIGKILL hold every row up to its last flush") {
    TempDir dir;
    int pipe_fds[2];
    REQUIRE(::pipe(pipe_fds) == 0);
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
        ::close(pipe_fds[0]);
        run_writer(dir, pipe_fds[1]);
    }
    ::close(pipe_fds[1]);
    int received = 0;
    std::uint64_t durable = read_reports(pipe_fds[0], 40, received);
    REQUIRE(received == 40); // else the writer died early or hung
    REQUIRE(::kill(child, SIGKILL) == 0);
    int status = 0;
    REQUIRE(::waitpid(child, &status, 0) == child);
    CHECK(WIFSIGNALED(status));
    CHECK(WTERMSIG(status) == SIGKILL);
    // Reports written before the kill but not read yet.
    const std::uint64_t later = read_reports(pipe_fds[0], 1 << 30, received);
    durable = std::max(durable, later);
    ::close(pipe_fds[0]);
    INFO("the writer completed " << received << " flushes (" << durable << " rows) before it was killed");

    // HDF5 diagnostics: every row up to the last reported flush, and the rows HDF5 counts as complete
    // beyond it (a flush the report of which the kill overtook) are equally exact.
    CHECK_FALSE(std::filesystem::exists(dir.file("diagnostics.h5.tmp")));
    const auto table = capsim::io::read_hdf5_time_series(dir.file("diagnostics.h5"));
    CHECK(table.columns == columns);
    CHECK(table.row_count() >= durable);
    for (std::size_t r = 0; r < table.row_count(); ++r) {
        const auto expected = row_of(r);
        REQUIRE(table.row(r) == std::vector<double>(expected.begin(), expected.end()));
    }
    const capsim::io::Hdf5Reader reader(dir.file("diagnostics.h5"));
    CHECK(reader.number_attribute("G") == 0.05);
    CHECK(reader.string_attribute("law") == "neo-hookean");

    // CSV twin: the same rows (only whole lines count).
    const auto csv = capsim::io::read_csv_time_series(dir.file("diagnostics.csv"));
    CHECK(csv.row_count() >= durable);
    for (std::size_t r = 0; r < csv.row_count(); ++r) {
        const auto expected = row_of(r);
        REQUIRE(csv.row(r) == std::vector<double>(expected.begin(), expected.end()));
    }

    // Exchange recording: the step index (written last in each flush) counts the complete steps.
    const capsim::io::Hdf5Reader exchange(dir.file("exchange.h5"));
    auto index = exchange.read("steps/index").values;
    while (!index.empty() && std::isnan(index.back())) {
        index.pop_back();
    }
    CHECK(index.size() >= durable);
    REQUIRE(exchange.shape("steps/positions")[0] >= index.size());
    for (std::size_t r = 0; r < index.size(); ++r) {
        REQUIRE(index[r] == static_cast<double>(r));
        REQUIRE(exchange.read_row("steps/positions", r) == positions_of(r));
    }
}

TEST_CASE("a restart killed before its first flush leaves the previous file as it was") {
    TempDir dir;
    const std::string path = dir.file("diagnostics.h5");
    {
        capsim::io::Hdf5TimeSeries series(path, columns);
        for (std::uint64_t step = 0; step < 20; ++step) {
            series.append(row_of(step));
        }
    }
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
        try {
            capsim::io::Hdf5TimeSeries resumed(path, columns, 9.0);
            resumed.append(row_of(10));
            ::kill(::getpid(), SIGKILL);
        } catch (...) {
            ::_exit(2);
        }
        ::_exit(1);
    }
    int status = 0;
    REQUIRE(::waitpid(child, &status, 0) == child);
    REQUIRE(WIFSIGNALED(status));
    const auto table = capsim::io::read_hdf5_time_series(path);
    REQUIRE(table.row_count() == 20);
    CHECK(table.column("step")[19] == 19.0);
}
