// Regression tests of reliability findings (docs/reliability.md, "Findings"). Each was written
// as a failing reproducer first and states the correct behaviour; all are fixed and run in ctest.
#include "support.hpp"

#include <catch2/catch_test_macros.hpp>

#include <limits>

using namespace gyrogonio;
using namespace gyrogonio::rel;

TEST_CASE("regression: a finite but absurd gyro value poisons methods C and F with a non-finite null",
          "[regression][segment]") {
  // segment.hpp / nuller.hpp: |gz| = 1e308 is finite, so it is integrated and averaged; the
  // auto-null window's sum overflows to inf and null_dps (an output) becomes inf, unflagged.
  for (auto& m : methods_under_test<double>(KneeParams{}, 100.0, "C,F")) {
    CAPTURE(m.name);
    bool all_ok = true;
    for (int i = 0; i < 200; ++i) {
      ClusterSample<double> th = reading<double>(10.0, 0.0);
      if (i >= 60 && i < 63) th.gz_dps = 1e308;
      const auto o = m.update(i * 0.01, th, reading<double>(40.0, 0.0));
      all_ok = all_ok && all_finite(o);
    }
    CHECK(all_ok);
  }
}

TEST_CASE("regression: one absurd finite gyro sample corrupts the tilt for good, unflagged", "[regression][segment]") {
  // A bit flip in a float's exponent (1e300 °/s) is integrated: the tilt jumps by ~1e298° and
  // methods A–E never recover; nothing in the flags says so.
  for (auto& m : methods_under_test<double>(KneeParams{}, 100.0, "A,B,C")) {
    CAPTURE(m.name);
    KneeOutput<double> o{};
    std::uint32_t flags = 0;
    for (int i = 0; i < 300; ++i) {
      ClusterSample<double> th = reading<double>(10.0, 0.0);
      if (i == 100) th.gz_dps = 1e300;
      o = m.update(i * 0.01, th, reading<double>(40.0, 0.0));
      if (i == 100) flags = o.thigh.flags;
    }
    CHECK((std::abs(o.thigh.tilt_deg - 10.0) < 5.0 || (flags & (kInputNonFinite | kGyroSaturated)) != 0));
  }
}

TEST_CASE("regression: method acc accepts time going backwards before its first valid sample", "[regression][acc]") {
  // accel_only.hpp: the time check is `have_ && !(t > t_prev)`, and a non-finite accelerometer
  // sample sets t_prev without setting have_; so t = 5 (NaN) then t = 3 (valid) is accepted.
  AnyKneeEstimator<double> e(Method::Acc, KneeParams{}, 100.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  (void)e.update(5.0, {nan, nan, 0.0}, {nan, nan, 0.0});
  const auto o = e.update(3.0, reading<double>(10, 0), reading<double>(40, 0));
  CHECK((o.thigh.flags & kTimeNonIncreasing));
}

TEST_CASE("regression: method acc never flags a saturated accelerometer", "[regression][acc]") {
  // AccelOnlyParams has no full scale and AnyKneeEstimator(Method::Acc, KneeParams) ignores the
  // KneeParams' accel_range_g: a clipped accelerometer is used as if it were true.
  KneeParams p;
  p.thigh.accel_range_g = p.shank.accel_range_g = 2.0;
  AnyKneeEstimator<double> e(Method::Acc, p, 100.0);
  KneeOutput<double> o{};
  for (int i = 0; i < 10; ++i) o = e.update(i * 0.01, {2.5, 0.0, 0.0}, reading<double>(40, 0));
  CHECK((o.thigh.flags & kAccelSaturated));
}
