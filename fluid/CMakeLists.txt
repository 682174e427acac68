capsim_add_module(fluid
    SOURCES src/block.cpp src/collide_stream.cpp src/population_capture.cpp src/lattice_boltzmann.cpp
            src/immersed_boundary.cpp src/refinement.cpp src/interface_planes.cpp src/shear_flow.cpp
            src/participant.cpp
    PUBLIC_DEPS capsim::core capsim::protocol
    PRIVATE_DEPS capsim::io OpenMP::OpenMP_CXX)

capsim_add_app(capsim-fluid SOURCES app/main.cpp DEPS capsim::fluid)
