cmake_minimum_required(VERSION 3.25)
project(capsim VERSION 0.1.0 DESCRIPTION "Co-simulation of liquid-filled elastic capsules in shear flow"
        LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CAPSIM_WERROR "Treat compiler warnings as errors (CI and ./capsim test turn this on)" OFF)
option(CAPSIM_NATIVE "Tune the executables for this machine's processor (-march=native)" OFF)
option(CAPSIM_BUILD_TESTS "Build the Catch2 tests" ON)
option(CAPSIM_BUILD_BENCH "Build the benchmarks in bench/" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(CapsimModule)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# Open MPI from Debian: the fluid on several ranks (fluid_ranks).
set(MPI_CXX_SKIP_MPICXX ON) # the C interface only: the C++ bindings are deprecated
find_package(MPI REQUIRED COMPONENTS CXX)

# Modules, in dependency order. A module is a folder with include/capsim/<module>/, src/ and its own
# CMakeLists.txt that declares the target capsim::<module> through capsim_add_module().
set(CAPSIM_MODULES core io protocol recording membrane fluid fluid_ranks coupler replay)
foreach(module IN LISTS CAPSIM_MODULES)
    add_subdirectory(${module})
endforeach()
capsim_install_package()
install(FILES LICENSE CITATION.cff README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

if(CAPSIM_BUILD_BENCH)
    add_subdirectory(bench)
endif()

# The physics never links ZeroMQ, not even through the protocol (docs/architecture.md, modules): checked here
# on the link graph, and on the built programs by the test build:physics_without_zeromq.
set(capsim_physics_targets capsim_fluid capsim_fluid_ranks capsim_capsule capsim_membrane)
if(CAPSIM_BUILD_BENCH)
    list(APPEND capsim_physics_targets bench_lbm bench_ibm bench_refinement bench_membrane)
endif()
capsim_forbid_links(TARGETS ${capsim_physics_targets}
                    FORBIDDEN capsim_protocol capsim::protocol cppzmq cppzmq-static libzmq libzmq-static zmq)

if(CAPSIM_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()