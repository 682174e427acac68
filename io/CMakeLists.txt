# capsim::io: every file capsim writes or reads back (VTK XML for ParaView, .pvd series, HDF5 and CSV
# time series, the HDF5 exchange recording). The only module that includes HDF5 or VTK: both are linked
# PRIVATE and appear in no public header, so users of capsim::io never see their headers.
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML IOXMLParser)

capsim_add_module(io
    SOURCES src/field.cpp src/atomic_file.cpp src/vtk_support.cpp src/vtk_write.cpp src/vtk_read.cpp src/pvd.cpp
            src/time_series.cpp src/csv.cpp src/hdf5_support.cpp src/swmr_file.cpp src/hdf5_writers.cpp
            src/hdf5_reader.cpp src/state_file.cpp
    PUBLIC_DEPS capsim::core
    PRIVATE_DEPS HDF5::HDF5 ${VTK_LIBRARIES})
