#include "temp_dir.hpp"

#include "capsim/core/error.hpp"
#include "capsim/io/vtk.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

using capsim::io::FieldView;
using capsim::io::test::TempDir;

namespace {

// An octahedron around an off-centre point: 6 nodes, 8 triangles, counter-clockwise seen from outside.
struct Octahedron {
    std::vector<double> nodes;
    std::vector<std::int32_t> triangles{0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4,
                                        2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
    Octahedron() {
        const std::array<std::array<double, 3>, 6> unit{
            {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}}};
        for (const auto& p : unit) {
            for (int c = 0; c < 3; ++c) {
                // Values with all 53 bits in use, so a lossy path (text, float32) would show.
                nodes.push_back(0.1 + std::sqrt(2.0) * p[static_cast<std::size_t>(c)] + 1e-3 * c);
            }
        }
    }
};

std::vector<double> ramp(std::size_t n, double scale) {
    std::vector<double> values(n);
    for (std::size_t i = 0; i < n; ++i) {
        values[i] = scale * std::sin(1.0 + static_cast<double>(i)) / 3.0;
    }
    return values;
}

} // namespace

// Tolerance: none. Arrays are written as binary Float64 (zlib is lossless), so every value must come back
// bit for bit.
TEST_CASE("a surface written as .vtp reads back through vtkXMLPolyDataReader unchanged") {
    TempDir dir;
    const Octahedron mesh;
    const auto velocity = ramp(6 * 3, 1e-3);
    const auto force = ramp(6 * 3, -7.5);
    const auto tension = ramp(8 * 2, 0.25);
    const auto area_change = ramp(8, 1e-6);
    const std::vector<FieldView> point_fields{{"velocity", 3, velocity}, {"force", 3, force}};
    const std::vector<FieldView> cell_fields{{"tensions", 2, tension}, {"area_change", 1, area_change}};
    const std::string path = dir.file("membrane_000010.vtp");
    capsim::io::write_surface_vtp(path, mesh.nodes, mesh.triangles, point_fields, cell_fields);
    CHECK_FALSE(std::filesystem::exists(path + ".tmp"));

    const auto surface = capsim::io::read_surface_vtp(path);
    CHECK(surface.nodes == mesh.nodes);
    CHECK(surface.triangles == mesh.triangles);
    REQUIRE(surface.point_fields.size() == 2);
    REQUIRE(surface.cell_fields.size() == 2);
    for (std::size_t f = 0; f < 2; ++f) {
        CHECK(surface.point_fields[f].name == point_fields[f].name);
        CHECK(surface.point_fields[f].components == point_fields[f].components);
        CHECK(surface.point_fields[f].values ==
              std::vector<double>(point_fields[f].values.begin(), point_fields[f].values.end()));
        CHECK(surface.cell_fields[f].name == cell_fields[f].name);
        CHECK(surface.cell_fields[f].components == cell_fields[f].components);
        CHECK(surface.cell_fields[f].values ==
              std::vector<double>(cell_fields[f].values.begin(), cell_fields[f].values.end()));
    }
    CHECK(capsim::io::find_field(surface.cell_fields, "area_change", "cell field").count() == 8);

    // What was read can be written again (a tool converting files): the second copy is identical.
    std::vector<FieldView> again_points;
    for (const auto& field : surface.point_fields) {
        again_points.push_back(field.view());
    }
    const std::string copy = dir.file("copy.vtp");
    capsim::io::write_surface_vtp(copy, surface.nodes, surface.triangles, again_points, {});
    const auto copied = capsim::io::read_surface_vtp(copy);
    CHECK(copied.nodes == mesh.nodes);
    CHECK(copied.point_fields[1].values == force);
    CHECK_THROWS_WITH(
        capsim::io::find_field(surface.point_fields, "forces", "point field"),
        Catch::StartsWith("unknown point field 'forces'; did you mean 'force'? allowed: velocity, force"));
}

TEST_CASE("a surface without fields round-trips, and rewriting a file replaces it") {
    TempDir dir;
    const Octahedron mesh;
    const std::string path = dir.file("s.vtp");
    const auto force = ramp(18, 1.0);
    const std::vector<FieldView> fields{{"force", 3, force}};
    capsim::io::write_surface_vtp(path, mesh.nodes, mesh.triangles, fields, {});
    capsim::io::write_surface_vtp(path, mesh.nodes, mesh.triangles, {}, {});
    const auto surface = capsim::io::read_surface_vtp(path);
    CHECK(surface.node_count() == 6);
    CHECK(surface.triangle_count() == 8);
    CHECK(surface.point_fields.empty());
    CHECK(surface.cell_fields.empty());
}

TEST_CASE("a lattice block written as .vti reads back through vtkXMLImageDataReader unchanged") {
    TempDir dir;
    const capsim::io::ImageGeometry geometry{{5, 4, 3}, {0.5, -1.25, 1.0 / 3.0}, 0.1};
    const std::size_t n = geometry.node_count();
    REQUIRE(n == 60);
    std::vector<double> density(n);
    std::vector<double> velocity(3 * n);
    // Each node's values encode its (i, j, k), so a transposed layout would fail the comparison.
    for (int k = 0; k < 3; ++k) {
        for (int j = 0; j < 4; ++j) {
            for (int i = 0; i < 5; ++i) {
                const auto node = static_cast<std::size_t>(i + 5 * (j + 4 * k));
                density[node] = 1.0 + 1e-3 * i + 1e-5 * j + 1e-7 * k;
                velocity[3 * node + 0] = i / 7.0;
                velocity[3 * node + 1] = j / 7.0;
                velocity[3 * node + 2] = k / 7.0;
            }
        }
    }
    const std::vector<FieldView> fields{{"density", 1, density}, {"velocity", 3, velocity}};
    const std::string path = dir.file("fine_000010.vti");
    capsim::io::write_image_vti(path, geometry, fields);

    const auto image = capsim::io::read_image_vti(path);
    CHECK(image.geometry.dims == geometry.dims);
    // Origin and spacing travel as XML text; VTK prints them to full double precision, so exact too.
    CHECK(image.geometry.origin == geometry.origin);
    CHECK(image.geometry.spacing == geometry.spacing);
    REQUIRE(image.point_fields.size() == 2);
    CHECK(image.point_fields[0].name == "density");
    CHECK(image.point_fields[0].values == density);
    CHECK(image.point_fields[1].name == "velocity");
    CHECK(image.point_fields[1].components == 3);
    CHECK(image.point_fields[1].values == velocity);
}

