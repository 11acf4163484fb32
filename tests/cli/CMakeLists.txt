# SPDX-License-Identifier: MIT
# Command-line tests: in-process (tools/io, results files) and end to end (the built binary).
if(NOT TARGET gyrogonio_io)
  return()
endif()
include(${PROJECT_SOURCE_DIR}/tools/options/sources.cmake)
gyrogonio_add_test(test_cli test_io.cpp test_reader.cpp test_e2e.cpp test_eval_batch.cpp ${GYROGONIO_OPTIONS_SOURCES}
  ${PROJECT_SOURCE_DIR}/tools/cli/common.cpp ${PROJECT_SOURCE_DIR}/tools/cli/results.cpp
  ${PROJECT_SOURCE_DIR}/tools/cli/six_axis.cpp)
target_link_libraries(test_cli PRIVATE gyrogonio_io CLI11::CLI11)
target_include_directories(test_cli PRIVATE ${PROJECT_SOURCE_DIR}/tools ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_cli PRIVATE GYROGONIO_EXE="$<TARGET_FILE:gyrogonio>")
add_dependencies(test_cli gyrogonio)

# Not a test: reader throughput, `bench_cli_read FILE` (docs/cli.md, "Performance").
add_executable(bench_cli_read EXCLUDE_FROM_ALL bench_read.cpp)
target_link_libraries(bench_cli_read PRIVATE gyrogonio_io gyrogonio_warnings)

# eval --velocity-diff and --p-adjust against simulated truth and Holm's definition (tests/cli/eval_options.py).
if(TARGET gyrogonio)
  add_test(NAME eval_velocity_diff_p_adjust
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/eval_options.py $<TARGET_FILE:gyrogonio> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/eval_options)
  set_tests_properties(eval_velocity_diff_p_adjust PROPERTIES TIMEOUT 300)
  # noise --format json: valid JSON holding exactly the CSV's figures (tests/cli/noise_json.py).
  add_test(NAME noise_format_json
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/noise_json.py $<TARGET_FILE:gyrogonio> ${PROJECT_SOURCE_DIR})
endif()

# Split runs: a trial cut in two, the second piece from the first's state, equals the whole run byte
# for byte (every method, every shipped trial, four split points); states of other parameters refused.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  add_test(NAME estimate_state_split
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/state_split.py $<TARGET_FILE:gyrogonio>
                   ${PROJECT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR}/state_split)
  set_tests_properties(estimate_state_split PROPERTIES TIMEOUT 900)
  # A lab's own recording (issue 16): ;, CRLF, units row, m/s^2, rad/s, repeated time, empty cells, the
  # thigh board turned 90 deg, 1 kHz; made from the simulator's output in the test, read with options only.
  add_test(NAME lab_recording
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/lab_recording.py $<TARGET_FILE:gyrogonio>
                   ${CMAKE_CURRENT_BINARY_DIR}/lab_recording)
  set_tests_properties(lab_recording PROPERTIES TIMEOUT 300)
endif()

# estimate TRIALS... -o DIR (one output per trial, refusals) and --format sto read by OpenSim's rules
# (tests/cli/estimate_many_sto.py, issue 16).
if(Python3_FOUND)
  add_test(NAME estimate_many_sto
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/estimate_many_sto.py $<TARGET_FILE:gyrogonio>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/estimate_many_sto)
  set_tests_properties(estimate_many_sto PROPERTIES TIMEOUT 300)
endif()

# report on IMU-only trials and a 10-minute 1 kHz trial, in headless Chromium when installed
# (tests/cli/report_imu.py, issue 16).
if(Python3_FOUND)
  add_test(NAME report_imu
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/report_imu.py $<TARGET_FILE:gyrogonio>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/report_imu)
  set_tests_properties(report_imu PROPERTIES TIMEOUT 600)
endif()

# segment and eval --segment read a lab's single-segment file with the reading options (issue 16 item 1):
# byte-identical output to the clean file, the options' warnings and errors (tests/cli/segment_reading.py).
if(Python3_FOUND)
  add_test(NAME segment_reading
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/segment_reading.py $<TARGET_FILE:gyrogonio>
                   ${CMAKE_CURRENT_BINARY_DIR}/segment_reading)
  set_tests_properties(segment_reading PROPERTIES TIMEOUT 300)
endif()
