# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
# The CI smoke run of `truckmpc montecarlo` (ctest: montecarlo_smoke): RUNS runs of SCENARIO
# complete and write consistent files (runs.csv with one row per index in order, each with the
# header's number of fields; summary.json and timing.json counting RUNS runs). Prints the
# collision count. With REQUIRE_NO_COLLISION=ON (tests/CMakeLists.txt) a collision fails it.
# Arguments: CLI, SCENARIO, RUNS, OUT, REQUIRE_NO_COLLISION.
file(REMOVE_RECURSE "${OUT}")
execute_process(
  COMMAND "${CLI}" montecarlo "${SCENARIO}" --runs ${RUNS} --jobs 2 --seed 1 --out "${OUT}" --quiet
  RESULT_VARIABLE rc ERROR_VARIABLE err)
# 0: no collision; 4: some run collided (a documented outcome, failed below only when required).
if(NOT rc EQUAL 0 AND NOT rc EQUAL 4)
  message(FATAL_ERROR "montecarlo exited with ${rc}: ${err}")
endif()
foreach(f runs.csv summary.json timing.json timing.csv)
  if(NOT EXISTS "${OUT}/${f}")
    message(FATAL_ERROR "montecarlo did not write ${OUT}/${f}")
  endif()
endforeach()

file(STRINGS "${OUT}/runs.csv" lines)
list(LENGTH lines n)
math(EXPR expected "${RUNS} + 1")
if(NOT n EQUAL expected)
  message(FATAL_ERROR "runs.csv has ${n} lines; expected ${expected} (a header and ${RUNS} rows)")
endif()
list(GET lines 0 header)
string(REGEX MATCHALL "," commas "${header}")
list(LENGTH commas fields)
math(EXPR last "${RUNS} - 1")
foreach(i RANGE 0 ${last})
  math(EXPR k "${i} + 1")
  list(GET lines ${k} row)
  string(REGEX MATCHALL "," row_commas "${row}")
  list(LENGTH row_commas row_fields)
  if(NOT row_fields EQUAL fields)
    message(FATAL_ERROR "runs.csv row ${k} has ${row_fields} commas; the header has ${fields}")
  endif()
  if(NOT row MATCHES "^${i},")
    message(FATAL_ERROR "runs.csv row ${k} is not run ${i}: ${row}")
  endif()
endforeach()

file(READ "${OUT}/summary.json" summary)
string(JSON runs GET "${summary}" runs)
string(JSON collisions GET "${summary}" collisions)
string(JSON collided GET "${summary}" runs_with_collision)
file(READ "${OUT}/timing.json" timing)
string(JSON timed GET "${timing}" runs)
string(JSON rate GET "${timing}" runs_per_s)
if(NOT runs EQUAL RUNS OR NOT timed EQUAL RUNS)
  message(FATAL_ERROR "summary.json counts ${runs} runs, timing.json ${timed}; expected ${RUNS}")
endif()
if((collided GREATER 0) AND NOT rc EQUAL 4)
  message(FATAL_ERROR "${collided} runs collided but the exit code is ${rc}, not 4")
endif()
message(STATUS "montecarlo_smoke: ${RUNS} runs, ${collisions} collisions in ${collided} runs, "
               "${rate} runs/s")
string(JSON reversed GET "${summary}" runs_reversed)
string(JSON ending_fallback GET "${summary}" runs_ending_in_fallback)
message(STATUS "montecarlo_smoke: ${reversed} runs reversed, ${ending_fallback} ended in fallback")
# Issue 10's targets: no collision, no reversing, no run ending in fallback.
if(REQUIRE_NO_COLLISION AND NOT (collisions EQUAL 0 AND reversed EQUAL 0 AND ending_fallback EQUAL 0))
  message(FATAL_ERROR "montecarlo_smoke: ${collisions} collisions, ${reversed} runs reversed, "
                      "${ending_fallback} ended in fallback; none allowed")
endif()
