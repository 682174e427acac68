find_package(cppzmq REQUIRED)

capsim_add_module(protocol
    SOURCES src/message.cpp src/codec.cpp src/endpoint.cpp src/curve.cpp src/session.cpp src/serve.cpp src/participant_main.cpp
            src/shared_segment.cpp src/doorbell.cpp src/endpoint_refusals.cpp src/in_process_link.cpp src/step_messages.cpp src/setup_messages.cpp src/control_messages.cpp
    PUBLIC_DEPS capsim::core
    PRIVATE_DEPS cppzmq)

# The protocol's vocabulary that the physics names (the kernels, the population precisions): headers only,
# no ZeroMQ, so that capsim::fluid and capsim::membrane name it without linking the protocol.
add_library(capsim_protocol_names INTERFACE)
add_library(capsim::protocol_names ALIAS capsim_protocol_names)
target_include_directories(capsim_protocol_names INTERFACE "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
capsim_install_library(capsim_protocol_names protocol_names "${CMAKE_CURRENT_SOURCE_DIR}/include")

# The run's contract (run_contract.env, which the launcher sources) as C++ constants: one line per value.
set(run_contract_env "${CMAKE_CURRENT_SOURCE_DIR}/run_contract.env")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${run_contract_env}")
file(STRINGS "${run_contract_env}" run_contract_lines REGEX "^capsim_[a-z_]+=")
set(run_contract_values "")
foreach(line IN LISTS run_contract_lines)
    string(REGEX MATCH "^capsim_([a-z_]+)=(.*)$" matched "${line}")
    set(name "${CMAKE_MATCH_1}")
    set(value "${CMAKE_MATCH_2}")
    if(value MATCHES "^[0-9]+$")
        string(APPEND run_contract_values "inline constexpr int ${name} = ${value};\n")
    else()
        string(APPEND run_contract_values "inline constexpr std::string_view ${name} = \"${value}\";\n")
    endif()
endforeach()
set(run_contract_header "${CMAKE_CURRENT_BINARY_DIR}/generated/capsim/protocol/run_contract_values.hpp")
file(CONFIGURE OUTPUT "${run_contract_header}" CONTENT
"#pragma once
// Made by the build from protocol/run_contract.env; do not edit.
#include <string_view>
namespace capsim::protocol::run_contract::values {
${run_contract_values}} // namespace capsim::protocol::run_contract::values
")
target_include_directories(capsim_protocol PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>")
target_include_directories(capsim_protocol_names INTERFACE "$<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>")
install(FILES "${run_contract_header}" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/capsim/protocol)
