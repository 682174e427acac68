find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)

capsim_add_module(membrane
    SOURCES src/mesh_generation.cpp src/mesh_checks.cpp src/mesh_io.cpp
            src/law.cpp src/neo_hookean.cpp src/skalak.cpp
            src/fem.cpp src/spring_network.cpp src/diagnostics.cpp src/participant.cpp
            src/spring_participant.cpp
    PUBLIC_DEPS capsim::core capsim::protocol
    PRIVATE_DEPS Eigen3::Eigen OpenMP::OpenMP_CXX)

capsim_add_app(capsim-membrane SOURCES app/main.cpp DEPS capsim::membrane)
capsim_add_app(capsim-membrane-spring SOURCES app/spring_main.cpp DEPS capsim::membrane)
