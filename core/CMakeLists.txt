# The build's version and commit, regenerated at every build (cmake/write_build_info.cmake).
set(build_info_source "${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp")
add_custom_target(capsim_build_info
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION} -DOUT=${build_info_source}
            -P ${PROJECT_SOURCE_DIR}/cmake/write_build_info.cmake
    BYPRODUCTS ${build_info_source}
    COMMENT "build info")

capsim_add_module(core
    SOURCES src/error.cpp src/names.cpp src/process.cpp src/stop_signal.cpp src/temporary_folder.cpp src/state_archive.cpp src/fingerprint.cpp src/json.cpp
            ${build_info_source})
add_dependencies(capsim_core capsim_build_info)
