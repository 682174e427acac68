capsim_add_unit_test(test_core SOURCES test_error.cpp test_names.cpp test_json.cpp DEPS capsim::core)
