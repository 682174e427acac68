find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)

# The membrane's physics (capsim::membrane: meshes, laws, finite elements, the spring network, shape
# diagnostics) links no ZeroMQ; the participant adapters of both solvers are a target of their own.
capsim_add_module(membrane
    SOURCES src/mesh_generation.cpp src/mesh_checks.cpp src/mesh_io.cpp
            src/law.cpp src/neo_hookean.cpp src/skalak.cpp
            src/fem.cpp src/spring_network.cpp src/diagnostics.cpp
    PUBLIC_DEPS capsim::core
    PRIVATE_DEPS Eigen3::Eigen OpenMP::OpenMP_CXX)

capsim_add_module(membrane_participant
    SOURCES src/participant.cpp src/spring_participant.cpp
    PUBLIC_DEPS capsim::membrane capsim::protocol)

capsim_add_app(capsim-membrane SOURCES app/main.cpp DEPS capsim::membrane_participant)
capsim_add_app(capsim-membrane-spring SOURCES app/spring_main.cpp DEPS capsim::membrane_participant)
