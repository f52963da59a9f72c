cmake_minimum_required(VERSION 3.20)
project(rheodem VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Header-only DEM kernels and dense-granular rheology analysis")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(RHEODEM_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(RHEODEM_BUILD_EXAMPLES "Build the examples" ${PROJECT_IS_TOP_LEVEL})
option(RHEODEM_BUILD_BENCH "Build the benchmarks (needs Google Benchmark)" ${PROJECT_IS_TOP_LEVEL})
option(RHEODEM_BUILD_PYTHON "Build the Python module (needs pybind11)" ${PROJECT_IS_TOP_LEVEL})
option(RHEODEM_USE_OPENMP "Use OpenMP when it is found" ON)
option(RHEODEM_FUZZ "Build the libFuzzer harnesses with the tests (clang only; scripts/fuzz.sh)" OFF)

# Our own build defaults to Release; a project that adds rheodem with add_subdirectory keeps its own.
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# The library: INTERFACE targets. rheodem::rheodem is serial and imposes nothing on its
# consumer beyond C++20 and Eigen; rheodem::openmp adds OpenMP and the threaded pair loop
# (RHEODEM_HAVE_OPENMP), for a consumer who wants it.
add_library(rheodem INTERFACE)
add_library(rheodem::rheodem ALIAS rheodem)
target_include_directories(rheodem INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(rheodem INTERFACE cxx_std_20)
target_link_libraries(rheodem INTERFACE Eigen3::Eigen)
set(rheodem_targets rheodem)
if(RHEODEM_USE_OPENMP)
  find_package(OpenMP COMPONENTS CXX)
  if(OpenMP_CXX_FOUND)
    add_library(rheodem_openmp INTERFACE)
    add_library(rheodem::openmp ALIAS rheodem_openmp)
    set_target_properties(rheodem_openmp PROPERTIES EXPORT_NAME openmp)
    target_link_libraries(rheodem_openmp INTERFACE rheodem OpenMP::OpenMP_CXX)
    target_compile_definitions(rheodem_openmp INTERFACE RHEODEM_HAVE_OPENMP=1)
    list(APPEND rheodem_targets rheodem_openmp)
  endif()
endif()

install(TARGETS ${rheodem_targets} EXPORT rheodemTargets)
install(DIRECTORY include/rheodem DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT rheodemTargets NAMESPACE rheodem:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rheodem)
configure_package_config_file(cmake/rheodemConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/rheodemConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rheodem)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/rheodemConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/rheodemConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/rheodemConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rheodem)
# pkg-config, for builds without CMake: rheodem (serial) and rheodem-openmp (threads). The prefix
# is the one configured; `cmake --install --prefix P` into another place rewrites it at install.
foreach(pc rheodem rheodem-openmp)
  configure_file(cmake/${pc}.pc.in ${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc.in.configured @ONLY)
endforeach()
install(CODE "
  foreach(pc rheodem rheodem-openmp)
    file(READ \"${CMAKE_CURRENT_BINARY_DIR}/\${pc}.pc.in.configured\" text)
    string(REGEX REPLACE \"^prefix=[^\\n]*\" \"prefix=\${CMAKE_INSTALL_PREFIX}\" text \"\${text}\")
    file(WRITE \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/pkgconfig/\${pc}.pc\" \"\${text}\")
  endforeach()")

# Flags for our own executables (not imposed on consumers): -fno-math-errno lets compilers
# vectorise sqrt and changes no computed value.
add_library(rheodem_build_flags INTERFACE)
target_compile_options(rheodem_build_flags INTERFACE -Wall -Wextra -fno-math-errno)
if(TARGET rheodem_openmp)  # our own programs and tests run the threaded engine
  target_link_libraries(rheodem_build_flags INTERFACE rheodem_openmp)
endif()
# -march=native only for our own executables (tests, examples, benchmarks): the installed package
# adds no machine flag, so a consumer's binaries run on any CPU of their target.
option(RHEODEM_NATIVE "Tune our own executables for this CPU (-march=native)" ON)
if(RHEODEM_NATIVE)
  target_compile_options(rheodem_build_flags INTERFACE -march=native)
endif()
option(RHEODEM_WERROR "Treat warnings in our own executables as errors (CI)" OFF)
if(RHEODEM_WERROR)
  target_compile_options(rheodem_build_flags INTERFACE -Werror)
endif()

# The programs write their JSON (summary.json) through nlohmann-json, header-only; the library
# itself writes no JSON and needs no more than Eigen.
if(RHEODEM_BUILD_EXAMPLES OR RHEODEM_BUILD_PYTHON)
  find_package(nlohmann_json 3.10 REQUIRED)
endif()
# The programs' command line and run files (examples/common/cli.hpp): CLI11, header-only
# (Debian libcli11-dev). The programs, the tests of their options and the Python module use it.
if(RHEODEM_BUILD_EXAMPLES OR RHEODEM_BUILD_TESTS OR RHEODEM_BUILD_PYTHON)
  find_package(CLI11 2.1 CONFIG REQUIRED)
endif()
if(RHEODEM_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(RHEODEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RHEODEM_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(RHEODEM_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: bench/ skipped (apt-get install libbenchmark-dev)")
  endif()
endif()
