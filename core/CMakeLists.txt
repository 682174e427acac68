capsim_add_module(core
    SOURCES src/error.cpp src/names.cpp src/process.cpp src/stop_signal.cpp)
