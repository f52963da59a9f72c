# The module's tests: pytest under the module's interpreter, when it has pytest and numpy.
# Each bound analysis is compared bit for bit with python_reference, the same analysis in C++ on
# the same data; the other checks are analytic answers and brute-force numpy references.
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy"
                RESULT_VARIABLE rheodem_pytest_missing OUTPUT_QUIET ERROR_QUIET)
if(rheodem_pytest_missing)
  message(STATUS "pytest or numpy missing for ${Python3_EXECUTABLE}: Python tests not registered (apt-get install python3-pytest python3-numpy)")
  return()
endif()

add_executable(python_reference reference.cpp)
target_link_libraries(python_reference PRIVATE rheodem::rheodem rheodem_build_flags)

# test_incline and test_sweep_module_engine compare rheodem.incline.run with the incline program
# when it is built.
set(rheodem_incline_env "")
if(TARGET incline)
  set(rheodem_incline_env ";RHEODEM_INCLINE_EXE=$<TARGET_FILE:incline>")
endif()
file(GLOB rheodem_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(t ${rheodem_python_tests})
  get_filename_component(name ${t} NAME_WE)
  add_test(NAME python/${name}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python/${name} PROPERTIES TIMEOUT 300 ENVIRONMENT
    "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=$<TARGET_FILE_DIR:rheodem_python>;RHEODEM_PYTHON_REFERENCE=$<TARGET_FILE:python_reference>;RHEODEM_PYTHON_WORK=${CMAKE_CURRENT_BINARY_DIR}/work/${name}${rheodem_incline_env}")
endforeach()

# `cmake --install` puts an importable module under the prefix.
add_test(NAME python/install
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_work
    -DPYTHON=${Python3_EXECUTABLE} -DMODULE_DIR=${RHEODEM_PYTHON_INSTALL_DIR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_install_test.cmake)
set_tests_properties(python/install PROPERTIES TIMEOUT 300)
