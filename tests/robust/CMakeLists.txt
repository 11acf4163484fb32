# The robust method (include/gyrogonio/robust.hpp): one Catch2 binary.
gyrogonio_add_test(test_robust test_robust.cpp test_robust_alloc.cpp test_robust_real.cpp)
