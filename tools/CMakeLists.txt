find_package(CLI11 CONFIG)
find_package(fmt 9 CONFIG)
if(NOT CLI11_FOUND OR NOT fmt_FOUND)
  message(FATAL_ERROR "the gyrogonio tool needs CLI11 2.1 and fmt 9: run scripts/install-deps "
                      "(Debian: apt-get install libcli11-dev libfmt-dev)")
endif()
find_package(Threads REQUIRED)

# The command-line tool: one binary, subcommands registered by the files that define them.
add_executable(gyrogonio gyrogonio/main.cpp)
target_link_libraries(gyrogonio PRIVATE gyrogonio::gyrogonio gyrogonio_warnings CLI11::CLI11 fmt::fmt Threads::Threads)
target_include_directories(gyrogonio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# Each area adds its sources to the gyrogonio executable (and to libraries the tests reuse).
foreach(area common io sim cli bridge robust)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

if(GYROGONIO_INSTALL)
  install(TARGETS gyrogonio RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
