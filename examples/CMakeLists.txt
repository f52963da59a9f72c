add_executable(two_grain_collision two_grain_collision.cpp)
target_link_libraries(two_grain_collision PRIVATE rheodem::rheodem rheodem_build_flags)

add_executable(incline incline/main.cpp)
target_link_libraries(incline PRIVATE rheodem::rheodem rheodem_build_flags nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_definitions(incline PRIVATE RHEODEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# `cmake --install` puts the program on PATH (bin/) and its plot script in share/rheodem/, where
# the installed program finds it relative to itself (any prefix).
install(TARGETS incline RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/scripts/plot_incline.py DESTINATION ${CMAKE_INSTALL_DATADIR}/rheodem)
target_compile_definitions(incline PRIVATE RHEODEM_BIN_TO_DATA="../${CMAKE_INSTALL_DATADIR}/rheodem")

# rheodem-analyse: the incline's analysis of any LAMMPS/LIGGGHTS dump series; installed beside
# incline, sharing its plot script. gzip-compressed dumps where zlib is found (zlib1g-dev).
add_executable(rheodem-analyse analyse/main.cpp)
target_link_libraries(rheodem-analyse PRIVATE rheodem::rheodem rheodem_build_flags nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_definitions(rheodem-analyse PRIVATE RHEODEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           RHEODEM_BIN_TO_DATA="../${CMAKE_INSTALL_DATADIR}/rheodem")
find_package(ZLIB QUIET)
if(ZLIB_FOUND)
  target_link_libraries(rheodem-analyse PRIVATE ZLIB::ZLIB)
  target_compile_definitions(rheodem-analyse PRIVATE RHEODEM_HAVE_ZLIB=1)
else()
  message(STATUS "zlib not found: rheodem-analyse reads no gzip-compressed dumps (apt-get install zlib1g-dev)")
endif()
install(TARGETS rheodem-analyse RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_subdirectory(paper_sweep)

add_executable(timestep_scan timestep_scan.cpp)
target_link_libraries(timestep_scan PRIVATE rheodem::rheodem rheodem_build_flags)

# A contact law written in the example itself; its run checks the rebound against the closed form.
add_executable(custom_contact_law custom_contact_law.cpp)
target_link_libraries(custom_contact_law PRIVATE rheodem::rheodem rheodem_build_flags)

# plane_shear: grains sheared between two rough walls at imposed pressure (docs/plane-shear.md).
add_executable(plane_shear plane_shear/main.cpp)
target_link_libraries(plane_shear PRIVATE rheodem::rheodem rheodem_build_flags nlohmann_json::nlohmann_json CLI11::CLI11)
# its plot script, scripts/plot_plane_shear.py, is found in the source tree the program was built from
target_compile_definitions(plane_shear PRIVATE RHEODEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           RHEODEM_BIN_TO_DATA="../${CMAKE_INSTALL_DATADIR}/rheodem")
