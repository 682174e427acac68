# A project of its own that uses an installed capsim through its CMake package (test packaging:install).
cmake_minimum_required(VERSION 3.25)
project(capsim_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(capsim 0.1 REQUIRED)

add_executable(capsim_consumer main.cpp)
target_link_libraries(capsim_consumer PRIVATE capsim::membrane)
