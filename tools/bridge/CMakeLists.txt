# SPDX-License-Identifier: MIT
# The LCM bridge: `gyrogonio bridge`, `gyrogonio replay` and the ".lcmlog" trial loader.
# Needs cmake/gyrogonio_lcm.cmake (GYROGONIO_BUILD_LCM=ON); without it the tool builds without them.
if(NOT GYROGONIO_LCM_FOUND)
  return()
endif()

# Headers of the bridge (transport-independent core + LCM transport) for the tool and tests/lcm.
add_library(gyrogonio_bridge INTERFACE)
target_include_directories(gyrogonio_bridge INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(gyrogonio_bridge INTERFACE gyrogonio::gyrogonio gyrogonio_lcmtypes)
# lcm_bridge.hpp runs io::PlausibilityCheck on the samples (tools/io/plausibility.cpp).
if(TARGET gyrogonio_io)
  target_link_libraries(gyrogonio_bridge INTERFACE gyrogonio_io)
endif()

set(_bridge_sources cmd_bridge.cpp cmd_replay.cpp lcmlog_trial.cpp)
target_sources(gyrogonio PRIVATE ${_bridge_sources})
# Only these files include the generated types: relax strict aliasing for them, not the whole tool.
set_source_files_properties(${_bridge_sources} TARGET_DIRECTORY gyrogonio
                            PROPERTIES COMPILE_OPTIONS "${GYROGONIO_LCM_COMPILE_OPTIONS}")
target_link_libraries(gyrogonio PRIVATE gyrogonio_bridge)
if(TARGET gyrogonio_io)
  target_link_libraries(gyrogonio PRIVATE gyrogonio_io)
endif()
