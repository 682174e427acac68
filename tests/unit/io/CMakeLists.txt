capsim_add_unit_test(test_io
    SOURCES test_vtk.cpp test_pvd.cpp test_csv.cpp test_hdf5.cpp test_crash.cpp test_headers.cpp test_state_file.cpp
            test_short_write.cpp
    DEPS capsim::io)

# The files also open in Python's h5py (Debian's python3-h5py): a helper writes a closed, a killed and a
# recording file, and a script reads them. Skipped (77) when /usr/bin/python3 or h5py is missing.
add_executable(io_write_samples write_samples.cpp)
target_link_libraries(io_write_samples PRIVATE capsim_options capsim::io)
set_target_properties(io_write_samples PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/tests")
find_program(CAPSIM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(CAPSIM_PYTHON3)
    add_test(NAME io_h5py_reads_capsim_files
             COMMAND "${CAPSIM_PYTHON3}" "${CMAKE_CURRENT_SOURCE_DIR}/check_h5py.py" $<TARGET_FILE:io_write_samples>)
    set_tests_properties(io_h5py_reads_capsim_files PROPERTIES LABELS "unit" SKIP_RETURN_CODE 77)
endif()
