# SPDX-License-Identifier: MIT
# Reliability: estimator invariants under hostile input, long runs, the bad-input corpus and the
# bridge's fault handling. The long runs are compute only (8.64 M + 3.6 M samples per method).
gyrogonio_add_test(test_reliability_invariants test_invariants.cpp)
gyrogonio_add_test(test_reliability_longrun test_longrun.cpp)

# The corpus runs the gyrogonio executable on every case of tests/cli/bad and corpus/.
if(TARGET gyrogonio)
  get_target_property(_rel_gyrogonio_type gyrogonio TYPE)
  if(_rel_gyrogonio_type STREQUAL "EXECUTABLE")
    gyrogonio_add_test(test_reliability_corpus test_corpus.cpp)
    target_compile_definitions(test_reliability_corpus PRIVATE GYROGONIO_EXE="$<TARGET_FILE:gyrogonio>")
    add_dependencies(test_reliability_corpus gyrogonio)
    # Round two (issue 12): each failure class through the binary, and output = input refusal
    # for every file-valued option of every subcommand.
    find_package(ZLIB REQUIRED)
    gyrogonio_add_test(test_reliability_round2 test_round2.cpp test_output_is_input.cpp)
    target_compile_definitions(test_reliability_round2 PRIVATE GYROGONIO_EXE="$<TARGET_FILE:gyrogonio>")
    target_link_libraries(test_reliability_round2 PRIVATE ZLIB::ZLIB)
    add_dependencies(test_reliability_round2 gyrogonio)
    # GCC 12 reports a false -Wmaybe-uninitialized inside libstdc++'s std::regex under -fsanitize=address
    # (as for robust_ablation); only on the file that uses <regex>.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      set_source_files_properties(test_output_is_input.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized")
    endif()
    if(GYROGONIO_LCM_FOUND AND TARGET gyrogonio_lcmtypes)
      target_link_libraries(test_reliability_round2 PRIVATE gyrogonio_lcmtypes)
      target_compile_definitions(test_reliability_round2 PRIVATE GYROGONIO_R2_HAVE_LCM=1)
      target_compile_options(test_reliability_round2 PRIVATE ${GYROGONIO_LCM_COMPILE_OPTIONS})
    endif()
  endif()
endif()

# Bridge faults through the real LCM transport, on file:// and memq:// only (no network).
if(GYROGONIO_LCM_FOUND AND TARGET gyrogonio_bridge)
  find_package(CLI11 CONFIG REQUIRED)
  gyrogonio_add_test(test_reliability_bridge test_bridge_faults.cpp)
  target_link_libraries(test_reliability_bridge PRIVATE gyrogonio_bridge CLI11::CLI11)
  # Once on a real bus: udpm inside a private network namespace, SKIPPED (77) where none can be made.
  if(TARGET gyrogonio)
    add_test(NAME reliability_udpm_faults_netns
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/udpm_faults_netns.sh $<TARGET_FILE:gyrogonio> ${GYROGONIO_LCM_PYTHON}
                     ${GYROGONIO_LCM_GEN_DIR})
    set_tests_properties(reliability_udpm_faults_netns PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 RUN_SERIAL TRUE)
  endif()
  # bridge --state: killed with SIGKILL mid-gait and restarted on the same stream, it resumes with the
  # saved nulls and tilts, estimate for estimate equal to an uninterrupted bridge (file:// only).
  if(TARGET gyrogonio)
    add_test(NAME reliability_bridge_kill_restart
             COMMAND ${GYROGONIO_LCM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bridge_kill_restart.py $<TARGET_FILE:gyrogonio>
                     ${CMAKE_CURRENT_BINARY_DIR}/kill_restart)
    set_tests_properties(reliability_bridge_kill_restart PROPERTIES
                         ENVIRONMENT "PYTHONPATH=${GYROGONIO_LCM_GEN_DIR}" TIMEOUT 180 LABELS reliability)
  endif()
endif()

# Regression tests of fuzzing and review findings (docs/reliability.md, "Findings"), all fixed.
add_executable(test_reliability_regressions test_regressions.cpp)
target_link_libraries(test_reliability_regressions PRIVATE gyrogonio::gyrogonio gyrogonio_warnings Catch2::Catch2WithMain)
target_compile_definitions(test_reliability_regressions PRIVATE GYROGONIO_BINARY_DIR="${PROJECT_BINARY_DIR}")
if(GYROGONIO_LCM_FOUND AND TARGET gyrogonio_bridge)
  target_sources(test_reliability_regressions PRIVATE test_regressions_bridge.cpp)
  target_link_libraries(test_reliability_regressions PRIVATE gyrogonio_bridge)
endif()
add_test(NAME reliability_regressions COMMAND test_reliability_regressions)
set_tests_properties(reliability_regressions PROPERTIES LABELS reliability)
