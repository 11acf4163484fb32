# SPDX-License-Identifier: MIT
# Simulator physics, reproducibility, the `simulate` subcommand in-process, and the paper's
# qualitative findings on simulated trials.
if(NOT TARGET gyrogonio_sim)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tools/sim ${CMAKE_CURRENT_BINARY_DIR}/gyrogonio_sim)
endif()
# cmd_simulate writes through the tool's atomic writer and input/output guard (tools/io).
if(NOT TARGET gyrogonio_io)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tools/io ${CMAKE_CURRENT_BINARY_DIR}/gyrogonio_io)
endif()
find_package(CLI11 CONFIG REQUIRED)
gyrogonio_add_test(test_sim test_physics.cpp test_sensors.cpp test_repro.cpp test_findings.cpp test_cli.cpp
  ${PROJECT_SOURCE_DIR}/tools/sim/cmd_simulate.cpp ${PROJECT_SOURCE_DIR}/tools/options/error.cpp)
target_include_directories(test_sim PRIVATE ${PROJECT_SOURCE_DIR}/tools)
target_link_libraries(test_sim PRIVATE gyrogonio_sim gyrogonio_io CLI11::CLI11)

# The measured sensor model (scripts/measure-sensor-model on ../shared/real-data/broad-6axis) equals the
# simulator's `--sensor-model broad`, which applies before the explicit options (tests/sim/sensor_model.py).
if(TARGET gyrogonio)
  add_test(NAME sensor_model_preset
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/sensor_model.py $<TARGET_FILE:gyrogonio> ${PROJECT_SOURCE_DIR})
  set_tests_properties(sensor_model_preset PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()
if(TARGET gyrogonio)
  add_test(NAME sensor_model_figures
           COMMAND python3 ${PROJECT_SOURCE_DIR}/tests/readme/check_tables.py $<TARGET_FILE:gyrogonio>
                   ${PROJECT_SOURCE_DIR} docs/sensor-models.md)
  set_tests_properties(sensor_model_figures PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()
