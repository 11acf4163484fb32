// SPDX-License-Identifier: MIT
// Every estimator's State: a run split anywhere and continued from get_state() on a fresh estimator
// equals the whole run bit for bit (every method, float and double, across NaN, gaps, dropped times
// and clipping); set_state() refuses another method's or another window's state; reset() returns to
// construction. And the start rules of issue 13 for methods A–F: kInitInMotion when the
// initialisation window was not still, never when it was, and a null set before the window ends kept.
#include "support.hpp"

#include <gyrogonio/methods.hpp>

#include <catch2/catch_template_test_macros.hpp>
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <tuple>
#include <vector>

using namespace gyrogonio;

namespace {

struct Row {
  double t;
  ClusterSample<double> th, sh;
};

/// A knee moving for 12 s at 100 Hz with the faults the estimators handle: NaN and implausible
/// values, a time going back, a gap, clipped gyro samples, rest periods.
std::vector<Row> faulty_trial() {
  std::vector<Row> r;
  double t = 0.0;
  for (int k = 0; k < 1200; ++k) {
    t += 0.01;
    if (k == 400) t += 0.6;     // gap
    double tt = t;
    if (k == 500) tt = t - 0.5;  // time going back: dropped
    const double moving = (k > 150 && k < 700) || k > 900 ? 1.0 : 0.0;
    const double th = 10.0 + moving * 25.0 * std::sin(2.1 * t), sh = th + 30.0 + moving * 20.0 * std::sin(3.3 * t + 1);
    const double thr = moving * 25.0 * 2.1 * std::cos(2.1 * t);
    const double shr = thr + moving * 20.0 * 3.3 * std::cos(3.3 * t + 1);
    Row row{tt, test::reading<double>(th, thr, 1.3), test::reading<double>(sh, shr, -0.7)};
    if (k == 300) row.th.ax_g = std::numeric_limits<double>::quiet_NaN();
    if (k == 310) row.sh.gz_dps = 1e9;  // implausible
    if (std::abs(row.sh.gz_dps) > 150.0) row.sh.gz_dps = std::copysign(150.0, row.sh.gz_dps);  // clipped
    r.push_back(row);
  }
  return r;
}

template <class S>
ClusterSample<S> cast(const ClusterSample<double>& c) {
  return {static_cast<S>(c.ax_g), static_cast<S>(c.ay_g), static_cast<S>(c.gz_dps)};
}

template <class S>
bool same(const KneeOutput<S>& a, const KneeOutput<S>& b) {
  auto seg = [](const SegmentOutput<S>& x, const SegmentOutput<S>& y) {
    return std::memcmp(&x.tilt_deg, &y.tilt_deg, sizeof(S)) == 0 && std::memcmp(&x.rate_dps, &y.rate_dps, sizeof(S)) == 0 &&
           std::memcmp(&x.null_dps, &y.null_dps, sizeof(S)) == 0 && std::memcmp(&x.reset_deg, &y.reset_deg, sizeof(S)) == 0 &&
           x.flags == y.flags;
  };
  return std::memcmp(&a.knee_deg, &b.knee_deg, sizeof(S)) == 0 &&
         std::memcmp(&a.knee_vel_dps, &b.knee_vel_dps, sizeof(S)) == 0 && seg(a.thigh, b.thigh) &&
         seg(a.shank, b.shank) && a.flags == b.flags;
}

KneeParams clipped_params() {
  KneeParams p;
  p.thigh.gyro_range_dps = p.shank.gyro_range_dps = 150.0;
  p.velocity_lowpass_hz = 10.0;  // the velocity filter's state too
  return p;
}

}  // namespace

