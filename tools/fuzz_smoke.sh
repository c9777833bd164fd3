#!/bin/sh
# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
# A short fuzzing smoke run: builds the libFuzzer harnesses with clang (ASan + UBSan) in
# build-fuzz/ and runs each for FUZZ_SECONDS (default 20) s from its seed corpus fuzz/corpus/<t>/,
# with bounded input size and memory. Exit code non-zero when a harness finds a crash, a leak, a
# time-out or an out-of-memory input (the reproducer is left in build-fuzz/fuzz/artifacts/).
# Needs: clang and libclang-rt-14-dev (libclang_rt.fuzzer), from the root of the repository.
set -eu
seconds="${FUZZ_SECONDS:-20}"
build="${FUZZ_BUILD_DIR:-build-fuzz}"
CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTRUCKMPC_BUILD_FUZZ=ON \
  -DTRUCKMPC_BUILD_TESTS=OFF -DTRUCKMPC_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" -j"${FUZZ_JOBS:-2}" --target fuzz_qps fuzz_scenario fuzz_vehicle fuzz_road_csv fuzz_opendrive
artifacts="$build/fuzz/artifacts"
mkdir -p "$artifacts"
status=0
for target in qps scenario vehicle road_csv opendrive; do
  work="$build/fuzz/corpus_$target"  # new inputs go here, the seed corpus stays untouched
  mkdir -p "$work"
  echo "fuzz_$target: ${seconds} s"
  if ! "$build/fuzz/fuzz_$target" -max_total_time="$seconds" -max_len=16384 -rss_limit_mb=512 \
      -timeout=10 -print_final_stats=1 -artifact_prefix="$artifacts/${target}_" \
      "$work" "fuzz/corpus/$target" 2>"$build/fuzz/fuzz_$target.log"; then
    echo "fuzz_$target: FAILED (see $build/fuzz/fuzz_$target.log and $artifacts/)" >&2
    tail -n 30 "$build/fuzz/fuzz_$target.log" >&2
    status=1
  fi
done
exit $status
