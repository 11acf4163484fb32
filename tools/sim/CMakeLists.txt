# SPDX-License-Identifier: MIT
# The simulator: a static library (the tests and other tools link it) and the `simulate` subcommand.
# Also included from tests/sim when the tools are not built.
find_package(fmt 9 CONFIG REQUIRED)
add_library(gyrogonio_sim STATIC
  ${CMAKE_CURRENT_LIST_DIR}/motion.cpp ${CMAKE_CURRENT_LIST_DIR}/sensors.cpp ${CMAKE_CURRENT_LIST_DIR}/config.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sim6.cpp)
target_include_directories(gyrogonio_sim PUBLIC ${CMAKE_CURRENT_LIST_DIR})
target_compile_features(gyrogonio_sim PUBLIC cxx_std_20)
target_link_libraries(gyrogonio_sim PUBLIC fmt::fmt PRIVATE gyrogonio_warnings)
# Byte-reproducible output: no fused multiply-add contraction on targets that have FMA.
target_compile_options(gyrogonio_sim PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)

if(TARGET gyrogonio)
  get_target_property(_gyrogonio_type gyrogonio TYPE)
  if(_gyrogonio_type STREQUAL "EXECUTABLE")
    target_sources(gyrogonio PRIVATE ${CMAKE_CURRENT_LIST_DIR}/cmd_simulate.cpp)
    target_link_libraries(gyrogonio PRIVATE gyrogonio_sim)
  endif()
endif()
