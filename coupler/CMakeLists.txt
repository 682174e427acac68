find_package(toml11 REQUIRED)

capsim_add_module(coupler
    SOURCES src/case_file.cpp src/derived_parameters.cpp
    PUBLIC_DEPS capsim::core
    PRIVATE_DEPS toml11::toml11)
