# SPDX-License-Identifier: MIT
# Consume the installed package with find_package, as a downstream project would.
# The test needs nothing built: it installs gyrogonio from the source tree itself. With LCM (the
# .venv's wheel) it installs the LCM types too and builds and imports them from the prefix.
add_test(NAME consumer_find_package
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
    -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/project
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DBUILD_TYPE=$<CONFIG>
    "-DLCM_PYTHON=${GYROGONIO_LCM_PYTHON}"
    "-DLCM_SITE_PACKAGES=${GYROGONIO_LCM_SITE_PACKAGES}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer_test.cmake)
set_tests_properties(consumer_find_package PROPERTIES LABELS "consumer;install" TIMEOUT 300)
