// SPDX-License-Identifier: MIT
// Regression tests of reliability findings (docs/reliability.md, "Findings"). Each was written
// as a failing reproducer first and states the correct behaviour; all are fixed and run in ctest.
#include "support.hpp"

#include <gyrogonio/eval.hpp>

#include <catch2/catch_test_macros.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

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

TEST_CASE("regression: an absurd finite thigh gyro value makes the robust shank tilt NaN", "[regression][robust]") {
  // robust.hpp (finding 10): the chain compensation differentiated any finite gyro value, while
  // the segments hold values beyond kMaxPlausibleRateDps; 1e300 °/s squared overflowed to inf and
  // the shank's compensated specific force, then its tilt, became NaN for good.
  for (auto& m : methods_under_test<double>(KneeParams{}, 100.0, "robust")) {
    KneeOutput<double> o{};
    bool all_ok = true;
    std::uint32_t flags = 0;
    for (int i = 0; i < 300; ++i) {
      ClusterSample<double> th = reading<double>(10.0, 0.0);
      if (i == 100) th.gz_dps = 1e300;
      o = m.update(i * 0.01, th, reading<double>(40.0, 0.0));
      all_ok = all_ok && all_finite(o);
      if (i == 100) flags = o.thigh.flags;
    }
    CHECK(all_ok);
    CHECK((flags & kInputNonFinite));
    CHECK(std::abs(o.shank.tilt_deg - 40.0) < 1.0);
    CHECK(std::abs(o.thigh.tilt_deg - 10.0) < 1.0);
  }
}

namespace {

/// Thigh at rest at 10°, shank at 40°, time stamps 10 ms apart, except one step of `tiny_s`
/// (positive: the sample is accepted) where the tilt jumps by 5° and the gyro reads 20 °/s.
template <class S>
std::vector<KneeOutput<S>> tiny_step_run(const std::string& methods, double tiny_s, bool* all_ok) {
  std::vector<KneeOutput<S>> last;
  *all_ok = true;
  for (auto& m : methods_under_test<S>(KneeParams{}, 100.0, methods)) {
    KneeOutput<S> o{};
    for (int i = 0; i < 400; ++i) {
      const bool odd = i == 200;  // at t = 0, tiny_s after the previous sample
      const double t = i == 199 ? -tiny_s : (i - 200) * 0.01;
      ClusterSample<S> th = reading<S>(odd ? 15.0 : 10.0, odd ? 20.0 : 0.0);
      o = m.update(t, th, reading<S>(40.0, 0.0));
      *all_ok = *all_ok && all_finite(o);
    }
    last.push_back(o);
  }
  return last;
}

}  // namespace

TEST_CASE("regression: a positive time step of denormal size overflows the difference quotients",
          "[regression][robust][acc]") {
  // accel_only.hpp and robust.hpp (finding 11): method acc's rate and the robust compensation's
  // angular acceleration divided by the step itself: 20 °/s over 5e-324 s is inf, so acc's
  // velocity became inf for a sample and the robust tilts NaN for good.
  bool ok = false;
  const auto d = tiny_step_run<double>("acc,robust", 5e-324, &ok);
  CHECK(ok);
  REQUIRE(d.size() == 2);
  CHECK(std::abs(d[1].thigh.tilt_deg - 10.0) < 1.0);
  CHECK(std::abs(d[1].shank.tilt_deg - 40.0) < 1.0);
  // In float, 5° over 1e-40 s is beyond FLT_MAX.
  (void)tiny_step_run<float>("acc,robust", 1e-40, &ok);
  CHECK(ok);
}

TEST_CASE("regression: difference_velocity over a step of denormal size is inf, not skipped", "[regression][eval]") {
  // eval.hpp (finding 11): a loaded trial's t_s is strictly increasing but may step by 5e-324;
  // (10 - 0) / 5e-324 is inf and made the velocity RMS inf instead of skipping the sample.
  const std::vector<double> t{0.0, 5e-324, 0.01}, a{0.0, 10.0, 10.5};
  const auto v = difference_velocity(t, a);
  CHECK(std::isnan(v[0]));
  CHECK(std::isnan(v[1]));
  CHECK(std::abs(v[2] - 50.0) < 1e-9);
}

TEST_CASE("regression: the robust clip bridge extrapolates a slope over a denormal time spread to inf",
          "[regression][robust]") {
  // detail/robust_rest.hpp ClipBridge (finding 12): the entry slope of a clip is a least-squares
  // fit over the last 4 clean samples; 90 °/s over 3e-160 s is a slope of 3e161 °/s², and the
  // extrapolated rate while clipped (3e152 °/s) is inf as a float output.
  KneeParams p;
  p.thigh.gyro_range_dps = p.shank.gyro_range_dps = 300.0;
  for (auto& m : methods_under_test<float>(p, 100.0, "robust")) {
    bool all_ok = true;
    double max_rate = 0.0;
    KneeOutput<float> o{};
    for (int i = 0; i < 300; ++i) {
      double t = 0.0, g = 0.0;
      if (i < 100) {
        t = -1.0 + i * 0.01;  // initialisation at rest
      } else if (i < 104) {
        t = -(104 - i) * 1e-160;  // four clean samples, rising, a denormal-scale time apart
        g = (i - 100) * 30.0;
      } else {
        t = (i - 103) * 0.01;
        g = i < 106 ? 300.0 : 0.0;  // two samples at full scale
      }
      ClusterSample<float> th = reading<float>(10.0, 0.0);
      th.gz_dps = static_cast<float>(g);
      o = m.update(t, th, reading<float>(40.0, 0.0));
      all_ok = all_ok && all_finite(o);
      max_rate = std::max(max_rate, std::abs(static_cast<double>(o.thigh.rate_dps)));
    }
    CHECK(all_ok);
    CHECK(max_rate <= kMaxPlausibleRateDps);
    CHECK(std::abs(o.shank.tilt_deg - 40.0f) < 5.0f);
  }
}
