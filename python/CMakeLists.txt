# The `rheodem` Python module (pybind11), built when pybind11 and a Python with numpy's
# interpreter and headers are found; otherwise left out with a message.
# The interpreter defaults to /usr/bin/python3 (Debian's, which has numpy): a python3 earlier on
# PATH (pyenv, a venv) may lack it. Pass -DPython3_EXECUTABLE=... for another.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  # A sanitized extension cannot be loaded into an interpreter built without the sanitizer runtime.
  message(STATUS "Python module skipped in a sanitizer build")
  return()
endif()
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter for the rheodem module")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)  # finds Python3 above (pybind11's FindPython mode)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "pybind11 or Python 3 headers not found: Python module not built (apt-get install pybind11-dev python3-dev)")
  return()
endif()

# NO_EXTRAS: no LTO, so the module's code is compiled as the C++ reference program's is (the
# tests compare their results bit for bit), and the build stays affordable on small machines.
pybind11_add_module(rheodem_python MODULE NO_EXTRAS
  module.cpp errors.cpp fit.cpp profile.cpp correlation.cpp structure.cpp dump.cpp incline.cpp)
set_target_properties(rheodem_python PROPERTIES OUTPUT_NAME rheodem
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/rheodem_module)
target_link_libraries(rheodem_python PRIVATE rheodem::rheodem rheodem_build_flags nlohmann_json::nlohmann_json CLI11::CLI11)
# rheodem.incline runs the incline program's code (examples/incline/program.hpp); its plot script
# is found as the program finds it: beside the executable (here the interpreter), else the sources.
target_include_directories(rheodem_python PRIVATE ${PROJECT_SOURCE_DIR}/examples/incline)
target_compile_definitions(rheodem_python PRIVATE RHEODEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           RHEODEM_BIN_TO_DATA="../${CMAKE_INSTALL_DATADIR}/rheodem")
# Debian's python3 has <prefix>/lib/python3.X/dist-packages on its path for /usr/local.
set(RHEODEM_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Install directory of the Python module, relative to the prefix")
install(TARGETS rheodem_python LIBRARY DESTINATION ${RHEODEM_PYTHON_INSTALL_DIR})
message(STATUS "Python module: ${Python3_EXECUTABLE} (installs to <prefix>/${RHEODEM_PYTHON_INSTALL_DIR})")

if(RHEODEM_BUILD_TESTS)
  add_subdirectory(tests)
endif()
