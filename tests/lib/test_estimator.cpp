// SPDX-License-Identifier: MIT
// Behaviour of the segment and knee estimators (methods A–F and accelerometer-only) against
// analytic truth.
#include "support.hpp"

#include "gyrogonio/gyrogonio.hpp"

#include <catch2/catch_approx.hpp>
#include <catch2/catch_template_test_macros.hpp>
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

using namespace gyrogonio;
using gyrogonio::test::reading;
using gyrogonio::test::Sweep;

// Every class template compiles in full for both scalars.
template class gyrogonio::SegmentEstimator<float, AutoNuller, AutoResetter>;
template class gyrogonio::SegmentEstimator<double, AutoNuller, AutoResetter>;
template class gyrogonio::SegmentEstimator<float, PreviousDayNuller, NoResetter>;
template class gyrogonio::SegmentEstimator<double, StartOfTrialNuller, NoResetter>;
template class gyrogonio::KneeEstimator<float, AutoNuller, AutoResetter>;
template class gyrogonio::KneeEstimator<double, StartOfTrialNuller, AutoResetter>;
template class gyrogonio::AccelOnlySegmentEstimator<float>;
template class gyrogonio::AccelOnlySegmentEstimator<double>;
template class gyrogonio::AccelOnlyKneeEstimator<float>;
template class gyrogonio::AccelOnlyKneeEstimator<double>;
template class gyrogonio::AnyKneeEstimator<float>;
template class gyrogonio::AnyKneeEstimator<double>;
template class gyrogonio::detail::Ring<double>;

namespace {

constexpr double kRate = 100.0;

template <class S, class N, class R>
std::vector<SegmentOutput<S>> run_segment(SegmentEstimator<S, N, R>& e, double duration_s,
                                          const auto& tilt_at, const auto& rate_at, double offset_dps) {
  std::vector<SegmentOutput<S>> out;
  const int n = static_cast<int>(std::lround(duration_s * kRate));
  for (int k = 0; k < n; ++k) {
    const double t = k / kRate;
    out.push_back(e.update(t, reading<S>(tilt_at(t), rate_at(t), offset_dps)));
  }
  return out;
}

int count_flag(const auto& outs, std::uint32_t flag) {
  int c = 0;
  for (const auto& o : outs) c += (o.flags & flag) ? 1 : 0;
  return c;
}

}  // namespace

TEST_CASE("coefficients follow the paper at 100 Hz and scale with the rate", "[params]") {
  const SegmentParams p;
  const SegmentCoefficients c100(p, 100.0);
  CHECK(c100.init_samples == 50);
  CHECK(c100.null_samples == 45);
  CHECK(c100.reset_samples == 30);
  CHECK(c100.check_samples == 10);
  CHECK(c100.group_delay_samples == 16);  // the paper's gd, derived from the 4th-order 2.5 Hz design
  const SegmentCoefficients c1k(p, 1000.0);
  CHECK(c1k.init_samples == 500);
  CHECK(c1k.null_samples == 450);
  CHECK(c1k.group_delay_samples == 166);  // 0.1664 s at 1 kHz
}

TEST_CASE("bad parameters are rejected with their name and range", "[params]") {
  using Catch::Matchers::ContainsSubstring;
  KneeParams p;
  p.shank.still_sigma_deg = -1.0;
  CHECK_THROWS_WITH((MethodF<double>(p, kRate)), ContainsSubstring("shank.still_sigma_deg") && ContainsSubstring("0 <"));
  p = {};
  p.thigh.accel_filter_hz = 60.0;
  CHECK_THROWS_WITH((MethodE<double>(p, kRate)), ContainsSubstring("thigh.accel_filter_hz") && ContainsSubstring("50"));
  p = {};
  p.thigh.null_window_s = 0.004;  // under two samples at 100 Hz
  CHECK_THROWS_WITH((MethodC<double>(p, kRate)), ContainsSubstring("thigh.null_window_s"));
  CHECK_THROWS_WITH((MethodB<double>(KneeParams{}, 0.0)), ContainsSubstring("sample_rate_hz"));
  CHECK_THROWS_WITH((MethodB<double>(KneeParams{}, std::nan(""))), ContainsSubstring("sample_rate_hz"));
  p = {};
  p.velocity_lowpass_hz = 80.0;
  CHECK_THROWS_WITH((MethodB<double>(p, kRate)), ContainsSubstring("velocity_lowpass_hz"));
  CHECK_THROWS_WITH(parse_method("G"), ContainsSubstring("A, B, C, D, E, F, acc"));
  CHECK(parse_method("f") == Method::F);
  CHECK(parse_method("ACC") == Method::Acc);
}

