# ctest driver: configure gyrogonio's own source tree as a plain library (no tests,
# tools or LCM), `cmake --install` it into a fresh prefix, then configure, build and
# run a consumer project that only knows find_package(gyrogonio CONFIG REQUIRED).
# Starting from the source tree rather than the developer's build keeps the test
# independent of which optional parts that build has enabled.
#
# Inputs (-D): SOURCE_DIR, WORK_DIR, CONSUMER_DIR, GENERATOR, CXX_COMPILER, BUILD_TYPE.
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

step("configure gyrogonio"
  "${CMAKE_COMMAND}" -S "${SOURCE_DIR}" -B "${lib_build}" -G "${GENERATOR}"
  "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}" "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}"
  -DGYROGONIO_BUILD_TESTS=OFF -DGYROGONIO_BUILD_TOOLS=OFF -DGYROGONIO_BUILD_LCM=OFF
  -DGYROGONIO_BUILD_BENCH=OFF -DGYROGONIO_INSTALL=ON)
step("cmake --install" "${CMAKE_COMMAND}" --install "${lib_build}" --prefix "${prefix}")

foreach(f include/gyrogonio/gyrogonio.hpp include/gyrogonio/butterworth.hpp include/gyrogonio/eval.hpp
          include/gyrogonio/version.hpp include/gyrogonio/robust/fit.hpp share/pkgconfig/gyrogonio.pc
          share/doc/gyrogonio/LICENSE share/doc/gyrogonio/README.md share/doc/gyrogonio/conventions.md
          share/doc/gyrogonio/architecture.md share/doc/gyrogonio/cli.md)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "consumer test: ${f} was not installed under ${prefix}")
  endif()
endforeach()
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
  "-DEXAMPLE_SOURCE=${WORK_DIR}/readme_example.cpp")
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
