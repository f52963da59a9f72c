# Installs rheodem into a scratch prefix, then configures, builds and runs the consumer project
# against it with find_package(rheodem). Fails on any error.
file(REMOVE_RECURSE ${WORK_DIR})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()
# Configured and installed without a build: only the header package (no compiled Python module).
run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/lib-build -DRHEODEM_BUILD_TESTS=OFF
    -DRHEODEM_BUILD_EXAMPLES=OFF -DRHEODEM_BUILD_BENCH=OFF -DRHEODEM_BUILD_PYTHON=OFF
    -DCMAKE_INSTALL_PREFIX=${WORK_DIR}/prefix)
run(${CMAKE_COMMAND} --install ${WORK_DIR}/lib-build)
# The README's C++ example, as written there, is a second consumer program.
file(READ ${SOURCE_DIR}/README.md readme)
string(FIND "${readme}" "```cpp\n" start)
if(start EQUAL -1)
  message(FATAL_ERROR "README.md has no ```cpp block")
endif()
math(EXPR start "${start} + 7")
string(SUBSTRING "${readme}" ${start} -1 rest)
string(FIND "${rest}" "```" stop)
string(SUBSTRING "${rest}" 0 ${stop} example)
file(WRITE ${WORK_DIR}/readme_example.cpp "${example}")
run(${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/consumer-build -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix
    -DCMAKE_BUILD_TYPE=Release -DREADME_EXAMPLE=${WORK_DIR}/readme_example.cpp)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/consumer-build)
run(${WORK_DIR}/consumer-build/consumer)
if(NOT EXISTS ${WORK_DIR}/consumer-build/consumer_openmp)
  message(FATAL_ERROR "the installed package has no rheodem::openmp target")
endif()
run(${WORK_DIR}/consumer-build/consumer_openmp)
run(${WORK_DIR}/consumer-build/readme_example)

# pkg-config: the README example built with the flags of rheodem.pc (serial) and of
# rheodem-openmp.pc, no CMake involved
find_program(PKG_CONFIG pkg-config)
find_program(CXX_COMPILER NAMES c++ g++)
if(PKG_CONFIG AND CXX_COMPILER)
  foreach(pc rheodem rheodem-openmp)
    execute_process(COMMAND ${CMAKE_COMMAND} -E env PKG_CONFIG_PATH=${WORK_DIR}/prefix/lib/pkgconfig
                            ${PKG_CONFIG} --cflags --libs ${pc}
                    RESULT_VARIABLE rc OUTPUT_VARIABLE flags OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "pkg-config does not know ${pc} in ${WORK_DIR}/prefix/lib/pkgconfig")
    endif()
    separate_arguments(flags UNIX_COMMAND "${flags}")
    run(${CXX_COMPILER} -O2 ${WORK_DIR}/readme_example.cpp ${flags} -o ${WORK_DIR}/readme_${pc})
    run(${WORK_DIR}/readme_${pc})
  endforeach()
else()
  message(STATUS "pkg-config or a C++ compiler not found: the pkg-config builds are not checked")
endif()
