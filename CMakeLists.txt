cmake_minimum_required(VERSION 3.20)
project(truckmpc VERSION 0.1.0 LANGUAGES CXX)

# Model Predictive Control of an autonomous heavy truck. Apache-2.0.
option(TRUCKMPC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TRUCKMPC_BUILD_BENCH "Build the Google Benchmark executables" ON)
option(TRUCKMPC_BUILD_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang only)" OFF)
# AddressSanitizer + UndefinedBehaviorSanitizer for everything built here (library, app, tests,
# benchmarks); any UB report aborts the test that hit it. Use a separate build folder.
option(TRUCKMPC_SANITIZE "Build with -fsanitize=address,undefined" OFF)
# The allocation tests replace the global malloc/operator new to count heap allocations; a
# sanitizer's runtime needs its own, so the counter is off (and those tests skip) when sanitizing.
include(CMakeDependentOption)
cmake_dependent_option(TRUCKMPC_COUNT_ALLOCATIONS
  "Replace malloc/operator new in the allocation tests to count heap allocations" ON
  "NOT TRUCKMPC_SANITIZE" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
# XML of the OpenDRIVE reader (Debian: libpugixml-dev).
find_package(pugixml REQUIRED)
# The results database of sweeps, Monte Carlo batches and the suite (Debian: libsqlite3-dev).
find_package(SQLite3 REQUIRED)

set(TRUCKMPC_WARNINGS -Wall -Wextra -Wpedantic)
if(TRUCKMPC_SANITIZE)
  set(TRUCKMPC_SANITIZE_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_compile_options(${TRUCKMPC_SANITIZE_FLAGS})
  add_link_options(${TRUCKMPC_SANITIZE_FLAGS})
  # GCC's ASan instrumentation makes -Wmaybe-uninitialized report false positives inside
  # libstdc++ (std::regex's std::function moves, GCC 12); a warning flag, not a sanitizer check.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()

# Fuzzing: every target instrumented for libFuzzer's coverage and with ASan + UBSan.
if(TRUCKMPC_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TRUCKMPC_BUILD_FUZZ needs clang (CXX=clang++; Debian: clang and "
                        "libclang-rt-14-dev for libclang_rt.fuzzer)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# One static library per module, so that a module's tests build without the layers above it.
# Data flows one way: common <- vehicle <- reference; common <- qp <- reference (the lane fit);
# {vehicle, reference, qp} <- mpc <- sim <- io. New files in src/<module>/ are picked up on reconfigure.
set(TRUCKMPC_MODULES common vehicle reference qp mpc sim io experiments)
set(TRUCKMPC_DEPS_common "")
set(TRUCKMPC_DEPS_vehicle common)
set(TRUCKMPC_DEPS_reference vehicle qp)
set(TRUCKMPC_DEPS_qp common)
set(TRUCKMPC_DEPS_mpc vehicle qp)
set(TRUCKMPC_DEPS_sim mpc reference)
set(TRUCKMPC_DEPS_io sim)
set(TRUCKMPC_DEPS_experiments io)
set(TRUCKMPC_MODULE_TARGETS "")
foreach(module ${TRUCKMPC_MODULES})
  file(GLOB_RECURSE module_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${module}/*.cpp)
  if(NOT module_sources)
    set(module_sources ${PROJECT_SOURCE_DIR}/cmake/empty.cpp)
  endif()
  set(t truckmpc_${module})
  add_library(${t} STATIC ${module_sources})
  add_library(truckmpc::${module} ALIAS ${t})
  target_include_directories(${t}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${t} PRIVATE ${TRUCKMPC_WARNINGS})
  target_compile_features(${t} PUBLIC cxx_std_20)
  target_link_libraries(${t} PUBLIC Eigen3::Eigen PRIVATE yaml-cpp $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
  foreach(dep ${TRUCKMPC_DEPS_${module}})
    target_link_libraries(${t} PUBLIC truckmpc_${dep})
  endforeach()
  set_target_properties(${t} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${module})
  # Where the shipped data (vehicles/, scenarios/, data/, tools/) is found at run time.
  target_compile_definitions(${t} PRIVATE TRUCKMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TRUCKMPC_DATA_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/truckmpc")
  list(APPEND TRUCKMPC_MODULE_TARGETS ${t})
endforeach()
target_link_libraries(truckmpc_reference PRIVATE pugixml::pugixml)
# The browser replay's page (data/replay/replay.html.in), embedded in the io library as a raw
# string literal: an installed binary writes replays without finding a data file. ISO C++ only
# guarantees string literals of 65,536 characters (-Woverlength-strings of -Wpedantic).
set(TRUCKMPC_REPLAY_TEMPLATE ${PROJECT_SOURCE_DIR}/data/replay/replay.html.in)
file(READ ${TRUCKMPC_REPLAY_TEMPLATE} TRUCKMPC_REPLAY_TEMPLATE_TEXT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${TRUCKMPC_REPLAY_TEMPLATE})
string(LENGTH "${TRUCKMPC_REPLAY_TEMPLATE_TEXT}" replay_template_length)
if(replay_template_length GREATER 65000)
  message(FATAL_ERROR "data/replay/replay.html.in has ${replay_template_length} characters; "
                      "at most 65000 fit one string literal")
endif()
string(FIND "${TRUCKMPC_REPLAY_TEMPLATE_TEXT}" ")TRUCKMPC_REPLAY" replay_delimiter_at)
if(NOT replay_delimiter_at EQUAL -1)
  message(FATAL_ERROR "data/replay/replay.html.in must not contain ')TRUCKMPC_REPLAY'")
endif()
configure_file(${PROJECT_SOURCE_DIR}/cmake/replay_template.cpp.in
  ${PROJECT_BINARY_DIR}/generated/replay_template.cpp @ONLY)
target_sources(truckmpc_io PRIVATE ${PROJECT_BINARY_DIR}/generated/replay_template.cpp)
target_link_libraries(truckmpc_io PRIVATE SQLite::SQLite3)
# The software version stored with every run of the results database (and part of a run's key):
# the project version and, in a git checkout, the commit at configure time.
set(TRUCKMPC_VERSION_STRING ${PROJECT_VERSION})
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE TRUCKMPC_GIT_COMMIT
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE TRUCKMPC_GIT_RC)
  if(TRUCKMPC_GIT_RC EQUAL 0 AND TRUCKMPC_GIT_COMMIT)
    string(APPEND TRUCKMPC_VERSION_STRING "+g${TRUCKMPC_GIT_COMMIT}")
  endif()
endif()
target_compile_definitions(truckmpc_io PRIVATE TRUCKMPC_VERSION="${TRUCKMPC_VERSION_STRING}")
# The QP solver reads neither errno nor the floating-point exception flags: without them, sqrt
# and the branch-free selects of its scans vectorise (results are unchanged: no reassociation).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(${PROJECT_SOURCE_DIR}/src/qp/qp_solver.cpp
    ${PROJECT_SOURCE_DIR}/src/qp/detail/qp_kernels.cpp PROPERTIES
    COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
endif()
# The QP kernels use GCC/Clang vector extensions where the compiler has them; this forces their
# portable scalar path (what a compiler without them builds), e.g. to compare the two.
option(TRUCKMPC_QP_SCALAR_KERNELS "Build the QP solver's kernels without vector extensions" OFF)
if(TRUCKMPC_QP_SCALAR_KERNELS)
  target_compile_definitions(truckmpc_qp PRIVATE TRUCKMPC_QP_SCALAR_KERNELS)
endif()
# The whole library, as users link it.
add_library(truckmpc INTERFACE)
add_library(truckmpc::truckmpc ALIAS truckmpc)
target_link_libraries(truckmpc INTERFACE ${TRUCKMPC_MODULE_TARGETS})
set_target_properties(truckmpc PROPERTIES EXPORT_NAME truckmpc)

# The command-line tool.
file(GLOB TRUCKMPC_APP_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/truckmpc/*.cpp)
add_executable(truckmpc_app ${TRUCKMPC_APP_SOURCES})
set_target_properties(truckmpc_app PROPERTIES OUTPUT_NAME truckmpc RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_options(truckmpc_app PRIVATE ${TRUCKMPC_WARNINGS})
target_link_libraries(truckmpc_app PRIVATE truckmpc CLI11::CLI11 nlohmann_json::nlohmann_json)

# Install and export, so that a downstream project can find_package(truckmpc).
install(TARGETS truckmpc ${TRUCKMPC_MODULE_TARGETS} EXPORT truckmpcTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS truckmpc_app RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/truckmpc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY vehicles scenarios tools data DESTINATION ${CMAKE_INSTALL_DATADIR}/truckmpc OPTIONAL)
install(EXPORT truckmpcTargets NAMESPACE truckmpc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/truckmpc)
configure_package_config_file(cmake/truckmpcConfig.cmake.in ${PROJECT_BINARY_DIR}/truckmpcConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/truckmpc)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/truckmpcConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/truckmpcConfig.cmake ${PROJECT_BINARY_DIR}/truckmpcConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/truckmpc)

# Python bindings (python/, docs/python.md) for Debian's /usr/bin/python3, also when another
# python3 (e.g. pyenv's) comes first on PATH; -DPython3_EXECUTABLE=... chooses another. On by
# default when pybind11 and that Python's development files are found; off by default in the
# sanitizer and fuzzing builds (an instrumented module needs the sanitizer runtime preloaded
# into the interpreter).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python of the bindings and their tests")
endif()
set(TRUCKMPC_PYTHON_DEFAULT OFF)
if(NOT TRUCKMPC_SANITIZE AND NOT TRUCKMPC_BUILD_FUZZ)
  find_package(Python3 COMPONENTS Interpreter Development QUIET)
  find_package(pybind11 CONFIG QUIET)
  if(Python3_FOUND AND pybind11_FOUND)
    set(TRUCKMPC_PYTHON_DEFAULT ON)
  endif()
endif()
option(TRUCKMPC_BUILD_PYTHON "Build the Python module truckmpc (pybind11)" ${TRUCKMPC_PYTHON_DEFAULT})

if(TRUCKMPC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TRUCKMPC_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(TRUCKMPC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(TRUCKMPC_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
