# The suite needs doctest; without it (a build for the programs only, e.g. the main job on a
# machine where scripts/install-deps.sh --tests never ran) the tests are left out.
find_package(doctest QUIET)
if(NOT doctest_FOUND)
  message(STATUS "doctest not found: tests not built (apt-get install doctest-dev, or run scripts/test.sh)")
  return()
endif()

add_library(rheodem_test_main STATIC test_main.cpp)
target_link_libraries(rheodem_test_main PUBLIC rheodem::rheodem doctest::doctest rheodem_build_flags)
target_include_directories(rheodem_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
if(TARGET nlohmann_json::nlohmann_json)  # the programs' JSON, read by the example tests (support/summary_json.hpp)
  target_link_libraries(rheodem_test_main PUBLIC nlohmann_json::nlohmann_json)
endif()

# One executable per test source; each is registered with ctest under its folder/name.
function(rheodem_add_test src)
  get_filename_component(name ${src} NAME_WE)
  get_filename_component(dir ${src} DIRECTORY)
  set(target ${dir}_${name})
  add_executable(${target} ${src})
  target_link_libraries(${target} PRIVATE rheodem_test_main)
  add_test(NAME ${dir}/${name} COMMAND ${target})
  # (a bounded time: a threading bug can hang a test, e.g. threads that disagree at a barrier)
  set_tests_properties(${dir}/${name} PROPERTIES ENVIRONMENT "RHEODEM_TEST_WORKDIR=${CMAKE_CURRENT_BINARY_DIR}/work"
                       SKIP_RETURN_CODE 77 TIMEOUT 1200)
endfunction()

file(GLOB_RECURSE test_sources RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
list(FILTER test_sources EXCLUDE REGEX "^package_consumer/")
if(NOT RHEODEM_BUILD_EXAMPLES)
  list(FILTER test_sources EXCLUDE REGEX "^examples/")  # they run the example executables
endif()
foreach(src ${test_sources})
  rheodem_add_test(${src})
endforeach()

# The golden hashes hold for one compiler, build type, set of flags and CPU tuning: the test
# compares them only in the build that recorded them (tests/sim/test_golden.cpp).
set(golden_defs "")
if(TARGET rheodem_openmp)  # (the tests run the threaded engine: rheodem_build_flags)
  get_property(golden_defs TARGET rheodem_openmp PROPERTY INTERFACE_COMPILE_DEFINITIONS)
endif()
target_compile_definitions(sim_test_golden PRIVATE RHEODEM_BUILD_SIGNATURE="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_BUILD_TYPE} native=${RHEODEM_NATIVE} flags=[${CMAKE_CXX_FLAGS}] defs=[${golden_defs}]")

# The example tests run the real executables.
if(RHEODEM_BUILD_EXAMPLES)
  foreach(t test_incline test_incline_reliability test_incline_continuation test_incline_export
          test_incline_export_lammps)
    target_compile_definitions(examples_${t} PRIVATE RHEODEM_INCLINE_EXE="$<TARGET_FILE:incline>")
    add_dependencies(examples_${t} incline)
    set_tests_properties(examples/${t} PROPERTIES TIMEOUT 900)
  endforeach()
  target_compile_definitions(examples_test_plane_shear PRIVATE RHEODEM_PLANE_SHEAR_EXE="$<TARGET_FILE:plane_shear>"
                             RHEODEM_ANALYSE_EXE="$<TARGET_FILE:rheodem-analyse>")
  add_dependencies(examples_test_plane_shear plane_shear rheodem-analyse)
  # the example's own contact law: its two-grain rebound against the closed-form restitution
  add_test(NAME examples/custom_contact_law COMMAND custom_contact_law)
  target_compile_definitions(examples_test_analyse PRIVATE RHEODEM_INCLINE_EXE="$<TARGET_FILE:incline>"
                             RHEODEM_ANALYSE_EXE="$<TARGET_FILE:rheodem-analyse>")
  add_dependencies(examples_test_analyse incline rheodem-analyse)
  target_compile_definitions(examples_test_command_line PRIVATE RHEODEM_INCLINE_EXE="$<TARGET_FILE:incline>"
                             RHEODEM_ANALYSE_EXE="$<TARGET_FILE:rheodem-analyse>" RHEODEM_PROJECT_VERSION="${PROJECT_VERSION}")
  add_dependencies(examples_test_command_line incline rheodem-analyse)
  target_compile_definitions(examples_test_analyse_liggghts PRIVATE RHEODEM_ANALYSE_EXE="$<TARGET_FILE:rheodem-analyse>")
  add_dependencies(examples_test_analyse_liggghts rheodem-analyse)
  target_compile_definitions(examples_test_incline_export PRIVATE RHEODEM_ANALYSE_EXE="$<TARGET_FILE:rheodem-analyse>")
  add_dependencies(examples_test_incline_export rheodem-analyse)
  target_compile_definitions(examples_test_incline_export_lammps PRIVATE RHEODEM_ANALYSE_EXE="$<TARGET_FILE:rheodem-analyse>")
  add_dependencies(examples_test_incline_export_lammps rheodem-analyse)
  find_package(ZLIB QUIET)  # (as examples/ links rheodem-analyse: its gzip case runs where that has zlib)
  if(ZLIB_FOUND)
    target_compile_definitions(examples_test_analyse PRIVATE RHEODEM_ANALYSE_ZLIB=1)
  endif()
  set_tests_properties(examples/test_analyse PROPERTIES TIMEOUT 900)
  add_test(NAME examples/test_sweep
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/paper_sweep/test_sweep.py
                   --incline $<TARGET_FILE:incline> --fit-tool $<TARGET_FILE:paper_sweep_fit>
                   --work ${CMAKE_CURRENT_BINARY_DIR}/work/sweep)
  set_tests_properties(examples/test_sweep PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
  # the h_stop protocol on a stand-in program with a known stop law (pytest, numpy, scipy)
  add_test(NAME examples/test_hstop
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/examples/paper_sweep/test_hstop.py)
  set_tests_properties(examples/test_hstop PROPERTIES TIMEOUT 300 ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
  # sweep.py figures on a synthetic sweep of known laws: PNG and PDF, the fits, the paper's marks, nulls, a broken input
  add_test(NAME examples/sweep_figures
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/paper_sweep/test_figures.py
                   --fit-tool $<TARGET_FILE:paper_sweep_fit>)
  set_tests_properties(examples/sweep_figures PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
  # paper_table.py: the paper's claims with verdicts, on synthetic sweeps of known laws (pytest)
  add_test(NAME examples/paper_table
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/examples/paper_sweep/test_paper_table.py)
  set_tests_properties(examples/paper_table PROPERTIES TIMEOUT 300
                       ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;RHEODEM_SWEEP_FIT=$<TARGET_FILE:paper_sweep_fit>")
  # the plot script on synthetic outputs: PNG and PDF, the paper's marks, nulls, a broken input
  add_test(NAME examples/plot_incline COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/test_plot_incline.py)
  set_tests_properties(examples/plot_incline PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
  # both programs' summary.json against docs/summary.schema.json (python3-jsonschema)
  add_test(NAME examples/summary_schema
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/examples/summary_schema.py
                   --incline $<TARGET_FILE:incline> --analyse $<TARGET_FILE:rheodem-analyse>
                   --schema ${PROJECT_SOURCE_DIR}/docs/summary.schema.json
                   --legacy ${PROJECT_SOURCE_DIR}/docs/reproduction/dt_study/fric_t24_dt05_s3/summary.json
                   --work ${CMAKE_CURRENT_BINARY_DIR}/work/summary_schema)
  set_tests_properties(examples/summary_schema PROPERTIES TIMEOUT 300)
  # shear_sweep.py on a stand-in program with a known friction law: resumes, merges, fits, plots
  add_test(NAME examples/plane_shear_sweep
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/plane_shear/test_shear_sweep.py
                   --fit-tool $<TARGET_FILE:paper_sweep_fit>)
  set_tests_properties(examples/plane_shear_sweep PROPERTIES TIMEOUT 120 ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
  # plane_shear's summary.json against docs/plane_shear.schema.json (python3-jsonschema)
  add_test(NAME examples/plane_shear_summary_schema
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/examples/plane_shear_summary_schema.py
                   --plane-shear $<TARGET_FILE:plane_shear>
                   --schema ${PROJECT_SOURCE_DIR}/docs/plane_shear.schema.json
                   --incline-summary ${PROJECT_SOURCE_DIR}/docs/reproduction/paper_scale/runs/fl_H10_th14/summary.json
                   --work ${CMAKE_CURRENT_BINARY_DIR}/work/plane_shear_summary_schema)
  set_tests_properties(examples/plane_shear_summary_schema PROPERTIES TIMEOUT 120)
endif()

# Install the package into a scratch prefix and build a tiny consumer against it.
if(RHEODEM_BUILD_EXAMPLES)
  add_test(NAME package/install_programs
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_work
      -P ${CMAKE_CURRENT_SOURCE_DIR}/package_consumer/run_install_test.cmake)
  set_tests_properties(package/install_programs PROPERTIES TIMEOUT 600)
endif()
add_test(NAME package/find_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_consumer_work
    -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/package_consumer
    -P ${CMAKE_CURRENT_SOURCE_DIR}/package_consumer/run_consumer_test.cmake)

# Every input kept in tests/fuzz/corpus/ (seeds and past crashes) is replayed through its harness.
foreach(h checkpoint options dump)
  add_executable(fuzz_replay_${h} fuzz/replay_main.cpp fuzz/fuzz_${h}.cpp)
  target_link_libraries(fuzz_replay_${h} PRIVATE rheodem::rheodem rheodem_build_flags CLI11::CLI11)
  add_test(NAME fuzz/replay_${h} COMMAND fuzz_replay_${h} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${h})
endforeach()

# The libFuzzer harnesses themselves (scripts/fuzz.sh: clang, with RHEODEM_FUZZ=ON and the
# sanitizers in CMAKE_CXX_FLAGS).
if(RHEODEM_FUZZ)
  foreach(h checkpoint options dump)
    add_executable(fuzz_${h} fuzz/fuzz_${h}.cpp)
    target_compile_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${h} PRIVATE rheodem::rheodem CLI11::CLI11)
  endforeach()
endif()
