find_package(cppzmq REQUIRED)

capsim_add_module(protocol
    SOURCES src/message.cpp src/codec.cpp src/endpoint.cpp src/curve.cpp src/session.cpp src/participant_main.cpp
            src/shared_segment.cpp
    PUBLIC_DEPS capsim::core
    PRIVATE_DEPS cppzmq)
