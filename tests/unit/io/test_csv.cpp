#include "temp_dir.hpp"

#include "capsim/core/error.hpp"
#include "capsim/io/time_series.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

using capsim::io::CsvTimeSeries;
using capsim::io::test::TempDir;

namespace {

const std::vector<std::string> columns{"step", "kt", "D", "theta"};

std::array<double, 4> row_of(int step) {
    return {static_cast<double>(step), 0.01 * step / 3.0, 1e-7 * std::sin(step),
            std::atan(1.0) + 1e-300 * step};
}

std::string content(const std::string& path) {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

} // namespace

// %.17g prints enough digits to round-trip any double, so the values must come back exactly.
TEST_CASE("a CSV time series reads back exactly, one line per row after a header") {
    TempDir dir;
    const std::string path = dir.file("diagnostics.csv");
    {
        CsvTimeSeries csv(path, columns);
        for (int step = 0; step < 30; ++step) {
            csv.append(row_of(step));
            if (step % 10 == 9) {
                csv.flush();
            }
        }
        const std::array<double, 4> special{30, std::numeric_limits<double>::infinity(),
                                            std::numeric_limits<double>::quiet_NaN(),
                                            std::numeric_limits<double>::denorm_min()};
        csv.append(special);
    } // the destructor flushes the last row
    const std::string text = content(path);
    CHECK(text.substr(0, text.find('\n')) == "step,kt,D,theta");
    const auto table = capsim::io::read_csv_time_series(path);
    CHECK(table.columns == columns);
    REQUIRE(table.row_count() == 31);
    for (int step = 0; step < 30; ++step) {
        const auto expected = row_of(step);
        CHECK(table.row(static_cast<std::size_t>(step)) ==
              std::vector<double>(expected.begin(), expected.end()));
    }
    CHECK(std::isinf(table.column("kt")[30]));
    CHECK(std::isnan(table.column("D")[30]));
    CHECK(table.column("theta")[30] == std::numeric_limits<double>::denorm_min());
}

TEST_CASE("rows are only written at flush, and an unfinished last line is dropped on reading") {
    TempDir dir;
    const std::string path = dir.file("d.csv");
    CsvTimeSeries csv(path, columns);
    csv.append(row_of(0));
    CHECK(capsim::io::read_csv_time_series(path).row_count() == 0);
    csv.flush();
    CHECK(capsim::io::read_csv_time_series(path).row_count() == 1);
    csv.close();
    std::ofstream(path, std::ios::app) << "1,0.5,0.2"; // a killed writer's half line
    CHECK(capsim::io::read_csv_time_series(path).row_count() == 1);
    CHECK_THROWS_WITH(csv.append(row_of(1)), Catch::Contains("after close()"));
}

TEST_CASE("a restarted CSV keeps the rows up to t and appends after them") {
    TempDir dir;
    const std::string path = dir.file("d.csv");
    {
        CsvTimeSeries csv(path, columns);
        for (int step = 0; step < 10; ++step) {
            csv.append(row_of(step));
        }
    }
    {
        CsvTimeSeries resumed(path, columns, 4.0);
        CHECK(capsim::io::read_csv_time_series(path).row_count() == 5);
        resumed.append(row_of(5));
    }
    const auto table = capsim::io::read_csv_time_series(path);
    REQUIRE(table.row_count() == 6);
    CHECK(table.column("step")[5] == 5.0);
    const std::vector<std::string> other{"step", "kt"};
    CHECK_THROWS_WITH(CsvTimeSeries(path, other, 3.0),
                      Catch::Contains("columns (step, kt, D, theta), the writer has (step, kt)"));
    CHECK(capsim::io::read_csv_time_series(path).row_count() == 6); // untouched by the refused restart
}

TEST_CASE("bad CSV input is refused with the column, the line or the path named") {
    TempDir dir;
    const std::string path = dir.file("d.csv");
    const std::vector<std::string> twice{"step", "D", "D"};
    CHECK_THROWS_WITH(CsvTimeSeries(path, twice), Catch::Contains("two columns named 'D'"));
    const std::vector<std::string> comma{"step", "a,b"};
    CHECK_THROWS_WITH(CsvTimeSeries(path, comma), Catch::Contains("column name 'a,b'"));
    CsvTimeSeries csv(path, columns);
    const std::array<double, 3> short_row{1, 2, 3};
    CHECK_THROWS_WITH(csv.append(short_row), Catch::Contains("a row of 3 values") &&
                                                 Catch::Contains("4 columns (step, kt, D, theta)"));
    CHECK_THROWS_WITH(CsvTimeSeries("/nonexistent-capsim-folder/d.csv", columns),
                      Catch::Contains("cannot write '/nonexistent-capsim-folder/d.csv'"));
    CHECK_THROWS_WITH(capsim::io::read_csv_time_series(dir.file("none.csv")),
                      Catch::Contains("none.csv' does not exist"));
    const std::string bad = dir.file("bad.csv");
    std::ofstream(bad) << "step,D\n1,2\n3,x\n";
    CHECK_THROWS_WITH(capsim::io::read_csv_time_series(bad),
                      Catch::Contains("line 3 column 'D': 'x' is not a number"));
    std::ofstream(bad) << "step,D\n1,2,3\n";
    CHECK_THROWS_WITH(capsim::io::read_csv_time_series(bad), Catch::Contains("line 2 has 3 values"));
    const auto table = capsim::io::read_csv_time_series(path);
    CHECK_THROWS_WITH(table.column("thetaa"),
                      Catch::Contains("unknown time-series column 'thetaa'; did you mean 'theta'?"));
    // A column a later version added, read from an older file: asked for as optional, none.
    CHECK_FALSE(table.has_column("roughness"));
    CHECK(table.optional_column("roughness").empty());
    CHECK(table.has_column("theta"));
    CHECK(table.optional_column("theta").data() == table.column("theta").data());
}

TEST_CASE("comment lines before the header (the units) are written, skipped on reading and kept on restart") {
    TempDir dir;
    const std::string path = dir.file("diagnostics.csv");
    const std::vector<std::string> comments{"units: step [steps], kt [1], D [1], theta [rad]", "second"};
    {
        CsvTimeSeries csv(path, columns, std::nullopt, comments);
        for (int step = 0; step < 5; ++step) {
            csv.append(row_of(step));
        }
    }
    CHECK(content(path).rfind(
              "# units: step [steps], kt [1], D [1], theta [rad]\n# second\nstep,kt,D,theta\n", 0) == 0);
    const auto table = capsim::io::read_csv_time_series(path);
    CHECK(table.columns == columns);
    CHECK(table.row_count() == 5);
    {
        CsvTimeSeries restarted(path, columns, 2.0, comments); // keeps the rows of steps 0 to 2
        restarted.append(row_of(3));
    }
    CHECK(content(path).rfind("# units:", 0) == 0);
    CHECK(capsim::io::read_csv_time_series(path).row_count() == 4);
    CHECK_THROWS_WITH(CsvTimeSeries(dir.file("bad.csv"), columns, std::nullopt, {"two\nlines"}),
                      Catch::Contains("holds a line break"));
    std::ofstream(dir.file("bad-row.csv")) << "# a comment\nstep,kt,D,theta\n1,2,3\n";
    CHECK_THROWS_WITH(capsim::io::read_csv_time_series(dir.file("bad-row.csv")),
                      Catch::Contains("line 3 has 3 values"));
}
