# SPDX-License-Identifier: MIT
# The options layer's sources, for every target that compiles them (tools/, tests/cli, python/, fuzz/).
set(GYROGONIO_OPTIONS_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/config.cpp ${CMAKE_CURRENT_LIST_DIR}/error.cpp ${CMAKE_CURRENT_LIST_DIR}/guard.cpp
    ${CMAKE_CURRENT_LIST_DIR}/input.cpp
    ${CMAKE_CURRENT_LIST_DIR}/method.cpp ${CMAKE_CURRENT_LIST_DIR}/resolve.cpp ${CMAKE_CURRENT_LIST_DIR}/six_axis.cpp)