TEMPLATE_TEST_CASE("a constant gyro offset at rest is nulled", "[segment]", float, double) {
  const double offset = 3.7;  // °/s, a typical uncalibrated piezo gyro null
  const double tilt0 = 25.0;
  auto still = [&](double) { return tilt0; };
  auto zero = [](double) { return 0.0; };
  SECTION("start of trial (B): the init-window mean") {
    SegmentEstimator<TestType, StartOfTrialNuller, NoResetter> e(SegmentParams{}, kRate);
    const auto out = run_segment(e, 60.0, still, zero, offset);
    CHECK(static_cast<double>(out.back().null_dps) == Catch::Approx(offset).margin(1e-5));
    CHECK(std::abs(static_cast<double>(out.back().tilt_deg) - tilt0) < 1e-3);
  }
  SECTION("auto (C): re-estimated while still") {
    SegmentEstimator<TestType, AutoNuller, NoResetter> e(SegmentParams{}, kRate);
    const auto out = run_segment(e, 10.0, still, zero, offset);
    CHECK(count_flag(out, kNullUpdated) > 50);  // every 0.1 s while still
    CHECK(static_cast<double>(out.back().null_dps) == Catch::Approx(offset).margin(1e-5));
  }
  SECTION("previous day (A): the stored null, which leaves a drift when it is wrong") {
    SegmentParams p;
    p.previous_null_dps = offset - 0.5;
    SegmentEstimator<TestType, PreviousDayNuller, NoResetter> e(p, kRate);
    const auto out = run_segment(e, 20.5, still, zero, offset);
    CHECK(static_cast<double>(out.back().null_dps) == Catch::Approx(offset - 0.5));
    // 0.5 °/s over the 20 s after initialisation
    CHECK(static_cast<double>(out.back().tilt_deg) - tilt0 == Catch::Approx(10.0).margin(0.05));
  }
}

TEMPLATE_TEST_CASE("the auto-nuller does not fire during a sweep", "[segment]", float, double) {
  // eq. (6) fires only on a window whose accelerometer-tilt SD is under σ = 0.1°: here the readings
  // are exact, so the SD of the analytic tilt over the window decides, and the null found is the true
  // offset plus the mean true rate in that window (the bias a slow onset of motion leaves).
  const Sweep sw;  // 95° in 2 s, 2 s still before and after
  const double offset = 1.0;
  SegmentEstimator<TestType, AutoNuller, NoResetter> e(SegmentParams{}, kRate);
  const auto out = run_segment(e, sw.duration(), [&](double t) { return sw.tilt(t); },
                               [&](double t) { return sw.rate(t); }, offset);
  int before = 0, after = 0, middle = 0;
  const std::size_t check0 = 50;
  for (std::size_t k = check0; k < out.size(); ++k) {
    if ((k - check0) % 10 != 0) {
      CHECK((out[k].flags & kNullUpdated) == 0);  // only at check samples
      continue;
    }
    double mean = 0.0, mean_rate = 0.0, ss = 0.0;
    for (std::size_t j = k - 44; j <= k; ++j) {
      mean += sw.tilt(static_cast<double>(j) / kRate) / 45.0;
      mean_rate += sw.rate(static_cast<double>(j) / kRate) / 45.0;
    }
    for (std::size_t j = k - 44; j <= k; ++j) ss += std::pow(sw.tilt(static_cast<double>(j) / kRate) - mean, 2);
    const double sd = std::sqrt(ss / 45.0);
    CAPTURE(k, sd);
    if (sd > 0.1 * 1.01) CHECK((out[k].flags & kNullUpdated) == 0);
    if (sd < 0.1 * 0.99) CHECK((out[k].flags & kNullUpdated) != 0);
    if (!(out[k].flags & kNullUpdated)) continue;
    CHECK(static_cast<double>(out[k].null_dps) == Catch::Approx(offset + mean_rate).margin(2e-4));
    const double t = static_cast<double>(k) / kRate;
    before += t < sw.still_s ? 1 : 0;
    middle += (t > sw.still_s + 0.3 && t < sw.still_s + sw.sweep_s) ? 1 : 0;
    after += t > sw.still_s + sw.sweep_s + 0.45 ? 1 : 0;
  }
  CHECK(middle == 0);
  CHECK(before > 5);
  CHECK(after > 5);
  CHECK(static_cast<double>(out.back().null_dps) == Catch::Approx(offset).margin(1e-5));
}

