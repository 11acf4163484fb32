# LCM 1.5.3 from the project's .venv (the PyPI wheel carries liblcm, its headers, lcmConfig.cmake,
# lcm-gen and the real lcm-logger/lcm-logplayer binaries). Included by the top-level CMakeLists
# when GYROGONIO_BUILD_LCM is ON, before add_subdirectory(tools).
#
# Provides
#   gyrogonio_lcmtypes        INTERFACE target: the generated C++ headers (<gyrogonio/knee_t.hpp>, ...)
#                             and liblcm; link it to use the types and lcm::LCM
#   gyrogonio_lcmtypes_gen    custom target that runs lcm-gen (C++ and Python) at build time
#   GYROGONIO_LCM_FOUND       TRUE
#   GYROGONIO_LCM_GEN_DIR     where the generated code goes (Python package at .../gyrogonio)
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
set(_gyrogonio_lcm_outputs ${GYROGONIO_LCM_GEN_DIR}/gyrogonio/__init__.py)
foreach(_t IN LISTS _gyrogonio_lcm_types)
  get_filename_component(_n ${_t} NAME_WE)
  list(APPEND _gyrogonio_lcm_outputs ${GYROGONIO_LCM_GEN_DIR}/gyrogonio/${_n}.hpp
                                     ${GYROGONIO_LCM_GEN_DIR}/gyrogonio/${_n}.py)
endforeach()
add_custom_command(
  OUTPUT ${_gyrogonio_lcm_outputs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GYROGONIO_LCM_GEN_DIR}
  COMMAND lcm-gen --cpp --cpp-hpath ${GYROGONIO_LCM_GEN_DIR}
                  --python --ppath ${GYROGONIO_LCM_GEN_DIR} ${_gyrogonio_lcm_types}
  DEPENDS ${_gyrogonio_lcm_types} lcm-gen
  COMMENT "lcm-gen: C++ and Python types of lcmtypes/*.lcm"
  VERBATIM)
add_custom_target(gyrogonio_lcmtypes_gen DEPENDS ${_gyrogonio_lcm_outputs})

add_library(gyrogonio_lcmtypes INTERFACE)
# SYSTEM: the generated code is not ours to keep -Wconversion clean; our own code still is.
target_include_directories(gyrogonio_lcmtypes SYSTEM INTERFACE ${GYROGONIO_LCM_GEN_DIR})
target_link_libraries(gyrogonio_lcmtypes INTERFACE lcm)
add_dependencies(gyrogonio_lcmtypes gyrogonio_lcmtypes_gen)
