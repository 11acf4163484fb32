# SPDX-License-Identifier: MIT
# A downstream project that uses the *installed* gyrogonio package, as a user would.
cmake_minimum_required(VERSION 3.21)
project(gyrogonio_consumer LANGUAGES CXX)

if(WITH_LCM)
  find_package(gyrogonio 0.1 CONFIG REQUIRED COMPONENTS lcmtypes)
else()
  find_package(gyrogonio 0.1 CONFIG REQUIRED)
endif()

# The README's library example, extracted from README.md by run_consumer_test.cmake.
if(NOT EXAMPLE_SOURCE)
  message(FATAL_ERROR "pass -DEXAMPLE_SOURCE=<the README example extracted to a .cpp>")
endif()
add_executable(example ${EXAMPLE_SOURCE})
target_link_libraries(example PRIVATE gyrogonio::gyrogonio)

# Every installed header compiles on its own, with the offline DSP/eval parts too.
add_executable(headers ${CMAKE_CURRENT_SOURCE_DIR}/headers.cpp)
target_link_libraries(headers PRIVATE gyrogonio::gyrogonio)

# The installed LCM types: gyrogonio::lcmtypes (and LCM's own lcm to publish).
if(WITH_LCM)
  add_executable(lcm_consumer ${CMAKE_CURRENT_SOURCE_DIR}/lcm_consumer.cpp)
  target_link_libraries(lcm_consumer PRIVATE gyrogonio::gyrogonio gyrogonio::lcmtypes lcm)
endif()
