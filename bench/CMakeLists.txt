# SPDX-License-Identifier: MIT
# Google Benchmark benchmarks (GYROGONIO_BUILD_BENCH=ON, the `bench` preset). Run them with
# `bench/run build/bench` (or `make bench`); see bench/README.md.
find_package(benchmark CONFIG)
if(NOT benchmark_FOUND)
  message(FATAL_ERROR "the benchmarks need Google Benchmark: run scripts/install-deps "
                      "(Debian: apt-get install libbenchmark-dev)")
endif()

option(GYROGONIO_BENCH_NATIVE "Also build gyrogonio_bench_native with -march=native" ON)

# The portable build: the flags a distribution (and the CLI) compiles the headers with.
add_executable(gyrogonio_bench bench_estimators.cpp)
target_link_libraries(gyrogonio_bench PRIVATE gyrogonio::gyrogonio gyrogonio_warnings benchmark::benchmark)

# The same source for this machine's vector units (AVX2/AVX-512 where present).
if(GYROGONIO_BENCH_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native GYROGONIO_HAVE_MARCH_NATIVE)
  if(GYROGONIO_HAVE_MARCH_NATIVE)
    add_executable(gyrogonio_bench_native bench_estimators.cpp)
    target_compile_options(gyrogonio_bench_native PRIVATE -march=native)
    target_link_libraries(gyrogonio_bench_native PRIVATE gyrogonio::gyrogonio gyrogonio_warnings benchmark::benchmark)
  endif()
endif()

# bench/cli_bench.sh's helper: test-file generator and the parse/estimate/write split of
# `gyrogonio estimate`, on the CLI's own reader (needs the tools).
if(TARGET gyrogonio_io)
  add_executable(gyrogonio_cli_split cli_split.cpp)
  target_link_libraries(gyrogonio_cli_split PRIVATE gyrogonio_io gyrogonio::gyrogonio gyrogonio_warnings fmt::fmt)
endif()

# The LCM bridge's added latency (docs/lcm.md, "Latency"): `build/bench/bench/bridge_latency memq://`.
if(TARGET gyrogonio_bridge)
  add_executable(bridge_latency bridge_latency.cpp)
  target_link_libraries(bridge_latency PRIVATE gyrogonio_bridge gyrogonio_warnings Threads::Threads)
  target_include_directories(bridge_latency PRIVATE ${PROJECT_SOURCE_DIR}/tools)
  target_compile_options(bridge_latency PRIVATE ${GYROGONIO_LCM_COMPILE_OPTIONS})
endif()
