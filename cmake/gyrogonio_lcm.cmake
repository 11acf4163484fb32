# SPDX-License-Identifier: MIT
# LCM 1.5.3 from the project's .venv (the PyPI wheel carries liblcm, its headers, lcmConfig.cmake,
# lcm-gen and the real lcm-logger/lcm-logplayer binaries). Included by the top-level CMakeLists
# when GYROGONIO_BUILD_LCM is ON, before add_subdirectory(tools).
#
# Provides
#   gyrogonio_lcmtypes        INTERFACE target: the generated C++ headers (<gyrogonio_lcm/knee_t.hpp>, ...)
#                             and liblcm; link it to use the types and lcm::LCM
#   gyrogonio_lcmtypes_gen    custom target that runs lcm-gen (C++ and Python) at build time (part of ALL)
#   GYROGONIO_LCM_FOUND       TRUE
#   GYROGONIO_LCM_GEN_DIR     where the generated code goes (C++ headers and the Python package at
#                             .../gyrogonio_lcm; the LCM package is gyrogonio_lcm, so that it never
#                             shadows the Python extension `gyrogonio` nor the library's <gyrogonio/...>)
#   GYROGONIO_PYTHON_SITE_DIR install destination of the Python types, relative to the prefix:
#                             lib/python3.X/site-packages (X: the .venv's minor version)
#   GYROGONIO_LCM_SITE_PACKAGES  the .venv's site-packages (for PYTHONPATH)
#   GYROGONIO_LCM_BIN_DIR     the wheel's native binaries (lcm-gen, lcm-logger, lcm-logplayer)
#   GYROGONIO_LCM_PYTHON      the .venv's python, which imports the wheel's `lcm` module
#   GYROGONIO_LCM_COMPILE_OPTIONS  options for every translation unit that includes generated
#                             types: LCM 1.5.3's lcm_coretypes.h decodes a double through an
#                             int64_t* (a strict-aliasing violation); GCC -O2/-O3 then reads back
#                             the value the double had *before* decode() (seen: all-zero samples).

set(_gyrogonio_venv ${PROJECT_SOURCE_DIR}/.venv)
# Never name the Python minor version: whatever python3.* the venv was made with.
file(GLOB _gyrogonio_lcm_config
     ${_gyrogonio_venv}/lib/python3*/site-packages/lib/lcm/cmake/lcmConfig.cmake)
if(NOT _gyrogonio_lcm_config)
  message(FATAL_ERROR
    "GYROGONIO_BUILD_LCM is ON but LCM 1.5.3 was not found in ${_gyrogonio_venv} "
    "(looked for lib/python3*/site-packages/lib/lcm/cmake/lcmConfig.cmake).\n"
    "Run scripts/install-deps (it installs lcm==1.5.3 from PyPI into .venv), "
    "or configure with -DGYROGONIO_BUILD_LCM=OFF to build without the LCM bridge.")
endif()
list(GET _gyrogonio_lcm_config 0 _gyrogonio_lcm_config)
get_filename_component(_gyrogonio_lcm_cmake_dir ${_gyrogonio_lcm_config} DIRECTORY)
find_package(lcm 1.5.3 CONFIG PATHS ${_gyrogonio_lcm_cmake_dir} NO_DEFAULT_PATH)
if(NOT lcm_FOUND OR NOT TARGET lcm OR NOT TARGET lcm-gen)
  message(FATAL_ERROR
    "${_gyrogonio_lcm_config} did not define the lcm and lcm-gen targets (need LCM 1.5.3): "
    "run scripts/install-deps, or configure with -DGYROGONIO_BUILD_LCM=OFF")
endif()

get_filename_component(GYROGONIO_LCM_SITE_PACKAGES ${_gyrogonio_lcm_cmake_dir}/../../.. ABSOLUTE)
set(GYROGONIO_LCM_BIN_DIR ${GYROGONIO_LCM_SITE_PACKAGES}/bin)
set(GYROGONIO_LCM_PYTHON ${_gyrogonio_venv}/bin/python)
set(GYROGONIO_LCM_GEN_DIR ${PROJECT_BINARY_DIR}/lcmtypes)
set(GYROGONIO_LCM_COMPILE_OPTIONS $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-strict-aliasing>)
set(GYROGONIO_LCM_FOUND TRUE)
message(STATUS "gyrogonio: LCM ${lcm_VERSION} from ${GYROGONIO_LCM_SITE_PACKAGES}")