TEMPLATE_TEST_CASE("a reset fires only above lambda and not again on stale history", "[segment]", float, double) {
  // At rest at 10°; one gyro spike at t = 3 s puts a step error of `step` degrees into the integral.
  const double tilt0 = 10.0;
  auto run = [&](double step, ResetRule rule) {
    SegmentParams p;
    p.reset_rule = rule;
    SegmentEstimator<TestType, StartOfTrialNuller, AutoResetter> e(p, kRate);
    std::vector<SegmentOutput<TestType>> out;
    for (int k = 0; k < 1000; ++k) {
      const double spike = k == 300 ? step * kRate : 0.0;
      out.push_back(e.update(k / kRate, reading<TestType>(tilt0, 0.0, spike)));
    }
    return out;
  };
  SECTION("below lambda: never") {
    const auto out = run(0.8, ResetRule::kCumulative);
    CHECK(count_flag(out, kResetApplied) == 0);
    CHECK(static_cast<double>(out.back().tilt_deg) == Catch::Approx(tilt0 + 0.8).margin(1e-3));
  }
  SECTION("above lambda, cumulative: corrections add up to the step, then stop") {
    const double step = 5.0;
    const auto out = run(step, ResetRule::kCumulative);
    double total = 0.0;
    int last_reset = -1;
    for (std::size_t k = 0; k < out.size(); ++k) {
      if (out[k].flags & kResetApplied) {
        total += static_cast<double>(out[k].reset_deg);
        last_reset = static_cast<int>(k);
        CHECK(k > 300);
      }
    }
    CHECK(count_flag(out, kResetApplied) >= 1);
    CHECK(last_reset < 300 + 100);  // all within a second of the step: no ringing on stale history
    const double residual = static_cast<double>(out.back().tilt_deg) - tilt0;
    CHECK(std::abs(residual) <= 1.0 + 1e-6);  // left within λ
    CHECK(total == Catch::Approx(step - residual).margin(1e-4));
  }
  SECTION("above lambda, literal eq. (9): it subtracts again on stale history and overshoots") {
    const auto out = run(5.0, ResetRule::kLiteral);
    const double residual = static_cast<double>(out.back().tilt_deg) - tilt0;
    CHECK(std::abs(residual) > 1.0);  // the documented instability
  }
}

TEMPLATE_TEST_CASE("integration with irregular timestamps follows the analytic tilt", "[segment]", float, double) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> jitter(0.005, 0.015);  // dt between 5 and 15 ms
  constexpr double w = 2 * std::numbers::pi * 0.5;
  auto tilt = [&](double t) { return t < 1.0 ? 20.0 : 20.0 + 30.0 * std::sin(w * (t - 1.0)); };
  auto rate = [&](double t) { return t < 1.0 ? 0.0 : 30.0 * w * std::cos(w * (t - 1.0)); };
  SegmentEstimator<TestType, StartOfTrialNuller, NoResetter> e(SegmentParams{}, kRate);
  double t = 0.0, t_prev = 0.0, discrete = 0.0, worst_analytic = 0.0, worst_discrete = 0.0;
  bool started = false;
  while (t < 20.0) {
    const auto s = reading<TestType>(tilt(t), rate(t));
    const auto o = e.update(t, s);
    REQUIRE((o.flags & kTimeGap) == 0);
    if (!(o.flags & kInitialising)) {
      // eq. (4) with this sample's own dt, summed here independently of the estimator
      discrete = started ? discrete + static_cast<double>(s.gz_dps) * (t - t_prev) : discrete;
      started = true;
      worst_discrete = std::max(worst_discrete, std::abs(static_cast<double>(o.tilt_deg) - discrete));
      worst_analytic = std::max(worst_analytic, std::abs(static_cast<double>(o.tilt_deg) - tilt(t)));
    } else {
      discrete = static_cast<double>(o.tilt_deg);
    }
    t_prev = t;
    t += jitter(rng);
  }
  CHECK(t_prev > 19.9);
  CHECK(worst_discrete < (sizeof(TestType) == 4 ? 1e-3 : 1e-9));
  // the right-endpoint rule lags by at most dt/2 · |θ'| = 0.0075 s · 94 °/s = 0.71°; a nominal dt
  // instead of the real one would be off by degrees within a cycle
  CHECK(worst_analytic < 0.75);
}