TEST_CASE("writing a field of the wrong size is refused, naming the field and the sizes") {
    TempDir dir;
    const Octahedron mesh;
    const std::vector<double> short_velocity(17);
    const std::vector<FieldView> point_fields{{"velocity", 3, short_velocity}};
    const std::string path = dir.file("bad.vtp");
    CHECK_THROWS_WITH(capsim::io::write_surface_vtp(path, mesh.nodes, mesh.triangles, point_fields, {}),
                      Catch::Contains("point field 'velocity'") && Catch::Contains("has 17 values") &&
                          Catch::Contains("3 components x 6 nodes = 18") && Catch::Contains(path));
    const std::vector<double> tensions(7);
    const std::vector<FieldView> cell_fields{{"tensions", 1, tensions}};
    CHECK_THROWS_WITH(capsim::io::write_surface_vtp(path, mesh.nodes, mesh.triangles, {}, cell_fields),
                      Catch::Contains("cell field 'tensions'") &&
                          Catch::Contains("1 components x 8 triangles"));
    const std::vector<double> density(59);
    const std::vector<FieldView> image_fields{{"density", 1, density}};
    CHECK_THROWS_WITH(
        capsim::io::write_image_vti(dir.file("bad.vti"), {{5, 4, 3}, {0, 0, 0}, 1.0}, image_fields),
        Catch::Contains("point field 'density'") && Catch::Contains("x 60 nodes"));
    CHECK_FALSE(std::filesystem::exists(path));
}

TEST_CASE("bad surfaces and geometries are refused with the culprit named") {
    TempDir dir;
    Octahedron mesh;
    mesh.triangles[7] = 6;
    CHECK_THROWS_WITH(capsim::io::write_surface_vtp(dir.file("a.vtp"), mesh.nodes, mesh.triangles, {}, {}),
                      Catch::Contains("triangle 2 names node 6; nodes are 0 to 5"));
    const std::vector<double> nodes(10);
    CHECK_THROWS_WITH(capsim::io::write_surface_vtp(dir.file("a.vtp"), nodes, {}, {}, {}),
                      Catch::Contains("10 values, not a multiple of 3"));
    const std::vector<double> one(1);
    const std::vector<FieldView> twice{{"p", 1, one}, {"p", 1, one}};
    CHECK_THROWS_WITH(capsim::io::write_image_vti(dir.file("a.vti"), {}, twice),
                      Catch::Contains("two point fields named 'p'"));
    CHECK_THROWS_WITH(capsim::io::write_image_vti(dir.file("a.vti"), {{4, 0, 4}, {0, 0, 0}, 1.0}, {}),
                      Catch::Contains("dims[1] = 0"));
    CHECK_THROWS_WITH(capsim::io::write_image_vti(dir.file("a.vti"), {{1, 1, 1}, {0, 0, 0}, -2.0}, {}),
                      Catch::Contains("spacing = -2"));
}

TEST_CASE("an unwritable path is refused with the path named") {
    const Octahedron mesh;
    const std::string path = "/nonexistent-capsim-folder/membrane.vtp";
    CHECK_THROWS_WITH(capsim::io::write_surface_vtp(path, mesh.nodes, mesh.triangles, {}, {}),
                      Catch::Contains("cannot write '" + path + "'") && Catch::Contains("No such file"));
    CHECK_THROWS_AS(capsim::io::write_image_vti("/nonexistent-capsim-folder/b.vti", {}, {}), capsim::Error);
}

TEST_CASE("reading a missing or damaged VTK file is refused with the path named") {
    TempDir dir;
    CHECK_THROWS_WITH(capsim::io::read_surface_vtp(dir.file("missing.vtp")),
                      Catch::Contains("missing.vtp' does not exist"));
    CHECK_THROWS_WITH(capsim::io::read_image_vti(dir.file("missing.vti")),
                      Catch::Contains("missing.vti' does not exist"));

    const Octahedron mesh;
    const std::string path = dir.file("cut.vtp");
    const auto force = ramp(18, 1.0);
    const std::vector<FieldView> fields{{"force", 3, force}};
    capsim::io::write_surface_vtp(path, mesh.nodes, mesh.triangles, fields, {});
    const auto size = std::filesystem::file_size(path);
    std::filesystem::resize_file(path, size / 2);
    CHECK_THROWS_WITH(capsim::io::read_surface_vtp(path),
                      Catch::Contains("cannot read VTK surface '" + path + "'"));

    const std::string garbage = dir.file("garbage.vti");
    std::ofstream(garbage) << "not a VTK file\n";
    CHECK_THROWS_WITH(capsim::io::read_image_vti(garbage),
                      Catch::Contains("cannot read VTK image '" + garbage + "'"));
}
