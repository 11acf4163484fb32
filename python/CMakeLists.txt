# SPDX-License-Identifier: MIT
# The Python extension gyrogonio._gyrogonio (nanobind), built by `pip install .` (pyproject.toml).
find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)
find_package(fmt 9 CONFIG REQUIRED)

# The simulator (gyrogonio.simulate) and the trial helpers (the sample-rate rule) of the tools.
if(NOT TARGET gyrogonio_sim)
  include(${PROJECT_SOURCE_DIR}/tools/sim/CMakeLists.txt)
endif()
if(NOT TARGET gyrogonio_io)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tools/io ${CMAKE_CURRENT_BINARY_DIR}/io)
endif()
# The evaluation of `gyrogonio eval` (gyrogonio.evaluate), the same sources as the command line's.
find_package(CLI11 CONFIG REQUIRED)
find_package(Threads REQUIRED)
include(${PROJECT_SOURCE_DIR}/tools/options/sources.cmake)
add_library(gyrogonio_py_cli STATIC ${GYROGONIO_OPTIONS_SOURCES} ${PROJECT_SOURCE_DIR}/tools/cli/common.cpp ${PROJECT_SOURCE_DIR}/tools/cli/results.cpp
            ${PROJECT_SOURCE_DIR}/tools/cli/tables.cpp ${PROJECT_SOURCE_DIR}/tools/cli/six_axis.cpp)
target_include_directories(gyrogonio_py_cli PUBLIC ${PROJECT_SOURCE_DIR}/tools)
target_link_libraries(gyrogonio_py_cli PUBLIC gyrogonio_io CLI11::CLI11 fmt::fmt Threads::Threads)
set_target_properties(gyrogonio_io gyrogonio_py_cli gyrogonio_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)

nanobind_add_module(_gyrogonio NB_STATIC src/module.cpp)
target_link_libraries(_gyrogonio PRIVATE gyrogonio::gyrogonio gyrogonio_py_cli gyrogonio_io gyrogonio_sim fmt::fmt)
install(TARGETS _gyrogonio LIBRARY DESTINATION gyrogonio)
