capsim_add_module(fluid
    SOURCES src/block.cpp src/collide_stream.cpp src/lattice_boltzmann.cpp src/immersed_boundary.cpp
            src/shear_flow.cpp
    PUBLIC_DEPS capsim::core
    PRIVATE_DEPS OpenMP::OpenMP_CXX)
