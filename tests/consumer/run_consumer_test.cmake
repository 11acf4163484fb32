# SPDX-License-Identifier: MIT
# ctest driver: configure gyrogonio's own source tree as a plain library (no tests,
# tools or LCM), `cmake --install` it into a fresh prefix, then configure, build and
# run a consumer project that only knows find_package(gyrogonio CONFIG REQUIRED).
# Starting from the source tree rather than the developer's build keeps the test
# independent of which optional parts that build has enabled.
#
# Inputs (-D): SOURCE_DIR, WORK_DIR, CONSUMER_DIR, GENERATOR, CXX_COMPILER, BUILD_TYPE; optional
# LCM_PYTHON and LCM_SITE_PACKAGES (the .venv's LCM wheel): then gyrogonio is configured with
# GYROGONIO_BUILD_LCM=ON (and no Java, so the lcm-spy jar target is skipped), built (lcm-gen) and
# installed, and the consumer also builds a C++ program on the installed LCM types
# (find_package(gyrogonio COMPONENTS lcmtypes)) and imports the installed Python types.
foreach(v SOURCE_DIR WORK_DIR CONSUMER_DIR GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run_consumer_test.cmake: -D${v}=... is required")
  endif()
endforeach()
if(NOT BUILD_TYPE)
  set(BUILD_TYPE Release)
endif()

file(REMOVE_RECURSE "${WORK_DIR}")
set(lib_build "${WORK_DIR}/gyrogonio-build")
set(prefix "${WORK_DIR}/prefix")
set(app_build "${WORK_DIR}/consumer-build")

function(step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer test: ${what} failed (${rc})\n${out}\n${err}")
  endif()
  message(STATUS "consumer test: ${what}: ok")
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

set(with_lcm OFF)
if(LCM_PYTHON AND LCM_SITE_PACKAGES AND EXISTS "${LCM_PYTHON}")
  set(with_lcm ON)
endif()
step("configure gyrogonio"
  "${CMAKE_COMMAND}" -S "${SOURCE_DIR}" -B "${lib_build}" -G "${GENERATOR}"
  "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}" "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}"
  -DGYROGONIO_BUILD_TESTS=OFF -DGYROGONIO_BUILD_TOOLS=OFF -DGYROGONIO_BUILD_LCM=${with_lcm}
  -DCMAKE_DISABLE_FIND_PACKAGE_Java=ON -DGYROGONIO_BUILD_BENCH=OFF -DGYROGONIO_INSTALL=ON)
if(with_lcm)
  if(NOT step_output MATCHES "lcm-spy type jar target is skipped")
    message(FATAL_ERROR "consumer test: without Java the configure did not say the jar target is skipped:\n${step_output}")
  endif()
  step("build gyrogonio (lcm-gen)" "${CMAKE_COMMAND}" --build "${lib_build}")
endif()
step("cmake --install" "${CMAKE_COMMAND}" --install "${lib_build}" --prefix "${prefix}")
# Nothing below may reach into a build tree: the build of gyrogonio goes before the consumer's.
file(REMOVE_RECURSE "${lib_build}")

foreach(f include/gyrogonio/gyrogonio.hpp include/gyrogonio/butterworth.hpp include/gyrogonio/eval.hpp
          include/gyrogonio/version.hpp include/gyrogonio/robust/fit.hpp share/pkgconfig/gyrogonio.pc
          share/doc/gyrogonio/LICENSE share/doc/gyrogonio/README.md share/doc/gyrogonio/conventions.md
          share/doc/gyrogonio/architecture.md share/doc/gyrogonio/cli.md)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "consumer test: ${f} was not installed under ${prefix}")
  endif()
endforeach()
set(site "")
if(with_lcm)
  file(GLOB site "${prefix}/lib/python3*/site-packages")
  if(NOT site)
    message(FATAL_ERROR "consumer test: no lib/python3*/site-packages under ${prefix}")
  endif()
  foreach(f share/gyrogonio/lcmtypes/knee_t.lcm share/gyrogonio/lcmtypes/raw_cluster_t.lcm
            share/gyrogonio/lcmtypes/raw_imu_t.lcm share/gyrogonio/lcmtypes/raw_imu_pair_t.lcm
            include/gyrogonio_lcm/knee_t.hpp include/gyrogonio_lcm/bridge_status_t.hpp
            include/gyrogonio_lcm/raw_imu_t.hpp include/gyrogonio_lcm/raw_imu_pair_t.hpp
            share/cmake/gyrogonio/gyrogonioLcmTargets.cmake share/doc/gyrogonio/lcm.md)
    if(NOT EXISTS "${prefix}/${f}")
      message(FATAL_ERROR "consumer test: ${f} was not installed under ${prefix}")
    endif()
  endforeach()
  if(NOT EXISTS "${site}/gyrogonio_lcm/__init__.py" OR NOT EXISTS "${site}/gyrogonio_lcm/knee_t.py")
    message(FATAL_ERROR "consumer test: the Python types are not in ${site}/gyrogonio_lcm")
  endif()
  if(EXISTS "${prefix}/share/java/gyrogonio_lcmtypes.jar")
    message(FATAL_ERROR "consumer test: a jar was installed although Java was disabled")
  endif()
endif()
file(READ "${prefix}/share/doc/gyrogonio/LICENSE" _licence)
if(NOT _licence MATCHES "MIT License")
  message(FATAL_ERROR "consumer test: the installed LICENSE is not the MIT licence")
endif()
# The version header says the project's version.
file(READ "${SOURCE_DIR}/CMakeLists.txt" _top)
string(REGEX MATCH "project[(]gyrogonio VERSION ([0-9]+[.][0-9]+[.][0-9]+)" _m "${_top}")
set(_project_version "${CMAKE_MATCH_1}")
file(READ "${prefix}/include/gyrogonio/version.hpp" _ver)
string(FIND "${_ver}" "GYROGONIO_VERSION_STRING \"${_project_version}\"" _at)
if(_project_version STREQUAL "" OR _at EQUAL -1)
  message(FATAL_ERROR "consumer test: version.hpp does not carry the project version '${_project_version}'")
endif()

# The README's example is the consumer's main program: extract it, so the README cannot go stale.
file(READ "${SOURCE_DIR}/README.md" readme)
string(REGEX MATCH "<!-- readme-example:begin -->[^`]*```cpp\n(.*)```[^`]*<!-- readme-example:end -->" _m "${readme}")
if(NOT CMAKE_MATCH_1)
  message(FATAL_ERROR "consumer test: README.md has no ```cpp block between the readme-example markers")
endif()
file(WRITE "${WORK_DIR}/readme_example.cpp" "${CMAKE_MATCH_1}")

step("configure consumer"
  "${CMAKE_COMMAND}" -S "${CONSUMER_DIR}" -B "${app_build}" -G "${GENERATOR}"
  "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}" "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}"
  "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
  "-DEXAMPLE_SOURCE=${WORK_DIR}/readme_example.cpp" -DWITH_LCM=${with_lcm}
  "-Dlcm_DIR=${LCM_SITE_PACKAGES}/lib/lcm/cmake")
step("build consumer" "${CMAKE_COMMAND}" --build "${app_build}")

step("run headers" "${app_build}/headers")
# pkg-config (scripts/install-deps installs it): the same example built by the compiler alone with the
# .pc's flags.
find_program(PKG_CONFIG pkg-config REQUIRED)
if(PKG_CONFIG)
  set(ENV{PKG_CONFIG_PATH} "${prefix}/share/pkgconfig")
  step("pkg-config --cflags gyrogonio" "${PKG_CONFIG}" --cflags gyrogonio)
  string(STRIP "${step_output}" _pc_flags)
  separate_arguments(_pc_flags UNIX_COMMAND "${_pc_flags}")
  step("build with pkg-config flags" "${CXX_COMPILER}" ${_pc_flags} -O1 "${WORK_DIR}/readme_example.cpp"
       -o "${WORK_DIR}/example_pc")
  step("run pkg-config build" "${WORK_DIR}/example_pc")
  if(NOT step_output MATCHES "knee_deg=60.00")
    message(FATAL_ERROR "consumer test: the pkg-config build printed\n${step_output}")
  endif()
endif()
step("run example" "${app_build}/example")
message(STATUS "example output:\n${step_output}")
# The README says what it prints: the still 60° knee, once initialised.
if(NOT step_output MATCHES "t_s=2.99 knee_deg=60.00 knee_vel_dps=0.00")
  message(FATAL_ERROR "consumer test: the README example did not print the 60.00° knee it promises:\n${step_output}")
endif()

if(with_lcm)
  # The C++ program on the installed LCM types: a knee estimate from the library, published as
  # gyrogonio_lcm::knee_t on memq:// and decoded back, and a 6-axis raw_imu_t encoded and decoded.
  step("run lcm consumer" "${app_build}/lcm_consumer")
  if(NOT step_output MATCHES "knee_t on memq: knee_deg=60.00" OR NOT step_output MATCHES "raw_imu_t round trip: az_g=0.98 gx_dps=-12.5")
    message(FATAL_ERROR "consumer test: the LCM consumer printed\n${step_output}")
  endif()
  # The Python types from the prefix alone (run from the work folder, PYTHONPATH = the prefix's
  # site-packages), with the pinned fingerprints.
  set(ENV{PYTHONPATH} "${site}")
  execute_process(COMMAND "${LCM_PYTHON}" -c "import gyrogonio_lcm, sys; from gyrogonio_lcm import knee_t; print(gyrogonio_lcm.__file__); k = knee_t(); k.knee_deg = 12.5; print(knee_t.decode(k.encode()).knee_deg)"
                  WORKING_DIRECTORY "${WORK_DIR}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(FIND "${out}" "${site}/gyrogonio_lcm/__init__.py" at)
  if(NOT rc EQUAL 0 OR at EQUAL -1 OR NOT out MATCHES "12.5")
    message(FATAL_ERROR "consumer test: import gyrogonio_lcm from ${site} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "consumer test: import gyrogonio_lcm: ok (${site})")
  step("installed Python fingerprints" "${LCM_PYTHON}" "${SOURCE_DIR}/tests/lcm/fingerprints.py"
       "${SOURCE_DIR}/tests/lcm/fingerprints.txt")
endif()
