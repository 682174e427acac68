capsim_add_unit_test(test_coupler_case SOURCES test_case_file.cpp test_derived_parameters.cpp DEPS capsim::coupler)
capsim_add_unit_test(test_coupler_motion SOURCES test_motion_mode.cpp DEPS capsim::coupler)
capsim_add_unit_test(test_coupler_volume SOURCES test_volume_budget.cpp DEPS capsim::coupler)
capsim_add_unit_test(test_coupler_integrator SOURCES test_integrator.cpp DEPS capsim::coupler)
