# Integration tests: the real executables started by ./capsim run, over real sockets (run_tests.py).
# They need Debian's python3 with h5py, numpy and pyzmq (the launcher installs them).
set(CAPSIM_PYTHON /usr/bin/python3)
set(integration_tests
    tiny_ipc tiny_tcp tiny_two_grids swap_membrane bad_case plot_bad_input sweep bisect sweep_slurm case_names
    refuse_version refuse_node_count refuse_units participant_error
    kill_membrane kill_fluid stuck_membrane interrupt hangup launcher_killed two_runs deep_run_folder
    keep_volume recording replay_drive replay_serve standins
    stored_recording case_attacks slow_membrane curve command_no_shell spring_membrane)
foreach(name IN LISTS integration_tests)
    add_test(NAME integration:${name}
             COMMAND ${CAPSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run_tests.py ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}
                     ${name})
    set_tests_properties(integration:${name} PROPERTIES LABELS integration TIMEOUT 240)
endforeach()

# Checkpoint and restart of the three processes (issue 10, item 1): restart_tests.py.
foreach(name IN ITEMS restart_killed restart_stopped restart_participant_signal restart_refused)
    add_test(NAME integration:${name}
             COMMAND ${CAPSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/restart_tests.py ${PROJECT_SOURCE_DIR}
                     ${CMAKE_BINARY_DIR} ${name})
    set_tests_properties(integration:${name} PROPERTIES LABELS integration TIMEOUT 240)
endforeach()

# The fluid's storage precision (issue 11, item 4): precision_tests.py.
foreach(name IN ITEMS single_precision precision_refused)
    add_test(NAME integration:${name}
             COMMAND ${CAPSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/precision_tests.py ${PROJECT_SOURCE_DIR}
                     ${CMAKE_BINARY_DIR} ${name})
    set_tests_properties(integration:${name} PROPERTIES LABELS integration TIMEOUT 240)
endforeach()

# Who the launcher names when a run fails, and nothing left behind (issue 10, item 3): culprit_tests.py.
foreach(name IN ITEMS never_connected fluid_out_of_memory coupler_stopped)
    add_test(NAME integration:${name}
             COMMAND ${CAPSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/culprit_tests.py ${PROJECT_SOURCE_DIR}
                     ${CMAKE_BINARY_DIR} ${name})
    set_tests_properties(integration:${name} PROPERTIES LABELS integration TIMEOUT 240)
endforeach()

# Write failures on a full or read-only file system (issue 10, item 7): disk_tests.py, on tmpfs mounts, which
# need root; skipped (not passed) where mounting is not allowed.
foreach(name IN ITEMS disk_full disk_full_at_start read_only)
    add_test(NAME integration:${name}
             COMMAND ${CAPSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/disk_tests.py ${PROJECT_SOURCE_DIR}
                     ${CMAKE_BINARY_DIR} ${name})
    set_tests_properties(integration:${name} PROPERTIES LABELS integration TIMEOUT 240 SKIP_RETURN_CODE 77)
endforeach()

# Issue 10's fuzz test: 2000 mutated messages against each participant (seeded, reproducible), no crash
# and no hang; about 100 s on 2 cores.
add_test(NAME integration:fuzz
         COMMAND ${CAPSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_participants.py ${CMAKE_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR}/tests/data/tiny-exchange.h5)
set_tests_properties(integration:fuzz PROPERTIES LABELS integration TIMEOUT 600 RUN_SERIAL TRUE)
