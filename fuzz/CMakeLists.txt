# SPDX-License-Identifier: MIT
# libFuzzer targets, a separate configure with clang (Debian's clang 14 + libclang-rt-14-dev):
#   cmake -S fuzz -B build/fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ && cmake --build build/fuzz
# (fuzz/run does both, then runs every target for a bounded time).
# Everything compiled here carries ASan + UBSan (no recovery: a report is a crash) and libFuzzer's
# coverage instrumentation; the gyrogonio project is added for its targets only (no tools, no tests).
cmake_minimum_required(VERSION 3.21)
project(gyrogonio_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "fuzz/ needs clang with libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++ "
                      "(Debian: apt-get install clang libclang-rt-14-dev); fuzz/run does it")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(_gg_root ${CMAKE_CURRENT_SOURCE_DIR}/..)

set(GYROGONIO_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(GYROGONIO_BUILD_TOOLS OFF CACHE BOOL "" FORCE)
set(GYROGONIO_BUILD_BENCH OFF CACHE BOOL "" FORCE)
set(GYROGONIO_INSTALL OFF CACHE BOOL "" FORCE)
option(GYROGONIO_FUZZ_LCM "Fuzz the LCM bridge's message handlers (needs LCM from .venv)" ON)
set(GYROGONIO_BUILD_LCM ${GYROGONIO_FUZZ_LCM} CACHE BOOL "" FORCE)
add_subdirectory(${_gg_root} gyrogonio EXCLUDE_FROM_ALL)

set(_gg_sanitize -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
add_compile_options(-g -O1 -fsanitize=fuzzer-no-link ${_gg_sanitize})

find_package(fmt 9 CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

# The tool's input layer (CSV, trials, calibration) and its option/config handling, instrumented.
find_package(ZLIB REQUIRED)
add_library(gg_fuzz_io STATIC
  ${_gg_root}/tools/io/csv.cpp ${_gg_root}/tools/io/trial.cpp ${_gg_root}/tools/io/calibration.cpp
  ${_gg_root}/tools/io/output.cpp ${_gg_root}/tools/io/lcmlog.cpp ${_gg_root}/tools/io/guard.cpp
  ${_gg_root}/tools/io/state_json.cpp ${_gg_root}/tools/io/plausibility.cpp ${_gg_root}/tools/io/sto.cpp)
target_include_directories(gg_fuzz_io PUBLIC ${_gg_root}/tools)
target_link_libraries(gg_fuzz_io PUBLIC gyrogonio::gyrogonio fmt::fmt ZLIB::ZLIB)

function(gg_fuzzer name)
  add_executable(${name} ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer ${_gg_sanitize})
  target_include_directories(${name} PRIVATE ${_gg_root}/tools ${_gg_root}/tests/reliability)
  target_link_libraries(${name} PRIVATE gyrogonio::gyrogonio)
endfunction()

gg_fuzzer(fuzz_estimator fuzz_estimator.cpp)

gg_fuzzer(fuzz_csv_trial fuzz_csv_trial.cpp)
target_link_libraries(fuzz_csv_trial PRIVATE gg_fuzz_io)

gg_fuzzer(fuzz_calibration fuzz_calibration.cpp)
target_link_libraries(fuzz_calibration PRIVATE gg_fuzz_io)

if(EXISTS ${_gg_root}/tools/options/sources.cmake)
  include(${_gg_root}/tools/options/sources.cmake)
  gg_fuzzer(fuzz_config fuzz_config.cpp ${GYROGONIO_OPTIONS_SOURCES})
  target_link_libraries(fuzz_config PRIVATE gg_fuzz_io CLI11::CLI11 fmt::fmt)
endif()

if(GYROGONIO_FUZZ_LCM AND TARGET gyrogonio_lcmtypes AND EXISTS ${_gg_root}/tools/bridge/lcm_bridge.hpp)
  find_package(CLI11 CONFIG REQUIRED)
  gg_fuzzer(fuzz_lcm_bridge fuzz_lcm_bridge.cpp)
  target_link_libraries(fuzz_lcm_bridge PRIVATE gyrogonio_lcmtypes CLI11::CLI11 gg_fuzz_io)
  # The .lcmlog trial loader and the checks before liblcm sees a log (issue 12, class 1).
  gg_fuzzer(fuzz_lcmlog fuzz_lcmlog.cpp ${_gg_root}/tools/bridge/lcmlog_trial.cpp)
  target_link_libraries(fuzz_lcmlog PRIVATE gg_fuzz_io gyrogonio_lcmtypes CLI11::CLI11)
  set_source_files_properties(${_gg_root}/tools/bridge/lcmlog_trial.cpp PROPERTIES COMPILE_OPTIONS
                              "${GYROGONIO_LCM_COMPILE_OPTIONS}")
endif()
