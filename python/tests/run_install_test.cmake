# Installs the build tree into a scratch prefix and imports the installed module from another
# directory, with only <prefix>/<module dir> on PYTHONPATH (as docs/python.md tells users).
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR}/elsewhere)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install failed (${rc}):\n${err}")
endif()
# One string, statements on lines: a semicolon would split it into several arguments.
string(CONCAT check "import rheodem\nf = rheodem.fit_linear([0, 1, 2], [1, 3, 5])\n"
       "assert abs(f.slope.value - 2) < 1e-12, f.slope.value\nprint(rheodem.__file__)")
execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=PYTHONHOME PYTHONPATH=${WORK_DIR}/prefix/${MODULE_DIR}
                        ${PYTHON} -c ${check}
                WORKING_DIRECTORY ${WORK_DIR}/elsewhere RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the installed module does not import (${rc}):\n${out}\n${err}")
endif()
string(STRIP "${out}" out)
if(NOT out MATCHES "^${WORK_DIR}/prefix/")
  message(FATAL_ERROR "imported '${out}', not the installed module\n${err}")
endif()
message(STATUS "installed module imported from ${out}")
