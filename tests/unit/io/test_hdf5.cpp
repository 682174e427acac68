#include "temp_dir.hpp"

#include "capsim/core/error.hpp"
#include "capsim/io/hdf5.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>

using capsim::io::Hdf5Reader;
using capsim::io::Hdf5Recorder;
using capsim::io::Hdf5TimeSeries;
using capsim::io::test::TempDir;

namespace {

// Not in alphabetical order, so reading them back in this order shows that creation order is kept.
const std::vector<std::string> columns{"step", "kt", "D", "theta"};

std::array<double, 4> row_of(int step) {
    return {static_cast<double>(step), 0.01 * step / 3.0, 1e-7 * std::sin(step),
            std::atan(1.0) + 1e-300 * step};
}

} // namespace

// Values are stored as IEEE float64, so they must come back bit for bit.
TEST_CASE("an HDF5 time series reads back exactly: columns in order, every row, the attributes") {
    TempDir dir;
    const std::string path = dir.file("diagnostics.h5");
    const int rows = 2500; // more than two chunks of 1024 rows
    {
        Hdf5TimeSeries series(path, columns);
        series.set_attribute("G", 0.05);
        series.set_attribute("tau", 1.0);
        series.set_attribute("tau", 0.8); // replaces
        series.set_attribute("law", std::string("neo-hookean"));
        series.set_attribute("case", "cases/sphere-nh-G0.05.toml");
        CHECK_FALSE(std::filesystem::exists(path)); // built under .tmp until the first flush
        for (int step = 0; step < rows; ++step) {
            series.append(row_of(step));
            if (step % 100 == 99) {
                series.flush();
                CHECK(std::filesystem::exists(path));
            }
        }
        series.append(row_of(rows)); // left for the destructor to flush
    }
    CHECK_FALSE(std::filesystem::exists(path + ".tmp"));

    const auto table = capsim::io::read_hdf5_time_series(path);
    CHECK(table.columns == columns);
    REQUIRE(table.row_count() == rows + 1);
    for (int step = 0; step <= rows; ++step) {
        const auto expected = row_of(step);
        REQUIRE(table.row(static_cast<std::size_t>(step)) ==
                std::vector<double>(expected.begin(), expected.end()));
    }
    const Hdf5Reader reader(path);
    CHECK(reader.members() == columns);
    CHECK(reader.shape("kt") == std::vector<std::size_t>{rows + 1});
    CHECK(reader.number_attribute("G") == 0.05);
    CHECK(reader.number_attribute("tau") == 0.8);
    CHECK(reader.string_attribute("law") == "neo-hookean");
    CHECK(reader.string_attributes().size() == 2);
    CHECK(reader.number_attributes().size() == 2);
}

TEST_CASE("the set-up phase ends at the first flush: later attributes are refused with the reason") {
    TempDir dir;
    Hdf5TimeSeries series(dir.file("d.h5"), columns);
    series.append(row_of(0));
    series.flush();
    CHECK_THROWS_WITH(series.set_attribute("G", 0.1), Catch::Contains("attribute 'G'") &&
                                                          Catch::Contains("after its first flush()") &&
                                                          Catch::Contains("SWMR"));
    series.close();
    CHECK_THROWS_WITH(series.append(row_of(1)), Catch::Contains("it is closed"));
}

TEST_CASE("a restarted HDF5 time series keeps rows up to t and the attributes, and replaces the file at its "
          "first flush") {
    TempDir dir;
    const std::string path = dir.file("d.h5");
    {
        Hdf5TimeSeries series(path, columns);
        series.set_attribute("G", 0.2);
        for (int step = 0; step < 100; ++step) {
            series.append(row_of(step));
        }
    }
    {
        Hdf5TimeSeries resumed(path, columns, 49.0);
        CHECK(capsim::io::read_hdf5_time_series(path).row_count() == 100); // the old file until the flush
        for (int step = 50; step < 60; ++step) {
            auto row = row_of(step);
            row[2] = -1.0; // the restarted run's own values
            resumed.append(row);
        }
        resumed.flush();
    }
    const auto table = capsim::io::read_hdf5_time_series(path);
    REQUIRE(table.row_count() == 60);
    CHECK(table.row(49)[2] == row_of(49)[2]);
    CHECK(table.row(50)[2] == -1.0);
    CHECK(table.column("step")[59] == 59.0);
    CHECK(Hdf5Reader(path).number_attribute("G") == 0.2);

    const std::vector<std::string> other{"step", "D"};
    CHECK_THROWS_WITH(Hdf5TimeSeries(path, other, 10.0),
                      Catch::Contains("columns (step, kt, D, theta), the writer has (step, D)"));
    CHECK(capsim::io::read_hdf5_time_series(path).row_count() == 60);
}

