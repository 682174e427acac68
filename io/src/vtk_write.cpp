// Writers for the two VTK XML formats capsim produces. VTK renders the file into a string (binary
// appended data, zlib, 64-bit block headers); the string is then put in place with one atomic rename.

#include "atomic_file.hpp"
#include "vtk_support.hpp"

#include "capsim/core/error.hpp"
#include "capsim/io/vtk.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkIdTypeArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkXMLImageDataWriter.h>
#include <vtkXMLPolyDataWriter.h>

#include <cmath>
#include <limits>

namespace capsim::io {

namespace {

void add_arrays(vtkDataSetAttributes* attributes, std::span<const FieldView> fields) {
    for (const auto& field : fields) {
        attributes->AddArray(detail::to_vtk_array(field));
    }
}

/// Renders `data` with `writer` into memory and writes the result to `path` atomically.
void write_xml(vtkXMLWriter* writer, vtkDataObject* data, const std::string& path) {
    vtkNew<detail::VtkMessages> messages;
    messages->watch(writer);
    writer->SetInputData(data);
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();
    writer->SetCompressorTypeToZLib();
    writer->SetHeaderTypeToUInt64();
    writer->WriteToOutputStringOn();
    const int written = writer->Write();
    CAPSIM_VERIFY(written == 1 && !messages->any(),
                  "VTK could not render '" << path
                                           << "': " << (messages->any() ? messages->text : "Write() failed"));
    detail::write_file_atomically(path, writer->GetOutputString());
}

} // namespace

std::size_t ImageGeometry::node_count() const {
    std::size_t count = 1;
    for (const int d : dims) {
        count *= d > 0 ? static_cast<std::size_t>(d) : 0;
    }
    return count;
}

void write_surface_vtp(const std::string& path, std::span<const double> nodes,
                       std::span<const std::int32_t> triangles, std::span<const FieldView> point_fields,
                       std::span<const FieldView> cell_fields) {
    const std::string what = "surface '" + path + "'";
    CAPSIM_VERIFY(nodes.size() % 3 == 0, what << ": the node array has " << nodes.size()
                                              << " values, not a multiple of 3 (x y z per node)");
    CAPSIM_VERIFY(triangles.size() % 3 == 0,
                  what << ": the triangle array has " << triangles.size() << " indices, not a multiple of 3");
    const std::size_t node_count = nodes.size() / 3;
    const std::size_t triangle_count = triangles.size() / 3;
    CAPSIM_VERIFY(node_count <= static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()),
                  what << ": " << node_count << " nodes exceed the int32 node indices");
    for (std::size_t i = 0; i < triangles.size(); ++i) {
        CAPSIM_VERIFY(triangles[i] >= 0 && static_cast<std::size_t>(triangles[i]) < node_count,
                      what << ": triangle " << i / 3 << " names node " << triangles[i] << "; nodes are 0 to "
                           << static_cast<long long>(node_count) - 1);
    }
    verify_fields(point_fields, node_count, "nodes", "point field", what);
    verify_fields(cell_fields, triangle_count, "triangles", "cell field", what);

    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(static_cast<vtkIdType>(node_count));
    for (std::size_t n = 0; n < node_count; ++n) {
        points->SetPoint(static_cast<vtkIdType>(n), nodes.data() + 3 * n);
    }
    vtkNew<vtkIdTypeArray> offsets;
    offsets->SetNumberOfValues(static_cast<vtkIdType>(triangle_count + 1));
    for (std::size_t t = 0; t <= triangle_count; ++t) {
        offsets->SetValue(static_cast<vtkIdType>(t), static_cast<vtkIdType>(3 * t));
    }
    vtkNew<vtkIdTypeArray> connectivity;
    connectivity->SetNumberOfValues(static_cast<vtkIdType>(triangles.size()));
    for (std::size_t i = 0; i < triangles.size(); ++i) {
        connectivity->SetValue(static_cast<vtkIdType>(i), triangles[i]);
    }
    vtkNew<vtkCellArray> cells;
    cells->SetData(offsets, connectivity);

    vtkNew<vtkPolyData> surface;
    surface->SetPoints(points);
    surface->SetPolys(cells);
    add_arrays(surface->GetPointData(), point_fields);
    add_arrays(surface->GetCellData(), cell_fields);

    vtkNew<vtkXMLPolyDataWriter> writer;
    write_xml(writer, surface, path);
}

void write_image_vti(const std::string& path, const ImageGeometry& geometry,
                     std::span<const FieldView> point_fields) {
    const std::string what = "lattice block '" + path + "'";
    for (int axis = 0; axis < 3; ++axis) {
        CAPSIM_VERIFY(geometry.dims[static_cast<std::size_t>(axis)] >= 1,
                      what << ": dims[" << axis << "] = " << geometry.dims[static_cast<std::size_t>(axis)]
                           << "; each axis needs at least 1 node");
        CAPSIM_VERIFY(std::isfinite(geometry.origin[static_cast<std::size_t>(axis)]),
                      what << ": origin[" << axis << "] = " << geometry.origin[static_cast<std::size_t>(axis)]
                           << " is not finite");
    }
    CAPSIM_VERIFY(std::isfinite(geometry.spacing) && geometry.spacing > 0.0,
                  what << ": spacing = " << geometry.spacing << "; it must be positive and finite");
    verify_fields(point_fields, geometry.node_count(), "nodes", "point field", what);

    vtkNew<vtkImageData> image;
    image->SetDimensions(geometry.dims.data());
    image->SetOrigin(geometry.origin.data());
    image->SetSpacing(geometry.spacing, geometry.spacing, geometry.spacing);
    add_arrays(image->GetPointData(), point_fields);

    vtkNew<vtkXMLImageDataWriter> writer;
    write_xml(writer, image, path);
}

} // namespace capsim::io
