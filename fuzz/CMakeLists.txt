# libFuzzer harnesses (clang only; -DTRUCKMPC_BUILD_FUZZ=ON). Run: tools/fuzz_smoke.sh, or
# ./build-fuzz/fuzz/fuzz_qps fuzz/corpus/qps (see README, "Fuzzing").
foreach(target qps scenario vehicle road_csv opendrive)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_compile_options(fuzz_${target} PRIVATE ${TRUCKMPC_WARNINGS} -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${target} PRIVATE truckmpc)
endforeach()
