# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.21)
project(gyrogonio VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Absolute knee angle and angular velocity from two accelerometer + rate-gyro clusters")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(GYROGONIO_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(GYROGONIO_BUILD_TOOLS "Build the gyrogonio command-line tool" ${PROJECT_IS_TOP_LEVEL})
option(GYROGONIO_BUILD_LCM "Build the LCM bridge (needs LCM 1.5.3 from the project's .venv)" ${PROJECT_IS_TOP_LEVEL})
option(GYROGONIO_BUILD_BENCH "Build the Google Benchmark benchmarks" OFF)
option(GYROGONIO_INSTALL "Generate the install target" ${PROJECT_IS_TOP_LEVEL})
option(GYROGONIO_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(GYROGONIO_BUILD_PYTHON "Build the Python extension (pip install . sets it; needs nanobind)" OFF)

find_package(Eigen3 3.4 CONFIG)
if(NOT Eigen3_FOUND)
  message(FATAL_ERROR "gyrogonio needs Eigen 3.4: run scripts/install-deps (Debian: apt-get install libeigen3-dev)")
endif()

# --- the header-only library -------------------------------------------------
# The CMake target is gyrogonio_headers (the executable is `gyrogonio`); it is exported and
# aliased as gyrogonio::gyrogonio, the only name users see.
add_library(gyrogonio_headers INTERFACE)
add_library(gyrogonio::gyrogonio ALIAS gyrogonio_headers)
set_target_properties(gyrogonio_headers PROPERTIES EXPORT_NAME gyrogonio)
# gyrogonio/version.hpp is generated from the project version into the build tree.
configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/include/gyrogonio/version.hpp @ONLY)
target_include_directories(gyrogonio_headers INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(gyrogonio_headers INTERFACE cxx_std_20)
target_link_libraries(gyrogonio_headers INTERFACE Eigen3::Eigen)

# Warning flags for the project's own targets (never added to CMAKE_CXX_FLAGS).
add_library(gyrogonio_warnings INTERFACE)
target_compile_options(gyrogonio_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>
  $<$<AND:$<CXX_COMPILER_ID:GNU,Clang>,$<BOOL:${GYROGONIO_WARNINGS_AS_ERRORS}>>:-Werror>)

if(GYROGONIO_BUILD_TOOLS)
  # Found here, not in tools/, so the tests of the tools see the same imported targets.
  find_package(CLI11 CONFIG)
  find_package(fmt 9 CONFIG)
  if(NOT CLI11_FOUND OR NOT fmt_FOUND)
    message(FATAL_ERROR "the gyrogonio tool needs CLI11 2.1 and fmt 9: run scripts/install-deps "
                        "(Debian: apt-get install libcli11-dev libfmt-dev)")
  endif()
  find_package(Threads REQUIRED)
endif()
if(GYROGONIO_BUILD_LCM)
  include(cmake/gyrogonio_lcm.cmake OPTIONAL RESULT_VARIABLE _gyrogonio_lcm_cmake)
endif()
if(GYROGONIO_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(GYROGONIO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GYROGONIO_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(GYROGONIO_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# --- install / package -------------------------------------------------------
if(GYROGONIO_INSTALL)
  set(GYROGONIO_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/gyrogonio)
  install(DIRECTORY include/gyrogonio DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS gyrogonio_headers EXPORT gyrogonioTargets)
  install(EXPORT gyrogonioTargets NAMESPACE gyrogonio:: DESTINATION ${GYROGONIO_CMAKE_DIR})
  configure_package_config_file(cmake/gyrogonioConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/gyrogonioConfig.cmake INSTALL_DESTINATION ${GYROGONIO_CMAKE_DIR})
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/gyrogonioConfigVersion.cmake
    COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gyrogonioConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/gyrogonioConfigVersion.cmake
          DESTINATION ${GYROGONIO_CMAKE_DIR})
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/include/gyrogonio/version.hpp
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gyrogonio)
  # pkg-config, beside the CMake package (the prefix is the one given at configure time).
  configure_file(cmake/gyrogonio.pc.in ${CMAKE_CURRENT_BINARY_DIR}/gyrogonio.pc @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gyrogonio.pc DESTINATION ${CMAKE_INSTALL_DATADIR}/pkgconfig)
  # The licence and the documentation (share/doc/gyrogonio).
  install(FILES LICENSE README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
  install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} FILES_MATCHING PATTERN "*.md")
endif()
