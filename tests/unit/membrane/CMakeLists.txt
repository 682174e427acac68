capsim_add_unit_test(test_membrane_law SOURCES test_law.cpp DEPS capsim::membrane)
