# The exchange recording (protocol/RECORDING.md): its writer, the layer around the coupler's links that feeds
# it, and its reader, which share one declaration of the file's layout (layout.hpp).
capsim_add_module(recording
    SOURCES src/exchange_recording.cpp src/step_writer.cpp src/writer_queue.cpp src/last_steps.cpp
            src/recording.cpp
    PUBLIC_DEPS capsim::core capsim::protocol capsim::io)
