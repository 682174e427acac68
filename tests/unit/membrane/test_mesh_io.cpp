// Reading and writing .off meshes.

#include "capsim/core/error.hpp"
#include "capsim/membrane/mesh.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

using namespace capsim::membrane;
using Catch::Matchers::Contains;

namespace {

/// A file name unique to this process and tag, removed when the object goes.
class TemporaryFile {
public:
    explicit TemporaryFile(const std::string& tag, const std::string& extension = ".off")
        : path_(std::filesystem::temp_directory_path() /
                ("capsim-test-" + tag + "-" + std::to_string(::getpid()) + extension)) {}
    ~TemporaryFile() { std::filesystem::remove(path_); }
    TemporaryFile(const TemporaryFile&) = delete;
    TemporaryFile& operator=(const TemporaryFile&) = delete;
    std::string path() const { return path_.string(); }
    void write(const std::string& text) const { std::ofstream(path_) << text; }

private:
    std::filesystem::path path_;
};

const char* tetrahedron_off = R"(OFF
# a tetrahedron, outward
4 4 0
0 0 0
1 0 0
0 1 0
0 0 1
3 0 2 1
3 0 1 3
3 0 3 2
3 1 2 3
)";

} // namespace

TEST_CASE("a mesh written as .off reads back identically") {
    const TriangleMesh mesh = make_oblate_spheroid(BasePolyhedron::icosahedron, 2, 12.0, 0.5);
    const TemporaryFile file("roundtrip");
    write_mesh(file.path(), mesh);
    const TriangleMesh back = read_mesh(file.path());
    CHECK(back.triangles == mesh.triangles);
    CHECK(back.nodes == mesh.nodes); // 17 significant digits round-trip a double exactly
}

TEST_CASE("a hand-written .off with comments and the counts on the OFF line reads") {
    const TemporaryFile file("hand");
    file.write(tetrahedron_off);
    const TriangleMesh mesh = read_mesh(file.path());
    CHECK(mesh.node_count() == 4);
    CHECK(mesh.triangle_count() == 4);
    const TemporaryFile same_line("same-line");
    same_line.write("OFF 4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3 255 0 0\n");
    CHECK(read_mesh(same_line.path()).triangles == mesh.triangles);
}

TEST_CASE("bad mesh files are refused with the file, the line and the problem") {
    const TemporaryFile file("bad");
    SECTION("not OFF") {
        file.write("PLY\n");
        CHECK_THROWS_WITH(read_mesh(file.path()), Contains("line 1") && Contains("expected the keyword OFF"));
    }
    SECTION("a quad face") {
        file.write("OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
        CHECK_THROWS_WITH(read_mesh(file.path()), Contains("line 7") && Contains("face 0 has 4 corners"));
    }
    SECTION("a truncated file") {
        file.write("OFF\n4 4 0\n0 0 0\n1 0 0\n");
        CHECK_THROWS_WITH(read_mesh(file.path()), Contains("ended early") && Contains("node line"));
    }
    SECTION("a bad coordinate") {
        file.write("OFF\n4 4 0\n0 0 0\n1 zero 0\n");
        CHECK_THROWS_WITH(read_mesh(file.path()), Contains("line 4") && Contains("node 1"));
    }
    SECTION("an open surface is refused by the validation") {
        file.write("OFF\n4 3 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n");
        CHECK_THROWS_WITH(read_mesh(file.path()),
                          Contains("not a valid capsule surface") && Contains("open"));
    }
    SECTION("a missing file") {
        CHECK_THROWS_WITH(read_mesh("/nonexistent/capsule.off"), Contains("cannot open mesh file"));
    }
}

TEST_CASE("an unknown mesh format is refused with the allowed formats") {
    CHECK_THROWS_WITH(read_mesh("capsule.of"), Contains("unknown mesh format '.of'; did you mean '.off'?"));
    const TemporaryFile file("format", ".stl");
    CHECK_THROWS_WITH(write_mesh(file.path(), make_sphere(BasePolyhedron::octahedron, 0, 1.0)),
                      Contains("allowed: .off"));
}
