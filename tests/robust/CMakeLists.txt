# SPDX-License-Identifier: MIT
# The robust method (include/gyrogonio/robust.hpp): one Catch2 binary.
gyrogonio_add_test(test_robust test_robust.cpp test_robust_alloc.cpp test_robust_real.cpp)

# Not a test: the ablation table of docs/robust.md (run by hand on a simulated set).
add_executable(robust_ablation robust_ablation.cpp)
target_link_libraries(robust_ablation PRIVATE gyrogonio::gyrogonio gyrogonio_warnings)

# The robust options of the CLI reach the estimator (truth and stated-pose checks).
if(TARGET gyrogonio)
  add_test(NAME robust_cli_options
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_options.sh $<TARGET_FILE:gyrogonio> ${PROJECT_SOURCE_DIR}/data
                   ${CMAKE_CURRENT_BINARY_DIR}/cli_options)
  # `gyrogonio fit-chain` recovers a simulated geometry and the fit lowers the error against truth.
  add_test(NAME robust_fit_chain_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fit_chain.sh $<TARGET_FILE:gyrogonio> ${PROJECT_SOURCE_DIR}/data
                   ${CMAKE_CURRENT_BINARY_DIR}/fit_chain)
endif()
# GCC 12 reports a false -Wmaybe-uninitialized inside libstdc++'s std::regex under -fsanitize=address.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(robust_ablation PRIVATE -Wno-maybe-uninitialized)
endif()

# The rule of tests/shared_data.hpp, on the real-data test itself: with the shared folder absent it
# skips, unless GYROGONIO_REQUIRE_SHARED is set, when it fails. Both are asserted on the output, so
# that this test passes (it checks the skip) rather than being counted as a skipped test itself.
if(TARGET test_robust)
  add_test(NAME shared_data_absent_skips COMMAND test_robust "[real]")
  set_tests_properties(shared_data_absent_skips PROPERTIES
    ENVIRONMENT "GYROGONIO_SHARED_DIR=${CMAKE_CURRENT_BINARY_DIR}/no-such-shared;GYROGONIO_REQUIRE_SHARED="
    PASS_REGULAR_EXPRESSION "broad_02_slow_rotation.csv not present"
    FAIL_REGULAR_EXPRESSION "FAILED")
  add_test(NAME shared_data_absent_fails_when_required COMMAND test_robust "[real]")
  set_tests_properties(shared_data_absent_fails_when_required PROPERTIES
    ENVIRONMENT "GYROGONIO_SHARED_DIR=${CMAKE_CURRENT_BINARY_DIR}/no-such-shared;GYROGONIO_REQUIRE_SHARED=1"
    PASS_REGULAR_EXPRESSION "GYROGONIO_REQUIRE_SHARED is set")
endif()

# Starting in motion (issue 13): robust on the simulator's walking, pendulum and sit-stand-sit cut
# mid-motion, against the same recording started still.
if(TARGET gyrogonio_sim)
  gyrogonio_add_test(test_robust_start test_start_anywhere.cpp)
  target_link_libraries(test_robust_start PRIVATE gyrogonio_sim)
endif()