TEMPLATE_TEST_CASE("a run split anywhere and continued from its state equals the whole run", "[state]", float, double) {
  using S = TestType;
  const std::vector<Row> trial = faulty_trial();
  const KneeParams p = clipped_params();
  AccelOnlyParams acc;
  acc.cutoff_hz = 5.0;
  for (Method m : kEveryMethod) {
    INFO("method " << method_name(m));
    AnyKneeEstimator<S> whole(m, p, 100.0, acc);
    std::vector<KneeOutput<S>> ref;
    for (const Row& r : trial) ref.push_back(whole.update(r.t, cast<S>(r.th), cast<S>(r.sh)));
    std::uint32_t seen = 0;
    for (const auto& o : ref) seen |= o.flags;
    // The trial reaches the branches the state must carry across.
    const std::uint32_t want = (m == Method::Acc ? 0u : kTimeGap) | kTimeNonIncreasing | kInputNonFinite;  // acc has no gaps
    CHECK((seen & want) == want);
    for (std::size_t split : {std::size_t{1}, std::size_t{25}, std::size_t{49}, std::size_t{50}, std::size_t{99},
                              std::size_t{301}, std::size_t{401}, std::size_t{500}, std::size_t{777}, std::size_t{1199}}) {
      INFO("split at " << split);
      AnyKneeEstimator<S> first(m, p, 100.0, acc);
      for (std::size_t k = 0; k < split; ++k) first.update(trial[k].t, cast<S>(trial[k].th), cast<S>(trial[k].sh));
      const auto state = first.get_state();
      AnyKneeEstimator<S> second(m, p, 100.0, acc);
      second.set_state(state);
      bool all_same = true;
      for (std::size_t k = split; k < trial.size(); ++k) {
        all_same = all_same && same(second.update(trial[k].t, cast<S>(trial[k].th), cast<S>(trial[k].sh)), ref[k]);
      }
      CHECK(all_same);
    }
    // reset() is construction again: the whole run repeats.
    whole.reset();
    bool again = true;
    for (std::size_t k = 0; k < trial.size(); ++k) {
      again = again && same(whole.update(trial[k].t, cast<S>(trial[k].th), cast<S>(trial[k].sh)), ref[k]);
    }
    CHECK(again);
  }
}

TEST_CASE("set_state refuses another method's state and windows of another length", "[state]") {
  const KneeParams p;
  AnyKneeEstimator<double> f(Method::F, p, 100.0), e(Method::E, p, 100.0);
  REQUIRE_THROWS_WITH(e.set_state(f.get_state()), Catch::Matchers::ContainsSubstring("another method"));
  KneeParams longer = p;
  longer.thigh.null_window_s = longer.shank.null_window_s = 0.9;
  AnyKneeEstimator<double> f2(Method::F, longer, 100.0);
  REQUIRE_THROWS_WITH(f2.set_state(f.get_state()), Catch::Matchers::ContainsSubstring("null_window_s"));
  AnyKneeEstimator<double> r(Method::Robust, p, 100.0), r2(Method::Robust, p, 200.0);
  REQUIRE_THROWS_WITH(r2.set_state(r.get_state()), Catch::Matchers::ContainsSubstring("rest_window_s"));
}

TEST_CASE("methods A-F flag an initialisation window in motion, never a still one", "[state][start]") {
  const KneeParams p;
  const double offset = 1.5;
  for (Method m : kAllMethods) {
    if (m == Method::Acc) continue;
    INFO("method " << method_name(m));
    auto run = [&](double swing_deg) {
      AnyKneeEstimator<double> est(m, p, 100.0);
      std::uint32_t flags = 0, first_flagged = 0;
      int k_first = -1;
      for (int k = 0; k < 300; ++k) {
        const double t = 0.01 * (k + 1);
        const double th = 20.0 + swing_deg * std::sin(2 * std::numbers::pi * 0.8 * t);
        const double rate = swing_deg * 2 * std::numbers::pi * 0.8 * std::cos(2 * std::numbers::pi * 0.8 * t);
        const auto o = est.update(t, test::reading<double>(th, rate, offset), test::reading<double>(th + 10, rate, offset));
        flags |= o.flags;
        if (k_first < 0 && (o.flags & kInitInMotion)) {
          k_first = k;
          first_flagged = o.flags;
        }
      }
      return std::tuple{flags, k_first, first_flagged};
    };
    const auto [still, k_still, f_still] = run(0.0);
    CHECK((still & (kInitInMotion | (kInitInMotion << kShankShift))) == 0);
    const auto [moving, k_moving, f_moving] = run(15.0);  // ±15° at 0.8 Hz: gyro SD ~ 53 °/s
    CHECK((moving & kInitInMotion) != 0);
    CHECK((moving & (kInitInMotion << kShankShift)) != 0);
    CHECK(k_moving == 49);  // set at the window's last sample (50 samples at 100 Hz), from then on
    CHECK((f_moving & kInitialising) != 0);
  }
}

TEST_CASE("a null set before the end of initialisation is kept, after it is the user's too", "[state][start]") {
  const KneeParams p;
  MethodE<double> e(p, 100.0);
  e.thigh().set_null_dps(0.4);
  for (int k = 0; k < 200; ++k) {
    const double t = 0.01 * (k + 1);
    e.update(t, test::reading<double>(5.0, 0.0, 2.0), test::reading<double>(5.0, 0.0, 2.0));
  }
  CHECK(e.thigh().null_dps() == 0.4);  // kept, not the window's mean gyro
  CHECK(std::abs(e.shank().null_dps() - 2.0) < 1e-12);  // the shank was not set: the window's mean
}
