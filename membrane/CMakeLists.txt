find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)

capsim_add_module(membrane
    SOURCES src/law.cpp src/neo_hookean.cpp src/skalak.cpp
    PUBLIC_DEPS capsim::core
    PRIVATE_DEPS Eigen3::Eigen OpenMP::OpenMP_CXX)
