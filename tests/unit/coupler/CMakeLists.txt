capsim_add_unit_test(test_coupler_case SOURCES test_case_file.cpp test_derived_parameters.cpp test_case_capsules.cpp test_case_fluid_ranks.cpp test_viscosity_contrast.cpp
                     test_suspension.cpp
                     test_membrane_participants.cpp test_physical_units.cpp test_stretch_test.cpp test_work_ahead.cpp
                     DEPS capsim::coupler capsim::fluid)
# The defaults are compared with the default case, cases/default.toml.
target_compile_definitions(test_coupler_case PRIVATE CAPSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
capsim_add_unit_test(test_coupler_motion SOURCES test_motion_mode.cpp test_mesh_drift.cpp test_steadiness.cpp
                     DEPS capsim::coupler capsim::io)
capsim_add_unit_test(test_coupler_volume SOURCES test_volume_budget.cpp DEPS capsim::coupler)
capsim_add_unit_test(test_coupler_integrator SOURCES test_integrator.cpp DEPS capsim::coupler)
capsim_add_unit_test(test_coupler_checkpoints SOURCES test_checkpoints.cpp DEPS capsim::coupler)
# The coupling loop in one process against the launcher's run of the same case (it runs ./capsim run).
capsim_add_unit_test(test_coupler_in_process SOURCES test_in_process.cpp
                     DEPS capsim::coupler capsim::fluid_participant capsim::membrane_participant capsim::io)
target_compile_definitions(test_coupler_in_process PRIVATE CAPSIM_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                           CAPSIM_TEST_BUILD_DIR="${CMAKE_BINARY_DIR}")
