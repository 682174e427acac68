capsim_add_unit_test(test_recording SOURCES test_record_schedule.cpp test_exchange_recording.cpp test_copy_buffers.cpp
                     DEPS capsim::recording)
