find_package(cppzmq REQUIRED)

capsim_add_module(protocol
    SOURCES src/message.cpp src/codec.cpp src/endpoint.cpp src/curve.cpp src/session.cpp src/participant_main.cpp
            src/shared_segment.cpp src/in_process_link.cpp src/step_messages.cpp src/setup_messages.cpp src/control_messages.cpp
    PUBLIC_DEPS capsim::core
    PRIVATE_DEPS cppzmq)

# The protocol's vocabulary that the physics names (the kernels, the population precisions): headers only,
# no ZeroMQ, so that capsim::fluid and capsim::membrane name it without linking the protocol.
add_library(capsim_protocol_names INTERFACE)
add_library(capsim::protocol_names ALIAS capsim_protocol_names)
target_include_directories(capsim_protocol_names INTERFACE "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
capsim_install_library(capsim_protocol_names protocol_names "${CMAKE_CURRENT_SOURCE_DIR}/include")
