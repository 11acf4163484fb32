# SPDX-License-Identifier: MIT
# Library tests: every test_*.cpp in this folder goes into one Catch2 binary.
file(GLOB _lib_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
if(_lib_tests)
  gyrogonio_add_test(test_lib ${_lib_tests})
endif()
