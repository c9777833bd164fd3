# The Python bindings: the package truckmpc (python/truckmpc/*.py) around the extension module
# truckmpc._core (python/src/*.cpp, pybind11). docs/python.md.
find_package(Python3 COMPONENTS Interpreter Development REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

# The package in the build tree: build/python/truckmpc/{__init__.py, _core.*.so}, so that
# PYTHONPATH=build/python makes `import truckmpc` work without installing.
set(TRUCKMPC_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/truckmpc)
file(GLOB TRUCKMPC_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/truckmpc/*.py)
foreach(py ${TRUCKMPC_PYTHON_SOURCES})
  get_filename_component(name ${py} NAME)
  configure_file(${py} ${TRUCKMPC_PYTHON_PACKAGE_DIR}/${name} COPYONLY)
endforeach()

file(GLOB TRUCKMPC_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no LTO (the static libraries are not built with it) and no stripping.
pybind11_add_module(truckmpc_python MODULE NO_EXTRAS ${TRUCKMPC_BINDING_SOURCES})
set_target_properties(truckmpc_python PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${TRUCKMPC_PYTHON_PACKAGE_DIR} CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_compile_options(truckmpc_python PRIVATE ${TRUCKMPC_WARNINGS})
target_link_libraries(truckmpc_python PRIVATE truckmpc)

# Installed into Debian's python's site folder under the prefix: with the default prefix
# /usr/local that is /usr/local/lib/python3.X/dist-packages, which /usr/bin/python3 searches;
# with another prefix, put <prefix>/${TRUCKMPC_PYTHON_INSTALL_DIR} on PYTHONPATH.
set(TRUCKMPC_PYTHON_INSTALL_DIR
  "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages" CACHE STRING
  "Where `cmake --install` puts the Python package truckmpc, relative to the prefix")
install(TARGETS truckmpc_python LIBRARY DESTINATION ${TRUCKMPC_PYTHON_INSTALL_DIR}/truckmpc)
install(FILES ${TRUCKMPC_PYTHON_SOURCES} DESTINATION ${TRUCKMPC_PYTHON_INSTALL_DIR}/truckmpc)

if(TRUCKMPC_BUILD_TESTS)
  # The C++ values the model tests compare the bindings with (python/tests/model_values.cpp).
  add_executable(truckmpc_py_model_values ${CMAKE_CURRENT_SOURCE_DIR}/tests/model_values.cpp)
  target_compile_options(truckmpc_py_model_values PRIVATE ${TRUCKMPC_WARNINGS})
  target_link_libraries(truckmpc_py_model_values PRIVATE truckmpc nlohmann_json::nlohmann_json)

  # One ctest per pytest file, run by the same interpreter the module was built for.
  file(GLOB TRUCKMPC_PYTESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test_file ${TRUCKMPC_PYTESTS})
    get_filename_component(name ${test_file} NAME_WE)
    add_test(NAME python_${name}
      COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file}
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python_${name} PROPERTIES TIMEOUT 600 ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;TRUCKMPC_CLI=$<TARGET_FILE:truckmpc_app>;TRUCKMPC_MODEL_VALUES=$<TARGET_FILE:truckmpc_py_model_values>;TRUCKMPC_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1")
  endforeach()

  # `cmake --install` into a scratch prefix, then `import truckmpc` from there alone.
  add_test(NAME python_install
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_work
            -DPYTHON=${Python3_EXECUTABLE} -DPY_DIR=${TRUCKMPC_PYTHON_INSTALL_DIR}
            -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/tests/installed_check.py
            -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_installed.cmake)
endif()