TEMPLATE_TEST_CASE("knee = shank - thigh, velocity = shank rate - thigh rate", "[knee]", float, double) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.02);
  for (Method m : kAllMethods) {
    CAPTURE(method_name(m));
    AnyKneeEstimator<TestType> e(m, KneeParams{}, kRate, AccelOnlyParams{5.0});
    for (int k = 0; k < 500; ++k) {
      const double t = k / kRate;
      const double th = 10 + 20 * std::sin(t), sh = 50 + 40 * std::sin(1.3 * t);
      auto a = reading<TestType>(th, 20 * std::cos(t) + noise(rng));
      auto b = reading<TestType>(sh, 52 * std::cos(1.3 * t) + noise(rng));
      const auto o = e.update(t, a, b);
      REQUIRE(static_cast<double>(o.knee_deg) ==
              Catch::Approx(wrap_deg(static_cast<double>(o.shank.tilt_deg) - static_cast<double>(o.thigh.tilt_deg)))
                  .margin(1e-4));
      REQUIRE(static_cast<double>(o.knee_vel_dps) ==
              Catch::Approx(static_cast<double>(o.shank.rate_dps) - static_cast<double>(o.thigh.rate_dps)).margin(1e-3));
      REQUIRE(o.flags == (o.thigh.flags | (o.shank.flags << kShankShift)));
    }
  }
}

TEMPLATE_TEST_CASE("the knee is invariant to a common tilt offset of both clusters", "[knee]", float, double) {
  const double delta = 37.0;
  for (Method m : kAllMethods) {
    CAPTURE(method_name(m));
    AnyKneeEstimator<TestType> e0(m, KneeParams{}, kRate, AccelOnlyParams{2.5});
    AnyKneeEstimator<TestType> e1(m, KneeParams{}, kRate, AccelOnlyParams{2.5});
    const Sweep sw{0.0, 80.0, 2.0, 1.5};
    double worst = 0.0;
    for (int k = 0; k < static_cast<int>(sw.duration() * kRate); ++k) {
      const double t = k / kRate;
      const double th = 0.3 * sw.tilt(t), sh = sw.tilt(t);
      const auto o0 = e0.update(t, reading<TestType>(th, 0.3 * sw.rate(t), 0.4), reading<TestType>(sh, sw.rate(t), -0.3));
      const auto o1 = e1.update(t, reading<TestType>(th + delta, 0.3 * sw.rate(t), 0.4),
                                reading<TestType>(sh + delta, sw.rate(t), -0.3));
      worst = std::max(worst, std::abs(static_cast<double>(o0.knee_deg) - static_cast<double>(o1.knee_deg)));
    }
    CHECK(worst < (sizeof(TestType) == 4 ? 2e-3 : 1e-6));
  }
}

TEMPLATE_TEST_CASE("accelerometer-only tilt is atan2(-ay, ax), filtered with unit DC gain", "[accel]", float, double) {
  AccelOnlyKneeEstimator<TestType> raw(AccelOnlyParams{0.0}, kRate);
  AccelOnlyKneeEstimator<TestType> lp(AccelOnlyParams{1.0}, kRate);
  for (int k = 0; k < 1000; ++k) {
    const double t = k / kRate;
    const double th = 30.0 * std::sin(0.5 * t);
    const auto o = raw.update(t, reading<TestType>(th, 0.0), reading<TestType>(2 * th, 0.0));
    REQUIRE(static_cast<double>(o.thigh.tilt_deg) == Catch::Approx(th).margin(1e-4));
    REQUIRE(static_cast<double>(o.knee_deg) == Catch::Approx(th).margin(1e-4));
    const auto l = lp.update(t, reading<TestType>(-60.0, 0.0), reading<TestType>(40.0, 0.0));
    REQUIRE(static_cast<double>(l.knee_deg) == Catch::Approx(100.0).margin(1e-3));  // steady from sample 0
  }
}

