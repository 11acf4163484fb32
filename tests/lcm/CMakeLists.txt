# LCM bridge tests. Unit tests use memq:// or file:// only; the real-bus test runs udpm inside a
# private network namespace (unshare -n) and is SKIPPED where one cannot be made.
if(NOT GYROGONIO_LCM_FOUND OR NOT TARGET gyrogonio_bridge)
  return()
endif()

gyrogonio_add_test(test_bridge_core test_bridge_core.cpp)
target_link_libraries(test_bridge_core PRIVATE gyrogonio_bridge)

gyrogonio_add_test(test_bridge_memq test_bridge_memq.cpp alloc_counter.cpp)
target_link_libraries(test_bridge_memq PRIVATE gyrogonio_bridge)
