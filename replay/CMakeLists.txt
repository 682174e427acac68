capsim_add_module(replay
    SOURCES src/recording.cpp src/compare.cpp src/drive.cpp src/serve.cpp
    PUBLIC_DEPS capsim::core capsim::protocol
    PRIVATE_DEPS capsim::io)

capsim_add_app(capsim-replay SOURCES app/main.cpp DEPS capsim::replay)
