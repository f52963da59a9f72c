add_executable(two_grain_collision two_grain_collision.cpp)
target_link_libraries(two_grain_collision PRIVATE rheodem::rheodem rheodem_build_flags)

add_executable(incline incline/main.cpp)
target_link_libraries(incline PRIVATE rheodem::rheodem rheodem_build_flags)
target_compile_definitions(incline PRIVATE RHEODEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_subdirectory(paper_sweep)

add_executable(timestep_scan timestep_scan.cpp)
target_link_libraries(timestep_scan PRIVATE rheodem::rheodem rheodem_build_flags)
