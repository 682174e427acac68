// Plain-text Object File Format (.off): the only file code of the membrane library.
//
//   OFF
//   N T 0            (node, face and edge counts; the edge count is ignored)
//   x y z            N lines
//   3 i j k          T lines, indices from 0; anything after k on the line (a colour) is ignored
// Lines starting with '#' and blank lines are skipped.

#include "capsim/core/error.hpp"
#include "capsim/core/names.hpp"
#include "capsim/membrane/mesh.hpp"

#include <array>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace capsim::membrane {
namespace {

const std::array<std::string, 1> mesh_formats{".off"};

void verify_format(const std::string& path) {
    const std::string extension = std::filesystem::path(path).extension().string();
    CAPSIM_VERIFY(extension == ".off",
                  "mesh file '" << path
                                << "': " << unknown_name_message("mesh format", extension, mesh_formats));
}

/// Reads the significant lines of a file one at a time, remembering the line number for messages.
class LineReader {
public:
    explicit LineReader(const std::string& path)
        : path_(path)
        , in_(path) {
        CAPSIM_VERIFY(in_.good(), "cannot open mesh file '" << path << "'");
    }
    /// The next non-blank, non-comment line as a stream; `what` says what was expected, for the message.
    std::istringstream next(const char* what) {
        std::string line;
        while (std::getline(in_, line)) {
            ++line_number_;
            const auto first = line.find_first_not_of(" \t\r");
            if (first != std::string::npos && line[first] != '#') {
                return std::istringstream(line.substr(first));
            }
        }
        fail_here(std::string("ended early: expected ") + what);
    }
    [[noreturn]] void fail_here(const std::string& problem) const {
        fail("mesh file '" + path_ + "' line " + std::to_string(line_number_) + ": " + problem);
    }

private:
    std::string path_;
    std::ifstream in_;
    std::size_t line_number_ = 0;
};

} // namespace

TriangleMesh read_mesh(const std::string& path) {
    verify_format(path);
    LineReader reader(path);
    auto header = reader.next("the OFF header");
    std::string keyword;
    header >> keyword;
    if (keyword != "OFF") {
        reader.fail_here("expected the keyword OFF, got '" + keyword + "'");
    }
    std::int64_t node_count = -1;
    std::int64_t face_count = -1;
    if (!(header >> node_count)) { // the counts may follow OFF on the same line or come on the next
        header = reader.next("the node and face counts");
        header >> node_count;
    }
    if (!(header >> face_count) || node_count < 3 || face_count < 1 ||
        node_count > std::numeric_limits<std::int32_t>::max() ||
        face_count > std::numeric_limits<std::int32_t>::max()) {
        reader.fail_here("expected node and face counts (N >= 3, T >= 1, both below 2^31)");
    }
    TriangleMesh mesh;
    mesh.nodes.resize(3 * static_cast<std::size_t>(node_count));
    for (std::int64_t i = 0; i < node_count; ++i) {
        auto line = reader.next("a node line 'x y z'");
        double* x = &mesh.nodes[3 * static_cast<std::size_t>(i)];
        if (!(line >> x[0] >> x[1] >> x[2])) {
            reader.fail_here("node " + std::to_string(i) + ": expected three coordinates 'x y z'");
        }
    }
    mesh.triangles.resize(3 * static_cast<std::size_t>(face_count));
    for (std::int64_t t = 0; t < face_count; ++t) {
        auto line = reader.next("a face line '3 i j k'");
        int corners = 0;
        if (!(line >> corners) || corners != 3) {
            reader.fail_here("face " + std::to_string(t) + " has " + std::to_string(corners) +
                             " corners; capsim reads triangle meshes only (faces '3 i j k')");
        }
        std::int32_t* v = &mesh.triangles[3 * static_cast<std::size_t>(t)];
        if (!(line >> v[0] >> v[1] >> v[2])) {
            reader.fail_here("face " + std::to_string(t) + ": expected three node indices");
        }
    }
    try {
        verify_closed_surface(mesh);
    } catch (const Error& e) {
        fail("mesh file '" + path + "' is not a valid capsule surface: " + e.what());
    }
    return mesh;
}

void write_mesh(const std::string& path, const TriangleMesh& mesh) {
    verify_format(path);
    std::ofstream out(path);
    CAPSIM_VERIFY(out.good(), "cannot open mesh file '" << path << "' for writing");
    out.precision(17);
    out << "OFF\n# capsim membrane mesh: counter-clockwise triangles seen from outside\n"
        << mesh.node_count() << ' ' << mesh.triangle_count() << " 0\n";
    for (std::size_t i = 0; i < mesh.node_count(); ++i) {
        out << mesh.nodes[3 * i] << ' ' << mesh.nodes[3 * i + 1] << ' ' << mesh.nodes[3 * i + 2] << '\n';
    }
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        out << "3 " << mesh.triangles[3 * t] << ' ' << mesh.triangles[3 * t + 1] << ' '
            << mesh.triangles[3 * t + 2] << '\n';
    }
    out.flush();
    CAPSIM_VERIFY(out.good(), "writing mesh file '" << path << "' failed");
}

} // namespace capsim::membrane
