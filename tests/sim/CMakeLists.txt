# Simulator physics, reproducibility and the paper's qualitative findings on simulated trials.
if(NOT TARGET gyrogonio_sim)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tools/sim ${CMAKE_CURRENT_BINARY_DIR}/gyrogonio_sim)
endif()
gyrogonio_add_test(test_sim test_physics.cpp test_sensors.cpp test_repro.cpp test_findings.cpp)
target_link_libraries(test_sim PRIVATE gyrogonio_sim)
