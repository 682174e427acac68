capsim_add_module(replay
    SOURCES src/compare.cpp src/drive.cpp src/serve.cpp src/standins.cpp
    PUBLIC_DEPS capsim::core capsim::protocol capsim::recording
    PRIVATE_DEPS capsim::io capsim::membrane)

capsim_add_app(capsim-replay SOURCES app/main.cpp DEPS capsim::replay)
capsim_add_app(capsim-standin SOURCES app/standin.cpp DEPS capsim::replay)
