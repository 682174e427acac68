// A write cut short (a full disk) in the middle of a flush: the time series keep whole rows or none, in the
// CSV file (no line cut mid-number) and in every column of the HDF5 file (all of the same length, no NaN
// tail). The disk is made "full" in a forked child by a file-size limit (RLIMIT_FSIZE, SIGXFSZ ignored):
// a write past it is cut short and the next one fails with EFBIG, as a full disk cuts and then fails with
// ENOSPC, but deterministically and without a file system of its own.

#include "temp_dir.hpp"

#include "capsim/core/error.hpp"
#include "capsim/io/hdf5.hpp"
#include "capsim/io/time_series.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

using capsim::io::test::TempDir;

namespace {

const std::vector<std::string> columns{"step", "kt", "D", "theta", "energy", "centroid_x", "centroid_y"};
constexpr std::uint64_t rows_before = 40;  // flushed while there is room
constexpr std::uint64_t rows_after = 4000; // far more than the room left: this flush is cut short

std::vector<double> row_of(std::uint64_t step) {
    const double s = static_cast<double>(step);
    return {s, s / 3.0, std::sin(s), std::cos(s) / 7.0, std::exp(-1e-4 * s), std::sqrt(s), 1.0 / (s + 3.0)};
}

/// The child: writes and flushes `rows_before` rows, then limits the size of every file it writes to a
/// little more than it has (`room` bytes) and appends and flushes `rows_after` rows, which fails. Exits 0
/// when that flush failed with capsim::Error, 1 when it did not, 2 on any other error.
[[noreturn]] void write_until_full(const std::string& path, bool hdf5, off_t room) {
    try {
        std::signal(SIGXFSZ, SIG_IGN); // a write past the limit fails with EFBIG instead of killing
        std::unique_ptr<capsim::io::TimeSeriesWriter> writer;
        if (hdf5) {
            writer = std::make_unique<capsim::io::Hdf5TimeSeries>(path, columns);
        } else {
            writer = std::make_unique<capsim::io::CsvTimeSeries>(path, columns);
        }
        for (std::uint64_t step = 0; step < rows_before; ++step) {
            writer->append(row_of(step));
        }
        writer->flush();
        const rlimit limit{static_cast<rlim_t>(std::filesystem::file_size(path) + room), RLIM_INFINITY};
        if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) {
            ::_exit(2);
        }
        for (std::uint64_t step = rows_before; step < rows_before + rows_after; ++step) {
            writer->append(row_of(step));
        }
        try {
            writer->flush();
        } catch (const capsim::Error&) {
            try {
                writer->close(); // tries again, and fails again: the files must stay whole
            } catch (const capsim::Error&) {
            }
            ::_exit(0);
        }
        ::_exit(1);
    } catch (...) {
        ::_exit(2);
    }
}

/// Runs write_until_full in a child and requires that its flush failed.
void fill_up(const std::string& path, bool hdf5, off_t room) {
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
        write_until_full(path, hdf5, room);
    }
    int status = 0;
    REQUIRE(::waitpid(child, &status, 0) == child);
    REQUIRE(WIFEXITED(status));
    REQUIRE(WEXITSTATUS(status) == 0); // 1: the flush past the limit did not fail; 2: something else did
}

} // namespace

TEST_CASE("a CSV flush cut short by a full disk leaves whole lines only") {
    // Rooms of a few bytes to several lines: the cut falls inside a number, on a comma, after a line break.
    for (const off_t room : {1, 7, 30, 150, 401, 1000}) {
        TempDir dir;
        const std::string path = dir.file("diagnostics.csv");
        fill_up(path, false, room);
        std::ifstream in(path, std::ios::binary);
        std::stringstream text;
        text << in.rdbuf();
        const std::string content = text.str();
        INFO("room " << room << " bytes; the file ends with '" << content.substr(content.size() - 40) << "'");
        REQUIRE(!content.empty());
        CHECK(content.back() == '\n');
        const capsim::io::TimeSeriesTable table = capsim::io::read_csv_time_series(path);
        REQUIRE(table.row_count() >= rows_before);
        CHECK(table.row_count() < rows_before + rows_after);
        for (std::size_t r = 0; r < table.row_count(); ++r) { // every row as written, none cut
            const std::vector<double> expected = row_of(r);
            for (std::size_t c = 0; c < columns.size(); ++c) {
                REQUIRE(table.values[c][r] == expected[c]);
            }
        }
    }
}

TEST_CASE("an HDF5 flush cut short by a full disk leaves every column of the same length") {
    // Rooms from less than one chunk (8 KiB) to several: the cut falls in the first columns or the last.
    for (const off_t room : {100, 3000, 9000, 20000, 60000}) {
        TempDir dir;
        const std::string path = dir.file("diagnostics.h5");
        fill_up(path, true, room);
        capsim::io::Hdf5Reader reader(path);
        const std::vector<std::string> names = reader.members();
        REQUIRE(names == columns);
        const std::size_t rows = reader.shape("step").at(0);
        INFO("room " << room << " bytes: " << rows << " rows in 'step'");
        CHECK(rows >= rows_before);
        for (std::size_t c = 0; c < names.size(); ++c) {
            const capsim::io::Hdf5Array column = reader.read(names[c]);
            INFO("column '" << names[c] << "'");
            REQUIRE(column.shape.at(0) == rows);
            for (std::size_t r = 0; r < rows; ++r) { // every value as written: no NaN fill
                REQUIRE(column.values[r] == row_of(r)[c]);
            }
        }
    }
}
