# SPDX-License-Identifier: MIT
# LCM bridge tests. Unit tests use memq:// or file:// only; the real-bus test runs udpm inside a
# private network namespace (unshare -n) and is SKIPPED where one cannot be made.
if(NOT GYROGONIO_LCM_FOUND OR NOT TARGET gyrogonio_bridge)
  return()
endif()

gyrogonio_add_test(test_bridge_core test_bridge_core.cpp)
target_link_libraries(test_bridge_core PRIVATE gyrogonio_bridge)

gyrogonio_add_test(test_bridge_memq test_bridge_memq.cpp alloc_counter.cpp)
target_link_libraries(test_bridge_memq PRIVATE gyrogonio_bridge)
target_compile_options(test_bridge_memq PRIVATE ${GYROGONIO_LCM_COMPILE_OPTIONS})
target_compile_definitions(test_bridge_memq PRIVATE GYROGONIO_FINGERPRINTS="${CMAKE_CURRENT_SOURCE_DIR}/fingerprints.txt")

# The generated Python types keep the pinned wire fingerprints (the C++ ones: test_bridge_memq).
add_test(NAME lcm_fingerprints_python
         COMMAND ${GYROGONIO_LCM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/fingerprints.py ${CMAKE_CURRENT_SOURCE_DIR}/fingerprints.txt)
set_tests_properties(lcm_fingerprints_python PROPERTIES ENVIRONMENT "PYTHONPATH=${GYROGONIO_LCM_GEN_DIR}" TIMEOUT 30)

# The lcm-spy type jar (built when a JDK is found) holds every type.
if(GYROGONIO_LCM_JAR)
  add_test(NAME lcm_spy_jar
           COMMAND ${CMAKE_COMMAND} -DJAR_TOOL=${Java_JAR_EXECUTABLE} -DJAR=${GYROGONIO_LCM_JAR}
                   -DTYPES_DIR=${PROJECT_SOURCE_DIR}/lcmtypes -P ${CMAKE_CURRENT_SOURCE_DIR}/check_jar.cmake)
endif()

# End-to-end tests through the real binary. They need `gyrogonio estimate` (tools/cli) and a
# shipped trial (data/).
set(_lcm_trial ${PROJECT_SOURCE_DIR}/data/walking.csv)
if(TARGET gyrogonio AND EXISTS ${_lcm_trial})
  # file:// round trip: replay -> log -> bridge -> log == estimate, for both raw layouts.
  foreach(_m F B)
    foreach(_layout clusters pair)
      add_test(NAME lcm_roundtrip_file_${_m}_${_layout}
               COMMAND ${GYROGONIO_LCM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/roundtrip.py
                       --gyrogonio $<TARGET_FILE:gyrogonio> --trial ${_lcm_trial}
                       --workdir ${CMAKE_CURRENT_BINARY_DIR}/roundtrip --method ${_m} --layout ${_layout})
      set_tests_properties(lcm_roundtrip_file_${_m}_${_layout} PROPERTIES
                           ENVIRONMENT "PYTHONPATH=${GYROGONIO_LCM_GEN_DIR};LCM_DEFAULT_URL=memq://" TIMEOUT 60)
    endforeach()
  endforeach()
  # 6-axis: a simulated 6-axis knee (boards at a random mounting) through replay (raw_imu_t on RAW6_*) ->
  # bridge (--imu auto hears RAW6) -> KNEE == estimate on the CSV, and estimate raw.lcmlog == estimate CSV.
  set(_six_trial ${CMAKE_CURRENT_BINARY_DIR}/six_axis_walking.csv)
  add_test(NAME lcm_six_axis_trial
           COMMAND $<TARGET_FILE:gyrogonio> simulate --imu 6axis --scenario walking --seed 7 --duration-s 20
                   --mounting random -o ${_six_trial})
  set_tests_properties(lcm_six_axis_trial PROPERTIES FIXTURES_SETUP lcm_six TIMEOUT 60)
  foreach(_case robust_clusters robust_pair F_clusters)
    string(REPLACE "_" ";" _parts ${_case})
    list(GET _parts 0 _m)
    list(GET _parts 1 _layout)
    # robust: the hinge axes identified online (the bridge can do nothing else without stated axes);
    # F: the paper's method on the projections onto the stated (true) hinge planes.
    set(_how --extra=--hinge-online)
    if(_m STREQUAL "F")
      set(_how --stated-axes)
    endif()
    add_test(NAME lcm_roundtrip_six_axis_${_case}
             COMMAND ${GYROGONIO_LCM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/roundtrip.py
                     --gyrogonio $<TARGET_FILE:gyrogonio> --trial ${_six_trial}
                     --workdir ${CMAKE_CURRENT_BINARY_DIR}/roundtrip6 --method ${_m} --layout ${_layout} ${_how})
    set_tests_properties(lcm_roundtrip_six_axis_${_case} PROPERTIES FIXTURES_REQUIRED lcm_six
                         ENVIRONMENT "PYTHONPATH=${GYROGONIO_LCM_GEN_DIR};LCM_DEFAULT_URL=memq://" TIMEOUT 120)
  endforeach()
  # Offline equals live: a session logged off memq:// (restart, malformed messages) through
  # `gyrogonio estimate session.lcmlog` gives the live bridge's KNEE messages.
  gyrogonio_add_test(test_offline_live test_offline_live.cpp)
  target_link_libraries(test_offline_live PRIVATE gyrogonio_bridge)
  target_compile_options(test_offline_live PRIVATE ${GYROGONIO_LCM_COMPILE_OPTIONS})
  target_compile_definitions(test_offline_live PRIVATE GYROGONIO_EXE="$<TARGET_FILE:gyrogonio>")
  add_dependencies(test_offline_live gyrogonio)
  # The bridge's diagnostics on file:// logs: rate warning, --sample-rate-hz 0, per-period counters,
  # re-synchronisation, a wrong --prefix (exit 3), --help's methods, estimate's input options.
  add_test(NAME lcm_bridge_diagnostics
           COMMAND ${GYROGONIO_LCM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/diagnostics.py $<TARGET_FILE:gyrogonio>
                   ${CMAKE_CURRENT_BINARY_DIR}/diagnostics)
  set_tests_properties(lcm_bridge_diagnostics PROPERTIES ENVIRONMENT "PYTHONPATH=${GYROGONIO_LCM_GEN_DIR}" TIMEOUT 120)
  # Real bus (udpm) inside a private network namespace; SKIPPED (77) where none can be made.
  add_test(NAME lcm_udpm_netns
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/udpm_netns.sh $<TARGET_FILE:gyrogonio> ${GYROGONIO_LCM_PYTHON}
                   ${GYROGONIO_LCM_GEN_DIR} ${GYROGONIO_LCM_BIN_DIR} ${_lcm_trial}
                   ${CMAKE_CURRENT_BINARY_DIR}/udpm 4)
  set_tests_properties(lcm_udpm_netns PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 RUN_SERIAL TRUE)
endif()

# The installed binary (cmake --install of this build into a scratch prefix) runs without
# LD_LIBRARY_PATH: it finds the wheel's liblcm through its install RPATH, and the bridge works.
if(TARGET gyrogonio AND GYROGONIO_INSTALL)
  add_test(NAME lcm_installed_binary_runs
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/installed_binary.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/installed ${PROJECT_SOURCE_DIR}/data/walking.csv)
  set_tests_properties(lcm_installed_binary_runs PROPERTIES TIMEOUT 120)
endif()

# The shipped service example's configuration is accepted by the bridge as it is (every key a real
# option, every value in range): examples/systemd/bridge.ini on memq:// for 0.2 s.
if(TARGET gyrogonio)
  add_test(NAME lcm_example_service_config
           COMMAND $<TARGET_FILE:gyrogonio> bridge --config ${PROJECT_SOURCE_DIR}/examples/systemd/bridge.ini
                   --lcm-url memq:// --duration-s 0.2 --quiet)
  set_tests_properties(lcm_example_service_config PROPERTIES TIMEOUT 30)
endif()
