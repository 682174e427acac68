find_package(cppzmq REQUIRED)
capsim_add_unit_test(test_protocol_codec SOURCES test_message.cpp test_codec.cpp test_step_messages.cpp test_setup_messages.cpp DEPS capsim::protocol)
capsim_add_unit_test(test_protocol_endpoint SOURCES test_endpoint.cpp DEPS capsim::protocol cppzmq)
capsim_add_unit_test(test_protocol_session SOURCES test_session.cpp DEPS capsim::protocol)
