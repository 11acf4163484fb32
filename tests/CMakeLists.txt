# SPDX-License-Identifier: MIT
find_package(Catch2 3 CONFIG)
if(NOT Catch2_FOUND)
  message(FATAL_ERROR "the tests need Catch2 v3: run scripts/install-deps "
                      "(Debian: apt-get install -t bookworm-backports catch2)")
endif()
include(Catch)

# Each area has its own folder and CMakeLists; they share this helper.
function(gyrogonio_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE gyrogonio::gyrogonio gyrogonio_warnings Catch2::Catch2WithMain)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR})  # shared_data.hpp
  target_compile_definitions(${name} PRIVATE
    GYROGONIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GYROGONIO_BINARY_DIR="${PROJECT_BINARY_DIR}")
  catch_discover_tests(${name} DISCOVERY_MODE PRE_TEST)
endfunction()

foreach(area lib consumer sim cli lcm robust reliability six_axis)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

# Every output of the tools on the shipped trials, byte for byte (scripts/check-outputs): a refactor
# that changes any result fails here. After an intended change: scripts/check-outputs BUILD --update.
if(TARGET gyrogonio AND GYROGONIO_LCM_FOUND AND TARGET gyrogonio_bridge)
  add_test(NAME outputs_unchanged
           COMMAND ${GYROGONIO_LCM_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/check-outputs ${PROJECT_BINARY_DIR})
  set_tests_properties(outputs_unchanged PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
endif()

# The Python package (pyproject.toml, python/): pip-installed into a fresh venv and checked against the
# command line. Not in the sanitizer build (pip builds the extension with its own flags).
if(TARGET gyrogonio AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  add_test(NAME python_package
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/python/run.sh $<TARGET_FILE:gyrogonio> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/python)
  set_tests_properties(python_package PROPERTIES TIMEOUT 1200 LABELS python)
endif()

# Every command output the README shows (a block starting `$ $G ...` or after `<!-- output-of: ... -->`)
# is what the command prints today (tests/readme/check_readme.py): its figures cannot drift.
if(TARGET gyrogonio)
  add_test(NAME readme_outputs
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/readme/check_readme.py $<TARGET_FILE:gyrogonio>
                   ${PROJECT_SOURCE_DIR} README.md docs/six-axis.md docs/cli.md)
endif()

# docs/architecture.md and the README's layout name every folder, header and script of the tree, and
# nothing that is not there (tests/readme/check_architecture.py).
add_test(NAME architecture_matches_tree
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/readme/check_architecture.py ${PROJECT_SOURCE_DIR})

# Every figure table of README and docs/robust.md under a `<!-- table-of: COMMAND -->` comment is what
# COMMAND prints today, within two units of each figure's last digit (tests/readme/check_tables.py).
if(TARGET gyrogonio)
  add_test(NAME figure_tables
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/readme/check_tables.py $<TARGET_FILE:gyrogonio>
                   ${PROJECT_SOURCE_DIR} ABLATION=$<TARGET_FILE:robust_ablation> README.md docs/robust.md)
  set_tests_properties(figure_tables PROPERTIES TIMEOUT 1800)
endif()
if(TARGET gyrogonio)
  # ... and the checker itself catches each kind of drift (a figure 3 units off, a velocity 3 units
  # off, a row that is gone) and accepts two units.
  add_test(NAME figure_tables_detects_drift
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/readme/check_tables.py $<TARGET_FILE:gyrogonio>
                   ${CMAKE_CURRENT_SOURCE_DIR}/readme/fixtures drift.md)
  set_tests_properties(figure_tables_detects_drift PROPERTIES PASS_REGULAR_EXPRESSION "0 passed, 3 failed, 0 skipped")
  add_test(NAME figure_tables_tolerance
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/readme/check_tables.py $<TARGET_FILE:gyrogonio>
                   ${CMAKE_CURRENT_SOURCE_DIR}/readme/fixtures within.md)
endif()

# Every source file names its licence (scripts/check-spdx; LICENSE is MIT).
add_test(NAME spdx_lines COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check-spdx ${PROJECT_SOURCE_DIR})
