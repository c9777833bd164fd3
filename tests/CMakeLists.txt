find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per module: tests/<module>/test_*.cpp -> test_<module>.
set(TRUCKMPC_TEST_MODULES common vehicle reference qp mpc sim io experiments)
foreach(module ${TRUCKMPC_TEST_MODULES})
  file(GLOB module_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/test_*.cpp)
  if(module_sources)
    add_executable(test_${module} ${module_sources})
    target_compile_options(test_${module} PRIVATE ${TRUCKMPC_WARNINGS})
    target_include_directories(test_${module} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(test_${module} PRIVATE truckmpc_${module} GTest::gtest GTest::gtest_main)
    target_compile_definitions(test_${module} PRIVATE
      TRUCKMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TRUCKMPC_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
      TRUCKMPC_CLI="$<TARGET_FILE:truckmpc_app>"
      TRUCKMPC_COUNT_ALLOCATIONS=$<BOOL:${TRUCKMPC_COUNT_ALLOCATIONS}>
      TRUCKMPC_SANITIZED=$<BOOL:${TRUCKMPC_SANITIZE}>)
    gtest_discover_tests(test_${module} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endforeach()

# ALGLIB is an independent QP reference, used by the QP tests only.
if(TARGET test_qp)
  find_package(ALGLIB REQUIRED)  # Debian's config sets ALGLIB_INCLUDE_DIRS and ALGLIB_LIB only
  target_include_directories(test_qp SYSTEM PRIVATE ${ALGLIB_INCLUDE_DIRS})
  target_link_libraries(test_qp PRIVATE ${ALGLIB_LIB})
endif()
if(TARGET test_io OR TARGET test_sim OR TARGET test_experiments)
  foreach(t test_io test_sim test_experiments)
    if(TARGET ${t})
      target_link_libraries(${t} PRIVATE nlohmann_json::nlohmann_json)
      add_dependencies(${t} truckmpc_app)
    endif()
  endforeach()
endif()

# The results-database tests read the file back with SQLite itself.
foreach(t test_io test_experiments)
  if(TARGET ${t})
    target_link_libraries(${t} PRIVATE SQLite::SQLite3)
  endif()
endforeach()

# A downstream project finds the installed package and links it (with the sanitizer runtime when
# the package was built with it).
string(REPLACE ";" " " TRUCKMPC_CONSUMER_FLAGS "${TRUCKMPC_SANITIZE_FLAGS}")
add_test(NAME install_and_consume
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work "-DEXTRA_FLAGS=${TRUCKMPC_CONSUMER_FLAGS}" -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)

# The Monte Carlo smoke run of CI (issue 10): 200 runs of the shipped randomized traffic (10 under
# the sanitizers, which run several times slower); it checks that the command completes and writes
# consistent files, and prints the collision count.
if(TRUCKMPC_SANITIZE)
  set(TRUCKMPC_MONTECARLO_SMOKE_RUNS 10)
else()
  set(TRUCKMPC_MONTECARLO_SMOKE_RUNS 200)
endif()
# Issue 10's target: no run of the randomized file collides (a collision fails the smoke run).
set(TRUCKMPC_MONTECARLO_REQUIRE_NO_COLLISION ON)
add_test(NAME montecarlo_smoke
  COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:truckmpc_app>
          -DSCENARIO=${PROJECT_SOURCE_DIR}/scenarios/randomized_traffic.yaml
          -DRUNS=${TRUCKMPC_MONTECARLO_SMOKE_RUNS} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/montecarlo_smoke
          -DREQUIRE_NO_COLLISION=${TRUCKMPC_MONTECARLO_REQUIRE_NO_COLLISION}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/montecarlo_smoke.cmake)
set_tests_properties(montecarlo_smoke PROPERTIES TIMEOUT 600)

# The browser replay (docs/replay.md): headless Chromium driven by Selenium with Debian's python
# (/usr/bin/python3, which has python3-selenium; a pyenv python on PATH may not). Skips (exit
# code 77) only when chromium or chromium-driver is not installed. Screenshots and the measured
# figures go to <build>/tests/replay_browser/.
find_program(TRUCKMPC_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT TRUCKMPC_SYSTEM_PYTHON3)
  find_program(TRUCKMPC_SYSTEM_PYTHON3 python3 REQUIRED)
endif()
add_test(NAME replay_browser
  COMMAND ${TRUCKMPC_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/replay/test_replay_browser.py
          --cli $<TARGET_FILE:truckmpc_app> --source ${PROJECT_SOURCE_DIR}
          --out ${CMAKE_CURRENT_BINARY_DIR}/replay_browser)
set_tests_properties(replay_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
# Sweeps on a Dask LocalCluster (two workers) against the local thread pool, a worker killed
# mid-sweep, an interrupted sweep resumed (docs/sweeps.md); Debian's python3-distributed and
# python3-pytest belong to /usr/bin/python3.
add_test(NAME sweep_dask
  COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_sweep_dask.py)
# With the Python bindings built, the Dask tasks run in the workers' processes (build/python
# beside the executable); without them, as a subprocess each.
if(TRUCKMPC_BUILD_PYTHON)
  set(TRUCKMPC_DASK_MODULE 1)
else()
  set(TRUCKMPC_DASK_MODULE 0)
endif()
set_tests_properties(sweep_dask PROPERTIES TIMEOUT 300
  ENVIRONMENT "TRUCKMPC_CLI=$<TARGET_FILE:truckmpc_app>;TRUCKMPC_PYTHON_MODULE=${TRUCKMPC_DASK_MODULE}")
# `truckmpc montecarlo` on a LocalCluster against the local pool, and a killed batch resumed.
add_test(NAME montecarlo_dask
  COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_montecarlo_dask.py)
set_tests_properties(montecarlo_dask PROPERTIES TIMEOUT 300
  ENVIRONMENT "TRUCKMPC_CLI=$<TARGET_FILE:truckmpc_app>;TRUCKMPC_PYTHON_MODULE=${TRUCKMPC_DASK_MODULE}")
