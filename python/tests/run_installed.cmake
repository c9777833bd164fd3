# Installs the build into a scratch prefix and runs installed_check.py with only that prefix's
# Python folder on PYTHONPATH (python/CMakeLists.txt, test python_install).
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix
  RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "install failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${WORK_DIR}/prefix/${PY_DIR}
  ${PYTHON} ${CHECK} ${WORK_DIR}/prefix/${PY_DIR}
  WORKING_DIRECTORY ${WORK_DIR} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "installed_check.py: ${out}${err}")
if(rc)
  message(FATAL_ERROR "installed_check.py exited with ${rc}")
endif()