TEMPLATE_TEST_CASE("time and input faults are flagged and handled by the documented rule", "[segment]", float, double) {
  SegmentEstimator<TestType, AutoNuller, AutoResetter> e(SegmentParams{}, kRate);
  for (int k = 0; k < 100; ++k) e.update(k / kRate, reading<TestType>(15.0, 0.0, 1.0));
  SECTION("time that repeats or goes back: dropped, state unchanged") {
    const double before = e.tilt_deg();
    auto o = e.update(0.99, reading<TestType>(15.0, 500.0, 1.0));
    CHECK((o.flags & kTimeNonIncreasing) != 0);
    o = e.update(0.5, reading<TestType>(15.0, 500.0, 1.0));
    CHECK((o.flags & kTimeNonIncreasing) != 0);
    o = e.update(std::nan(""), reading<TestType>(15.0, 500.0, 1.0));
    CHECK((o.flags & kTimeNonIncreasing) != 0);
    CHECK(e.tilt_deg() == before);
    o = e.update(1.0, reading<TestType>(15.0, 0.0, 1.0));
    CHECK((o.flags & kTimeNonIncreasing) == 0);
  }
  SECTION("a gap: flagged, integrated over one nominal period") {
    const double before = e.tilt_deg();
    const auto o = e.update(5.0, reading<TestType>(15.0, 10.0, 1.0));  // 4 s later, 10 °/s nulled
    CHECK((o.flags & kTimeGap) != 0);
    CHECK(e.tilt_deg() - before == Catch::Approx(10.0 / kRate).margin(1e-4));
  }
  SECTION("non-finite sensor values: flagged, tilt held, outputs finite, recovery") {
    const double before = e.tilt_deg();
    for (int k = 0; k < 50; ++k) {
      ClusterSample<TestType> s = reading<TestType>(15.0, 0.0, 1.0);
      if (k % 2) s.gz_dps = std::numeric_limits<TestType>::quiet_NaN();
      else s.ax_g = std::numeric_limits<TestType>::infinity();
      const auto o = e.update(1.0 + k / kRate, s);
      CHECK((o.flags & kInputNonFinite) != 0);
      CHECK(std::isfinite(static_cast<double>(o.tilt_deg)));
      CHECK(std::isfinite(static_cast<double>(o.rate_dps)));
      CHECK(std::isfinite(static_cast<double>(o.null_dps)));
    }
    CHECK(e.tilt_deg() == Catch::Approx(before).margin(0.05));
    int nulls = 0;
    for (int k = 50; k < 200; ++k) nulls += (e.update(1.0 + k / kRate, reading<TestType>(15.0, 0.0, 1.0)).flags & kNullUpdated) ? 1 : 0;
    CHECK(nulls > 5);
  }
  SECTION("saturation is flagged against the stated ranges") {
    SegmentParams p;
    p.gyro_range_dps = 100.0;
    p.accel_range_g = 2.0;
    SegmentEstimator<TestType, AutoNuller, AutoResetter> s(p, kRate);
    CHECK((s.update(0.0, {TestType(1), TestType(0), TestType(100)}).flags & kGyroSaturated) != 0);
    CHECK((s.update(0.01, {TestType(2), TestType(0), TestType(0)}).flags & kAccelSaturated) != 0);
    CHECK((s.update(0.02, {TestType(1), TestType(0), TestType(99)}).flags & (kGyroSaturated | kAccelSaturated)) == 0);
  }
}

TEST_CASE("unwrapping: a segment turning through ±180° stays continuous", "[segment]") {
  SegmentEstimator<double, StartOfTrialNuller, AutoResetter> e(SegmentParams{}, kRate);
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double t = k / kRate;
    const double th = t < 1 ? 170.0 : 170.0 + 20.0 * (t - 1);  // through 180° at 20 °/s
    const auto o = e.update(t, reading<double>(th, t <= 1 ? 0.0 : 20.0));
    worst = std::max(worst, std::abs(wrap_deg(o.tilt_deg - th)));
    CHECK((o.flags & kResetApplied) == 0);
  }
  CHECK(worst < 1e-6);
}

TEST_CASE("float: the knee is the wrap of the float tilts it outputs, with every method fully inlined", "[float]") {
  // The float build rounds each segment's tilt to float and combines the rounded tilts. Inlined whole,
  // GCC 12.2's SLP vectorizer can drop a double -> float -> double round trip of a pair of values
  // (docs/speed.md, "The redesign's cost"); this holds the library's own float path to its rounding.
  const std::size_t n = 20000;
  std::vector<double> t(n);
  std::vector<ClusterSample<float>> th(n), sh(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double s = static_cast<double>(k) / 100.0;
    const double a = 0.5 * std::sin(1.1 * s), b = a + 0.6 * std::sin(2.3 * s);
    t[k] = s;
    th[k] = {static_cast<float>(std::cos(a)), static_cast<float>(-std::sin(a)),
             static_cast<float>(0.4 + 30 * std::cos(1.1 * s))};
    sh[k] = {static_cast<float>(std::cos(b)), static_cast<float>(-std::sin(b)),
             static_cast<float>(-0.2 + 80 * std::cos(2.3 * s))};
  }
  for (const Method m : kEveryMethod) {
    CAPTURE(method_name(m));
    AnyKneeEstimator<float> e(m, KneeParams{}, 100.0);
    std::size_t differ = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const auto o = e.update(t[k], th[k], sh[k]);
      const double d = static_cast<double>(o.shank.tilt_deg) - static_cast<double>(o.thigh.tilt_deg);
      const auto want = static_cast<float>(wrap_deg(d));
      differ += want == o.knee_deg ? 0 : 1;
    }
    CHECK(differ == 0);
  }
}
