#pragma once
// VTK XML files for ParaView: the membrane surface as PolyData (.vtp) and a lattice block as ImageData
// (.vti), written through VTK's XML writers (binary appended data, zlib-compressed, Float64 arrays), and
// read back through VTK's XML readers into plain structs.
//
// A file is written to "<path>.tmp" and renamed onto <path> when complete, so a reader (ParaView, a .pvd
// series, a restarted run) never meets a half-written file, even when the writer is killed mid-write.

#include "capsim/io/field.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace capsim::io {

/// Writes a triangulated surface: `nodes` (3N, x y z per node), `triangles` (3T node indices, counter-
/// clockwise seen from outside), fields per node (velocity, force) and per triangle (tensions, area
/// change). Throws capsim::Error for a field whose size does not match N or T, a node index outside
/// [0, N), or a path that cannot be written, naming the field, triangle or path.
void write_surface_vtp(const std::string& path, std::span<const double> nodes,
                       std::span<const std::int32_t> triangles, std::span<const FieldView> point_fields,
                       std::span<const FieldView> cell_fields);

/// A surface read back from a .vtp file.
struct SurfaceData {
    std::vector<double> nodes;           // 3N
    std::vector<std::int32_t> triangles; // 3T
    std::vector<Field> point_fields;     // in file order
    std::vector<Field> cell_fields;      // in file order
    std::size_t node_count() const { return nodes.size() / 3; }
    std::size_t triangle_count() const { return triangles.size() / 3; }
};

/// Reads a .vtp written by write_surface_vtp (or any PolyData made of triangles only). Throws
/// capsim::Error naming the path when the file is missing or unreadable, or holds other cells than
/// triangles.
SurfaceData read_surface_vtp(const std::string& path);

/// A block of lattice nodes: dims node counts; node (i, j, k) sits at origin + (i, j, k) * spacing (the
/// caller passes the position of node (0, 0, 0), for a lattice of cell centres the first centre).
struct ImageGeometry {
    std::array<int, 3> dims{1, 1, 1};
    std::array<double, 3> origin{0.0, 0.0, 0.0};
    double spacing = 1.0;

    std::size_t node_count() const;
};

/// Writes a lattice block; each field holds components values per node, nodes ordered with i fastest
/// (node index i + nx * (j + ny * k)). Throws capsim::Error for dims < 1, a spacing that is not positive
/// and finite, a field of the wrong size, or a path that cannot be written.
void write_image_vti(const std::string& path, const ImageGeometry& geometry,
                     std::span<const FieldView> point_fields);

/// A lattice block read back from a .vti file.
struct ImageData {
    ImageGeometry geometry;
    std::vector<Field> point_fields; // in file order
};

/// Reads a .vti with one spacing on all axes (what write_image_vti writes). Throws capsim::Error naming
/// the path when the file is missing or unreadable, or when its spacing differs between axes.
ImageData read_image_vti(const std::string& path);

} // namespace capsim::io
