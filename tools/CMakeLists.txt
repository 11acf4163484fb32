# SPDX-License-Identifier: MIT
# CLI11, fmt and Threads are found by the top-level CMakeLists.txt.

# The command-line tool: one binary, subcommands registered by the files that define them.
add_executable(gyrogonio gyrogonio/main.cpp)
target_link_libraries(gyrogonio PRIVATE gyrogonio::gyrogonio gyrogonio_warnings CLI11::CLI11 fmt::fmt Threads::Threads)
target_include_directories(gyrogonio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# Each area adds its sources to the gyrogonio executable (and to libraries the tests reuse).
foreach(area io options sim cli bridge)
  add_subdirectory(${area})
endforeach()

if(GYROGONIO_INSTALL)
  # CMake drops the build RPATH on install; give the installed binary the wheel's lib/ (.venv),
  # so it finds liblcm.so without LD_LIBRARY_PATH (tests/lcm/installed_binary.sh).
  if(GYROGONIO_LCM_FOUND)
    set_target_properties(gyrogonio PROPERTIES INSTALL_RPATH "${GYROGONIO_LCM_SITE_PACKAGES}/lib")
  endif()
  install(TARGETS gyrogonio RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
