// Readers for the VTK XML files, through VTK's own XML readers (so a round trip also proves that VTK,
// and hence ParaView, accepts what the writers produce).

#include "atomic_file.hpp"
#include "vtk_support.hpp"

#include "capsim/core/error.hpp"
#include "capsim/io/vtk.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLPolyDataReader.h>

#include <cmath>

namespace capsim::io {

namespace {

/// Runs `reader` on `path`, turning any VTK error or warning into a capsim::Error naming the path.
void read_xml(vtkXMLReader* reader, const std::string& path, const std::string& what) {
    detail::verify_file_exists(path, what);
    vtkNew<detail::VtkMessages> messages;
    messages->watch(reader);
    reader->SetReaderErrorObserver(messages);
    reader->SetParserErrorObserver(messages);
    reader->SetFileName(path.c_str());
    reader->Update();
    CAPSIM_VERIFY(!messages->any() && reader->GetErrorCode() == 0,
                  "cannot read " << what << " '" << path
                                 << "': " << (messages->any() ? messages->text : "the VTK reader failed"));
}

} // namespace

SurfaceData read_surface_vtp(const std::string& path) {
    vtkNew<vtkXMLPolyDataReader> reader;
    read_xml(reader, path, "VTK surface");
    vtkPolyData* surface = reader->GetOutput();
    const std::string where = "VTK surface '" + path + "'";
    CAPSIM_VERIFY(surface->GetNumberOfVerts() == 0 && surface->GetNumberOfLines() == 0 &&
                      surface->GetNumberOfStrips() == 0,
                  where << " holds vertices, lines or strips (" << surface->GetNumberOfVerts() << ", "
                        << surface->GetNumberOfLines() << ", " << surface->GetNumberOfStrips()
                        << "); capsim reads triangles only");

    SurfaceData data;
    const vtkIdType node_count = surface->GetNumberOfPoints();
    data.nodes.resize(3 * static_cast<std::size_t>(node_count));
    for (vtkIdType n = 0; n < node_count; ++n) {
        surface->GetPoint(n, data.nodes.data() + 3 * n);
    }
    vtkCellArray* polys = surface->GetPolys();
    const vtkIdType triangle_count = polys->GetNumberOfCells();
    data.triangles.reserve(3 * static_cast<std::size_t>(triangle_count));
    vtkNew<vtkIdList> corners;
    for (vtkIdType t = 0; t < triangle_count; ++t) {
        polys->GetCellAtId(t, corners);
        CAPSIM_VERIFY(corners->GetNumberOfIds() == 3, where << ": polygon " << t << " has "
                                                            << corners->GetNumberOfIds()
                                                            << " corners; capsim reads triangles only");
        for (vtkIdType c = 0; c < 3; ++c) {
            data.triangles.push_back(static_cast<std::int32_t>(corners->GetId(c)));
        }
    }
    data.point_fields = detail::from_vtk_arrays(surface->GetPointData(), "point data of " + where);
    data.cell_fields = detail::from_vtk_arrays(surface->GetCellData(), "cell data of " + where);
    return data;
}

ImageData read_image_vti(const std::string& path) {
    vtkNew<vtkXMLImageDataReader> reader;
    read_xml(reader, path, "VTK image");
    vtkImageData* image = reader->GetOutput();
    const std::string where = "VTK image '" + path + "'";

    const double* spacing = image->GetSpacing();
    // One spacing per lattice: the axes must agree to round-off of the value stored in the file.
    const double tolerance = 1e-12 * std::abs(spacing[0]);
    CAPSIM_VERIFY(std::abs(spacing[1] - spacing[0]) <= tolerance &&
                      std::abs(spacing[2] - spacing[0]) <= tolerance,
                  where << " has spacing (" << spacing[0] << ", " << spacing[1] << ", " << spacing[2]
                        << "); capsim reads one spacing on all axes");
    ImageData data;
    int extent[6];
    image->GetExtent(extent);
    const double* origin = image->GetOrigin();
    for (std::size_t axis = 0; axis < 3; ++axis) {
        data.geometry.dims[axis] = extent[2 * axis + 1] - extent[2 * axis] + 1;
        // The origin of a VTK image is the position of index 0; the first node is at the extent's start.
        data.geometry.origin[axis] = origin[axis] + extent[2 * axis] * spacing[axis];
    }
    data.geometry.spacing = spacing[0];
    data.point_fields = detail::from_vtk_arrays(image->GetPointData(), "point data of " + where);
    return data;
}

} // namespace capsim::io