# --- generate the types at build time (lcm-gen from the wheel) ----------------
file(GLOB _gyrogonio_lcm_types CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lcmtypes/*.lcm)
set(_gyrogonio_lcm_outputs ${GYROGONIO_LCM_GEN_DIR}/gyrogonio_lcm/__init__.py)
foreach(_t IN LISTS _gyrogonio_lcm_types)
  get_filename_component(_n ${_t} NAME_WE)
  list(APPEND _gyrogonio_lcm_outputs ${GYROGONIO_LCM_GEN_DIR}/gyrogonio_lcm/${_n}.hpp
                                     ${GYROGONIO_LCM_GEN_DIR}/gyrogonio_lcm/${_n}.py)
endforeach()
add_custom_command(
  OUTPUT ${_gyrogonio_lcm_outputs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GYROGONIO_LCM_GEN_DIR}
  COMMAND lcm-gen --cpp --cpp-hpath ${GYROGONIO_LCM_GEN_DIR}
                  --python --ppath ${GYROGONIO_LCM_GEN_DIR} ${_gyrogonio_lcm_types}
  DEPENDS ${_gyrogonio_lcm_types} lcm-gen
  COMMENT "lcm-gen: C++ and Python types of lcmtypes/*.lcm"
  VERBATIM)
# ALL: `cmake --build` then `cmake --install` installs the types even when nothing else uses them.
add_custom_target(gyrogonio_lcmtypes_gen ALL DEPENDS ${_gyrogonio_lcm_outputs})

add_library(gyrogonio_lcmtypes INTERFACE)
# SYSTEM: the generated code is not ours to keep -Wconversion clean; our own code still is.
target_include_directories(gyrogonio_lcmtypes SYSTEM INTERFACE ${GYROGONIO_LCM_GEN_DIR})
target_link_libraries(gyrogonio_lcmtypes INTERFACE lcm)
add_dependencies(gyrogonio_lcmtypes gyrogonio_lcmtypes_gen)

# --- install: the .lcm definitions, the C++ headers and the Python package ------
# The C++ headers go to <prefix>/include/gyrogonio_lcm/ (their own prefix beside the library's
# <gyrogonio/...>), the definitions to <prefix>/share/gyrogonio/lcmtypes/, the Python package to
# <prefix>/lib/python3.X/site-packages/gyrogonio_lcm/ (PYTHONPATH=<that site-packages>, docs/lcm.md).
execute_process(COMMAND ${GYROGONIO_LCM_PYTHON} -c "import sys; print(f'{sys.version_info[0]}.{sys.version_info[1]}')"
                OUTPUT_VARIABLE _gyrogonio_py_version OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0 OR _gyrogonio_py_version STREQUAL "")
  message(FATAL_ERROR "${GYROGONIO_LCM_PYTHON} did not run: run scripts/install-deps")
endif()
set(GYROGONIO_PYTHON_SITE_DIR ${CMAKE_INSTALL_LIBDIR}/python${_gyrogonio_py_version}/site-packages)
if(GYROGONIO_INSTALL)
  install(FILES ${_gyrogonio_lcm_types} DESTINATION ${CMAKE_INSTALL_DATADIR}/gyrogonio/lcmtypes)
  install(DIRECTORY ${GYROGONIO_LCM_GEN_DIR}/gyrogonio_lcm/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gyrogonio_lcm
          FILES_MATCHING PATTERN "*.hpp")
  install(DIRECTORY ${GYROGONIO_LCM_GEN_DIR}/gyrogonio_lcm/ DESTINATION ${GYROGONIO_PYTHON_SITE_DIR}/gyrogonio_lcm
          FILES_MATCHING PATTERN "*.py")
  # The installed CMake package's gyrogonio::lcmtypes (gyrogonioConfig.cmake: find_dependency(lcm)).
  add_library(gyrogonio_lcmtypes_installed INTERFACE)
  set_target_properties(gyrogonio_lcmtypes_installed PROPERTIES EXPORT_NAME lcmtypes)
  target_include_directories(gyrogonio_lcmtypes_installed INTERFACE $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  # lcm-coretypes: LCM's header-only encode/decode (lcm_coretypes.h); add `lcm` to publish. Its
  # double decode breaks strict aliasing (see GYROGONIO_LCM_COMPILE_OPTIONS), hence the option.
  target_link_libraries(gyrogonio_lcmtypes_installed INTERFACE $<INSTALL_INTERFACE:lcm-coretypes>)
  target_compile_options(gyrogonio_lcmtypes_installed INTERFACE
                         $<INSTALL_INTERFACE:$<$<CXX_COMPILER_ID:GNU,Clang>:-fno-strict-aliasing>>)
  install(TARGETS gyrogonio_lcmtypes_installed EXPORT gyrogonioLcmTargets)
  install(EXPORT gyrogonioLcmTargets NAMESPACE gyrogonio:: DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/gyrogonio)
endif()

# --- optional: the lcm-spy type jar (needs a JDK's javac and jar, and the wheel's lcm.jar) ------
# Built with ALL when a JDK is found; without one (or with -DCMAKE_DISABLE_FIND_PACKAGE_Java=ON) the
# target does not exist and nothing else changes.
find_package(Java 1.8 COMPONENTS Development QUIET)
file(GLOB _gyrogonio_lcm_jar ${GYROGONIO_LCM_SITE_PACKAGES}/share/java/lcm.jar ${GYROGONIO_LCM_SITE_PACKAGES}/lcm/share/java/lcm.jar)
if(Java_FOUND AND _gyrogonio_lcm_jar)
  list(GET _gyrogonio_lcm_jar 0 _gyrogonio_lcm_jar)
  set(_jdir ${PROJECT_BINARY_DIR}/lcmtypes-java)
  add_custom_command(
    OUTPUT ${PROJECT_BINARY_DIR}/gyrogonio_lcmtypes.jar
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${_jdir}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_jdir}/src ${_jdir}/classes
    COMMAND lcm-gen --java --jpath ${_jdir}/src ${_gyrogonio_lcm_types}
    COMMAND ${CMAKE_COMMAND} -DJAVAC=${Java_JAVAC_EXECUTABLE} -DCLASSPATH=${_gyrogonio_lcm_jar}
            -DSRC=${_jdir}/src -DOUT=${_jdir}/classes -P ${CMAKE_CURRENT_LIST_DIR}/javac_all.cmake
    COMMAND ${Java_JAR_EXECUTABLE} cf ${PROJECT_BINARY_DIR}/gyrogonio_lcmtypes.jar -C ${_jdir}/classes .
    DEPENDS ${_gyrogonio_lcm_types} lcm-gen
    COMMENT "lcm-gen --java and javac: the lcm-spy type jar"
    VERBATIM)
  add_custom_target(gyrogonio_lcmtypes_jar ALL DEPENDS ${PROJECT_BINARY_DIR}/gyrogonio_lcmtypes.jar)
  set(GYROGONIO_LCM_JAR ${PROJECT_BINARY_DIR}/gyrogonio_lcmtypes.jar)
  if(GYROGONIO_INSTALL)
    # lcm-spy finds the types through CLASSPATH: CLASSPATH=<prefix>/share/java/gyrogonio_lcmtypes.jar lcm-spy
    install(FILES ${GYROGONIO_LCM_JAR} DESTINATION ${CMAKE_INSTALL_DATADIR}/java)
  endif()
  message(STATUS "gyrogonio: lcm-spy type jar target gyrogonio_lcmtypes_jar (javac ${Java_JAVAC_EXECUTABLE})")
else()
  message(STATUS "gyrogonio: no JDK (javac, jar) or no lcm.jar in the wheel: the lcm-spy type jar target is skipped")
endif()
