# Reliability: estimator invariants under hostile input, long runs, the bad-input corpus and the
# bridge's fault handling. The long runs are compute only (8.64 M + 3.6 M samples per method).
gyrogonio_add_test(test_reliability_invariants test_invariants.cpp)
gyrogonio_add_test(test_reliability_longrun test_longrun.cpp)
