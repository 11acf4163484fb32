# SPDX-License-Identifier: MIT
# The 6-axis estimators (include/gyrogonio/inclination.hpp): analytic and real-data tests.
find_package(ZLIB REQUIRED)  # the BROAD 6-axis trials are read as .csv.gz (Debian: zlib1g-dev)
gyrogonio_add_test(test_six_axis test_inclination.cpp test_inclination_real.cpp test_hinge.cpp test_hinge_knee.cpp)
target_link_libraries(test_six_axis PRIVATE ZLIB::ZLIB)
gyrogonio_add_test(test_six_axis_alloc test_inclination_alloc.cpp ../lcm/alloc_counter.cpp)

# Not a test: the table of docs/six-axis.md (six_axis_table [--offline] [KEY=VALUE ...]).
add_executable(six_axis_table broad6_table.cpp)
target_link_libraries(six_axis_table PRIVATE gyrogonio::gyrogonio gyrogonio_warnings ZLIB::ZLIB)
target_compile_definitions(six_axis_table PRIVATE GYROGONIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# `gyrogonio segment` and `eval --segment` on real trials, scored independently with awk.
if(TARGET gyrogonio)
  add_test(NAME six_axis_segment_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/segment_cli.sh $<TARGET_FILE:gyrogonio>
                   ${PROJECT_SOURCE_DIR}/../shared/real-data ${CMAKE_CURRENT_BINARY_DIR}/segment_cli)
  set_tests_properties(six_axis_segment_cli PROPERTIES SKIP_RETURN_CODE 77)
endif()

# 6-axis knee files through estimate/eval: simulated mountings against aligned boards (20 seeds), the
# input options on the extra columns, bad input, and a knee built from a real BROAD IMU (tests/six_axis/knee_cli.py).
find_package(Python3 COMPONENTS Interpreter)
if(TARGET gyrogonio AND Python3_FOUND)
  add_test(NAME six_axis_knee_cli
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/knee_cli.py $<TARGET_FILE:gyrogonio>
                   ${PROJECT_SOURCE_DIR}/../shared/real-data ${CMAKE_CURRENT_BINARY_DIR}/knee_cli
                   ${PROJECT_SOURCE_DIR}/docs/six-axis.md)
  set_tests_properties(six_axis_knee_cli PROPERTIES TIMEOUT 900)
endif()
