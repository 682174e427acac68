capsim_add_unit_test(test_recording SOURCES test_record_schedule.cpp DEPS capsim::recording)
