#include "temp_dir.hpp"

#include "capsim/core/error.hpp"
#include "capsim/io/pvd.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

using capsim::io::PvdEntry;
using capsim::io::PvdSeries;
using capsim::io::test::TempDir;

namespace {

// (Built by appending: GCC 12 warns wrongly (-Wrestrict) on "literal" + std::to_string(n).)
std::string numbered(const char* prefix, int n, const char* suffix) {
    std::string name = prefix;
    name += std::to_string(n);
    name += suffix;
    return name;
}

void touch(const std::string& path) {
    std::ofstream(path) << "dataset\n";
}

std::string content(const std::string& path) {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

bool same(const std::vector<PvdEntry>& a, const std::vector<PvdEntry>& b) {
    if (a.size() != b.size()) {
        return false;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (a[i].time != b[i].time || a[i].part != b[i].part || a[i].file != b[i].file) {
            return false;
        }
    }
    return true;
}

} // namespace

// Times are printed with 17 significant digits, so they must parse back exactly.
TEST_CASE("a .pvd series parses back with every entry after each add") {
    TempDir dir;
    const std::string path = dir.file("membrane.pvd");
    PvdSeries series(path);
    CHECK(capsim::io::read_pvd(path).empty());
    for (int step = 0; step < 5; ++step) {
        const std::string file = numbered("membrane_", step, ".vtp");
        touch(dir.file(file));
        series.add(0.1 * step / 3.0, file);
        const auto entries = capsim::io::read_pvd(path);
        REQUIRE(same(entries, series.entries()));
        CHECK(entries.back().time == 0.1 * step / 3.0);
        CHECK(entries.back().file == file);
    }
    CHECK_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST_CASE("parts share a time, and odd file names are escaped in the XML") {
    TempDir dir;
    const std::string path = dir.file("fluid.pvd");
    touch(dir.file("coarse_0.vti"));
    touch(dir.file("fine & <0>.vti"));
    PvdSeries series(path);
    series.add(2.5, "coarse_0.vti", 0);
    series.add(2.5, "fine & <0>.vti", 1);
    const auto entries = capsim::io::read_pvd(path);
    REQUIRE(entries.size() == 2);
    CHECK(entries[1].part == 1);
    CHECK(entries[1].file == "fine & <0>.vti");
    CHECK_THAT(content(path), Catch::Contains("fine &amp; &lt;0&gt;.vti"));
}

TEST_CASE(
    "a leftover temporary file from a crash leaves the .pvd valid, and a restart keeps entries up to t") {
    TempDir dir;
    const std::string path = dir.file("membrane.pvd");
    {
        PvdSeries series(path);
        for (int step = 0; step < 4; ++step) {
            const std::string file = numbered("m", step, ".vtp");
            touch(dir.file(file));
            series.add(step, file);
        }
    }
    // A crash in the middle of the next rewrite: the new text only half in the temporary file.
    const std::string complete = content(path);
    std::ofstream(path + ".tmp") << complete.substr(0, complete.size() / 2);
    CHECK(capsim::io::read_pvd(path).size() == 4);

    PvdSeries resumed(path, 2.0);
    const auto kept = capsim::io::read_pvd(path);
    REQUIRE(kept.size() == 3);
    CHECK(kept.back().time == 2.0);
    CHECK_FALSE(std::filesystem::exists(path + ".tmp"));
    touch(dir.file("m3b.vtp"));
    resumed.add(3.0, "m3b.vtp");
    CHECK(capsim::io::read_pvd(path).back().file == "m3b.vtp");

    // Without the restart option the collection starts afresh; a restart without a file starts empty.
    PvdSeries fresh(path);
    CHECK(capsim::io::read_pvd(path).empty());
    PvdSeries none(dir.file("none.pvd"), 5.0);
    CHECK(none.entries().empty());
}

TEST_CASE("bad additions to a .pvd are refused with the file and the values named") {
    TempDir dir;
    const std::string path = dir.file("s.pvd");
    PvdSeries series(path);
    CHECK_THROWS_WITH(series.add(0.0, "later.vtp"),
                      Catch::Contains("dataset 'later.vtp' added to '" + path + "' does not exist"));
    touch(dir.file("a.vtp"));
    series.add(1.0, "a.vtp");
    CHECK_THROWS_WITH(series.add(0.5, "a.vtp"),
                      Catch::Contains("time 0.5") && Catch::Contains("before the last entry's time 1"));
    CHECK(capsim::io::read_pvd(path).size() == 1);
    CHECK_THROWS_WITH(PvdSeries("/nonexistent-capsim-folder/s.pvd"),
                      Catch::Contains("cannot write '/nonexistent-capsim-folder/s.pvd'"));
}

TEST_CASE("reading a missing or malformed .pvd is refused with the path named") {
    TempDir dir;
    CHECK_THROWS_WITH(capsim::io::read_pvd(dir.file("none.pvd")),
                      Catch::Contains("none.pvd' does not exist"));
    const std::string broken = dir.file("broken.pvd");
    std::ofstream(broken) << "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"1\"";
    CHECK_THROWS_WITH(capsim::io::read_pvd(broken),
                      Catch::Contains("cannot parse ParaView collection '" + broken));
    const std::string no_time = dir.file("no_time.pvd");
    std::ofstream(no_time)
        << "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"x\" file=\"a.vtp\"/>"
           "</Collection></VTKFile>\n";
    CHECK_THROWS_WITH(capsim::io::read_pvd(no_time),
                      Catch::Contains("timestep of <DataSet> 0") && Catch::Contains("'x' is not a number"));
    const std::string half_part = dir.file("half_part.pvd");
    std::ofstream(half_part)
        << "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"1\" part=\"0.5\" "
           "file=\"a.vtp\"/></Collection></VTKFile>\n";
    CHECK_THROWS_WITH(capsim::io::read_pvd(half_part), Catch::Contains("'0.5' is not a part number"));
    // A resumed series refuses to drop a damaged collection silently.
    CHECK_THROWS_AS(PvdSeries(broken, 1.0), capsim::Error);
}
