// The public headers of capsim::io keep HDF5 and VTK to themselves (STYLE item 10): including all of them
// must not pull in either library's headers. (This file also compiles without their include paths, which
// capsim::io does not pass on.)

#include "capsim/io/field.hpp"
#include "capsim/io/hdf5.hpp"
#include "capsim/io/pvd.hpp"
#include "capsim/io/time_series.hpp"
#include "capsim/io/vtk.hpp"

#include <catch2/catch.hpp>

#if defined(H5_VERS_MAJOR) || defined(H5public_H)
#error "a public capsim::io header includes HDF5"
#endif
#if defined(VTK_MAJOR_VERSION) || defined(vtkObject_h)
#error "a public capsim::io header includes VTK"
#endif

TEST_CASE("the time-series back ends share one interface") {
    STATIC_REQUIRE(std::is_base_of_v<capsim::io::TimeSeriesWriter, capsim::io::Hdf5TimeSeries>);
    STATIC_REQUIRE(std::is_base_of_v<capsim::io::TimeSeriesWriter, capsim::io::CsvTimeSeries>);
}
