// Checkpoint files (io/state_file.hpp): every bit comes back, a file is either committed whole or absent, and
// a reader names what does not fit.

#include "temp_dir.hpp"

#include "capsim/core/error.hpp"
#include "capsim/io/state_file.hpp"

#include <catch2/catch.hpp>

#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

using capsim::io::StateFileReader;
using capsim::io::StateFileWriter;
using capsim::io::test::TempDir;

namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() != b.size()) {
        return false;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) {
            return false;
        }
    }
    return true;
}

} // namespace

TEST_CASE("a state file gives back every bit of its arrays, integers, numbers and labels") {
    TempDir dir;
    const std::string path = dir.file("fluid.h5");
    std::vector<double> values = {1.0 / 3.0,
                                  -0.0,
                                  std::numeric_limits<double>::denorm_min(),
                                  std::numeric_limits<double>::quiet_NaN(),
                                  -1e308,
                                  2.5e-17};
    std::vector<double> empty;
    std::int64_t step = (std::int64_t{1} << 53) + 1; // not exact in a double: must travel as an integer
    double mass = std::nextafter(1.0, 2.0);
    bool flag = true;
    {
        StateFileWriter w(path);
        w.label("kind", "test checkpoint");
        w.array("block/populations", std::span<double>(values));
        w.vector("history", empty);
        w.integer("step", step);
        w.number("mass", mass);
        w.flag("complete", flag);
        CHECK_FALSE(std::filesystem::exists(path)); // under its temporary name until committed
        w.commit();
    }
    REQUIRE(std::filesystem::exists(path));
    CHECK_FALSE(std::filesystem::exists(path + ".tmp"));
    StateFileReader r(path);
    CHECK(r.label("kind") == "test checkpoint");
    std::vector<double> back(values.size());
    r.array("block/populations", std::span<double>(back));
    CHECK(same_bits(back, values));
    std::vector<double> history = {7.0};
    r.vector("history", history);
    CHECK(history.empty());
    std::int64_t step_back = 0;
    r.integer("step", step_back);
    CHECK(step_back == step);
    double mass_back = 0;
    r.number("mass", mass_back);
    CHECK(std::bit_cast<std::uint64_t>(mass_back) == std::bit_cast<std::uint64_t>(mass));
    bool flag_back = false;
    r.flag("complete", flag_back);
    CHECK(flag_back);
}

TEST_CASE("a state file never committed leaves nothing; a reader refuses what does not fit, naming it") {
    TempDir dir;
    const std::string path = dir.file("coupler.h5");
    {
        StateFileWriter w(path);
        std::vector<double> x(12, 1.0);
        w.array("nodes/positions", std::span<double>(x));
    } // destroyed without commit(), as a process that fails half way
    CHECK_FALSE(std::filesystem::exists(path));
    CHECK_FALSE(std::filesystem::exists(path + ".tmp"));
    CHECK_THROWS_WITH(StateFileReader(path),
                      Catch::Contains("coupler.h5") && Catch::Contains("does not exist"));

    {
        StateFileWriter w(path);
        std::vector<double> x(12, 1.0);
        w.array("nodes/positions", std::span<double>(x));
        w.commit();
    }
    StateFileReader r(path);
    std::vector<double> wrong(9);
    CHECK_THROWS_WITH(r.array("nodes/positions", std::span<double>(wrong)),
                      Catch::Contains("holds 12 values of 'nodes/positions'") && Catch::Contains("needs 9"));
    double missing = 0;
    CHECK_THROWS_WITH(r.number("volume/flux", missing), Catch::Contains("has no 'volume/flux'"));
    CHECK_THROWS_WITH(r.label("build"), Catch::Contains("has no label 'build'"));

    // A file cut short (what a full disk or a killed writer without the rename would leave) is refused.
    const std::string cut = dir.file("cut.h5");
    std::ofstream(cut, std::ios::binary) << std::string("\x89HDF\r\n\x1a\n", 8) << std::string(64, '\0');
    CHECK_THROWS_AS(StateFileReader(cut), capsim::Error);
}

TEST_CASE("a state file refuses a dataset whose bytes changed after it was written, naming it") {
    TempDir dir;
    const std::string path = dir.file("coupler.h5");
    std::vector<double> x = {0.123456789, 0.987654321, 0.5};
    std::vector<double> y = {7.25, 8.5};
    {
        StateFileWriter w(path);
        w.array("nodes/positions", std::span<double>(x));
        w.array("other", std::span<double>(y));
        w.commit();
    }
    // The first value's eight bytes are stored once, contiguously: flip one bit of one of them.
    std::string bytes;
    {
        std::ifstream in(path, std::ios::binary);
        std::stringstream text;
        text << in.rdbuf();
        bytes = text.str();
    }
    const std::string value(reinterpret_cast<const char*>(x.data()), sizeof(double));
    const auto at = bytes.find(value);
    REQUIRE(at != std::string::npos);
    bytes[at + 3] = static_cast<char>(bytes[at + 3] ^ 0x10);
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;

    StateFileReader r(path);
    std::vector<double> back(3);
    CHECK_THROWS_WITH(r.array("nodes/positions", std::span<double>(back)),
                      Catch::Contains("the dataset 'nodes/positions'") && Catch::Contains("coupler.h5") &&
                          Catch::Contains("has the checksum") && Catch::Contains("but was written with"));
    std::vector<double> other(2);
    r.array("other", std::span<double>(other)); // the untouched dataset still reads
    CHECK(same_bits(other, y));
}

TEST_CASE("commit_folder renames a complete folder into place and never over an existing one") {
    TempDir dir;
    const auto partial = dir.path() / "step-1.partial";
    std::filesystem::create_directories(partial);
    std::ofstream(partial / "a.h5") << "x";
    capsim::io::commit_folder(partial.string(), (dir.path() / "step-1").string());
    CHECK(std::filesystem::exists(dir.path() / "step-1" / "a.h5"));
    CHECK_FALSE(std::filesystem::exists(partial));
    std::filesystem::create_directories(partial);
    CHECK_THROWS_WITH(capsim::io::commit_folder(partial.string(), (dir.path() / "step-1").string()),
                      Catch::Contains("exists already"));
}