TEST_CASE("bad HDF5 time-series input is refused with the path, column or key named") {
    TempDir dir;
    const std::vector<std::string> slash{"step", "a/b"};
    CHECK_THROWS_WITH(Hdf5TimeSeries(dir.file("d.h5"), slash), Catch::Contains("column name 'a/b'"));
    Hdf5TimeSeries series(dir.file("d.h5"), columns);
    const std::array<double, 5> long_row{1, 2, 3, 4, 5};
    CHECK_THROWS_WITH(series.append(long_row),
                      Catch::Contains("a row of 5 values") && Catch::Contains("d.h5"));
    series.close();

    // The system's reason, not HDF5's stack of descriptions (one sentence naming the file: docs/running.md).
    const std::string unwritable = "/nonexistent-capsim-folder/d.h5";
    CHECK_THROWS_WITH(Hdf5TimeSeries(unwritable, columns),
                      Catch::Contains("HDF5 could not create '" + unwritable + ".tmp'") &&
                          Catch::Contains("): No such file or directory"));
    CHECK_THROWS_WITH(Hdf5Reader(dir.file("none.h5")), Catch::Contains("none.h5' does not exist"));
    const std::string text = dir.file("text.h5");
    std::ofstream(text) << "not HDF5\n";
    CHECK_THROWS_WITH(Hdf5Reader{text}, Catch::Contains("HDF5 could not open '" + text + "' for reading"));

    const Hdf5Reader reader(dir.file("d.h5"));
    CHECK_THROWS_WITH(reader.read("thetta"),
                      Catch::Contains("unknown dataset 'thetta'; did you mean 'theta'?") &&
                          Catch::Contains("(in the group '/' of the HDF5 file"));
    CHECK_THROWS_WITH(reader.number_attribute("G"), Catch::Contains("unknown number attribute 'G'") &&
                                                        Catch::Contains("of '/' in the HDF5 file"));
    CHECK_THROWS_WITH(reader.read_row("kt", 0),
                      Catch::Contains("row 0 of the dataset 'kt'") && Catch::Contains("which has 0 rows"));
}

TEST_CASE("an exchange recording holds its set-up arrays and per-step rows exactly") {
    TempDir dir;
    const std::string path = dir.file("exchange.h5");
    const std::size_t nodes = 7;
    std::vector<double> reference(3 * nodes);
    for (std::size_t i = 0; i < reference.size(); ++i) {
        reference[i] = std::cos(static_cast<double>(i)) / 7.0;
    }
    const std::vector<std::int32_t> triangles{0, 1, 2, 2, 3, 4, 4, 5, 6};
    const std::array<std::size_t, 2> node_shape{nodes, 3};
    const std::array<std::size_t, 2> triangle_shape{3, 3};
    auto positions = [&](int step) {
        std::vector<double> x(reference);
        for (auto& v : x) {
            v += 1e-3 * step;
        }
        return x;
    };
    {
        Hdf5Recorder recorder(path);
        recorder.create_group("setup");
        recorder.write_array("setup/membrane/nodes", node_shape, std::span<const double>(reference));
        recorder.write_array("setup/membrane/triangles", triangle_shape,
                             std::span<const std::int32_t>(triangles));
        recorder.write_array("setup/dt", {}, std::span<const double>(reference).first(1));
        recorder.set_attribute("setup/membrane", "law", std::string("skalak"));
        recorder.set_attribute("/", "protocol_version", 1.0);
        recorder.create_extendable("steps/index", {});
        recorder.create_extendable("steps/positions", {nodes, 3});
        for (int step = 0; step < 6; ++step) {
            const std::array<double, 1> index{static_cast<double>(step)};
            recorder.append("steps/index", index);
            recorder.append("steps/positions", positions(step));
            if (step == 2) {
                recorder.flush();
                CHECK_THROWS_WITH(recorder.create_group("late"), Catch::Contains("after its first flush()"));
            }
        }
        CHECK_THROWS_WITH(recorder.append("steps/position", positions(0)),
                          Catch::Contains("did you mean 'steps/positions'?"));
        const std::vector<double> short_row(20);
        CHECK_THROWS_WITH(recorder.append("steps/positions", short_row),
                          Catch::Contains("a row of 20 values") && Catch::Contains("(7, 3) = 21 values"));
    }
    const Hdf5Reader reader(path);
    CHECK(reader.members() == std::vector<std::string>{"setup", "steps"});
    CHECK(reader.members("setup") == std::vector<std::string>{"membrane", "dt"});
    CHECK(reader.read("setup/membrane/nodes").values == reference);
    CHECK(reader.read("setup/membrane/nodes").shape == std::vector<std::size_t>{nodes, 3});
    CHECK(reader.read_int32("setup/membrane/triangles") == triangles);
    CHECK(reader.shape("setup/dt").empty());
    CHECK(reader.string_attribute("law", "setup/membrane") == "skalak");
    CHECK(reader.number_attribute("protocol_version") == 1.0);
    CHECK(reader.shape("steps/positions") == std::vector<std::size_t>{6, nodes, 3});
    for (int step = 0; step < 6; ++step) {
        CHECK(reader.read_row("steps/positions", static_cast<std::size_t>(step)) == positions(step));
    }
    CHECK(reader.read("steps/index").values == std::vector<double>{0, 1, 2, 3, 4, 5});
    CHECK_THROWS_WITH(reader.read_int32("setup/membrane/nodes"), Catch::Contains("does not hold integers"));
    CHECK(reader.holds_integers("setup/membrane/triangles"));
    CHECK_FALSE(reader.holds_integers("setup/membrane/nodes"));
    const std::array<std::size_t, 1> wrong{4};
    Hdf5Recorder other(dir.file("other.h5"));
    CHECK_THROWS_WITH(other.write_array("a", wrong, std::span<const double>(reference)),
                      Catch::Contains("array 'a'") &&
                          Catch::Contains("has 21 values; its shape (4) holds 4"));
}
