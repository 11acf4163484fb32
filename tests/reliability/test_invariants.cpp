// SPDX-License-Identifier: MIT
// Estimator invariants under any input: seeded random streams with NaN/Inf bursts, saturated
// sensors and timestamps that go backwards, repeat, jump or are not finite, through every method
// in float and double. The rules checked are the ones segment.hpp documents:
//  - outputs are always finite; knee_deg lies in [-180, 180); flags = thigh | shank << 16;
//  - a sample whose t is not finite or not above the last accepted t is dropped: both segments
//    flag kTimeNonIncreasing and the output repeats the last state;
//  - dt > max_gap_s flags kTimeGap and the tilt moves by at most one nominal period of rate;
//  - a non-finite value flags kInputNonFinite on its segment, and only then;
//  - |gz| >= gyro_range_dps flags kGyroSaturated, |ax| or |ay| >= accel_range_g kAccelSaturated;
//  - after a NaN/Inf burst the first clean sample is unflagged and auto-nulling resumes within
//    null_window_s + check_period_s (docs/reliability.md, "Recovery").
#include "support.hpp"

#include <catch2/catch_template_test_macros.hpp>
#include <catch2/catch_test_macros.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

using namespace gyrogonio;
using namespace gyrogonio::rel;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRate = 100.0;

KneeParams saturating_params() {
  KneeParams p;
  for (SegmentParams* s : {&p.thigh, &p.shank}) {
    s->gyro_range_dps = 300.0;
    s->accel_range_g = 2.0;
  }
  return p;
}

/// One hostile stream: smooth motion with every kind of fault injected at random places.
struct Stream {
  std::vector<double> t;
  std::vector<ClusterSample<double>> thigh, shank;
};

Stream hostile_stream(std::uint64_t seed, std::size_t n) {
  Rng r(seed);
  Stream s;
  double t = 0.0;
  const double a1 = r.uniform(5, 60), f1 = r.uniform(0.1, 2.0), a2 = r.uniform(5, 60), f2 = r.uniform(0.1, 2.0);
  int burst_left = 0, burst_kind = 0;
  for (std::size_t i = 0; i < n; ++i) {
    // Time: mostly nominal with jitter; sometimes repeated, backwards, jumping, non-finite.
    double dt = 1.0 / kRate * r.uniform(0.8, 1.2);
    const double u = r.uniform();
    double ti;
    if (u < 0.01) ti = t;                                   // repeat
    else if (u < 0.02) ti = t - r.uniform(0.0, 2.0);         // backwards
    else if (u < 0.025) ti = t + r.uniform(0.3, 30.0);       // jump (gap)
    else if (u < 0.03) ti = r.below(2) ? kNaN : (r.below(2) ? kInf : -kInf);
    else ti = t + dt;
    if (std::isfinite(ti) && ti > t) t = ti;
    const double tt = std::isfinite(ti) ? ti : t;
    const double th = a1 * std::sin(2 * kPi * f1 * tt) + 10.0, sh = th + 40.0 + a2 * std::sin(2 * kPi * f2 * tt);
    ClusterSample<double> a = reading<double>(th, a1 * 2 * kPi * f1 * std::cos(2 * kPi * f1 * tt) + 1.5);
    ClusterSample<double> b = reading<double>(sh, 0.0);
    b.gz_dps = a.gz_dps - 1.5 + a2 * 2 * kPi * f2 * std::cos(2 * kPi * f2 * tt) - 0.7;
    a.ax_g += 0.01 * r.noise();
    b.ay_g += 0.01 * r.noise();
    // Bursts of non-finite values in one channel or all of one cluster.
    if (burst_left == 0 && r.uniform() < 0.01) {
      burst_left = 1 + r.below(60);
      burst_kind = r.below(8);
    }
    if (burst_left > 0) {
      --burst_left;
      const double bad = (burst_kind & 1) ? kNaN : ((burst_kind & 2) ? kInf : -kInf);
      ClusterSample<double>& c = (burst_kind & 4) ? b : a;
      switch (r.below(4)) {
        case 0: c.ax_g = bad; break;
        case 1: c.ay_g = bad; break;
        case 2: c.gz_dps = bad; break;
        default: c = {bad, bad, bad}; break;
      }
    }
    // Saturation: readings at or beyond full scale.
    if (r.uniform() < 0.01) a.gz_dps = (r.below(2) ? 1 : -1) * r.uniform(300.0, 2000.0);
    if (r.uniform() < 0.01) b.ax_g = (r.below(2) ? 1 : -1) * r.uniform(2.0, 16.0);
    s.t.push_back(ti);
    s.thigh.push_back(a);
    s.shank.push_back(b);
  }
  return s;
}

bool finite3(const ClusterSample<double>& c) {
  return std::isfinite(c.ax_g) && std::isfinite(c.ay_g) && std::isfinite(c.gz_dps);
}

template <class S>
ClusterSample<S> cast(const ClusterSample<double>& c) {
  return {static_cast<S>(c.ax_g), static_cast<S>(c.ay_g), static_cast<S>(c.gz_dps)};
}

}  // namespace

TEMPLATE_TEST_CASE("every method keeps its invariants on hostile streams", "[reliability][invariants]", float, double) {
  using S = TestType;
  const KneeParams p = saturating_params();
  constexpr int kSeeds = 6;
  constexpr std::size_t kN = 20000;
  for (int seed = 42; seed < 42 + kSeeds; ++seed) {
    const Stream st = hostile_stream(static_cast<std::uint64_t>(seed), kN);
    for (auto& m : methods_under_test<S>(p, kRate)) {
      CAPTURE(m.name, seed);
      const bool acc = m.name == "acc";
      double last_t = -kInf;
      KneeOutput<S> prev{};
      bool have_prev = false;
      std::size_t violations = 0, dropped = 0, gaps = 0, nonfinite = 0, saturated = 0;
      for (std::size_t i = 0; i < kN && violations == 0; ++i) {
        const ClusterSample<S> a = cast<S>(st.thigh[i]), b = cast<S>(st.shank[i]);
        const KneeOutput<S> o = m.update(st.t[i], a, b);
        CAPTURE(i, st.t[i], o.flags);
        auto fail = [&](bool ok) { if (!ok) ++violations; return ok; };
        CHECK(fail(all_finite(o)));
        CHECK(fail(o.knee_deg >= S(-180) && o.knee_deg <= S(180)));
        CHECK(fail(o.flags == (o.thigh.flags | (o.shank.flags << kShankShift))));
        const bool accepted = std::isfinite(st.t[i]) && st.t[i] > last_t;
        if (!accepted) {
          ++dropped;
          CHECK(fail((o.thigh.flags & kTimeNonIncreasing) && (o.shank.flags & kTimeNonIncreasing)));
          if (have_prev) {
            CHECK(fail(o.thigh.tilt_deg == prev.thigh.tilt_deg && o.shank.tilt_deg == prev.shank.tilt_deg));
          }
          continue;
        }
        CHECK(fail(!(o.thigh.flags & kTimeNonIncreasing) && !(o.shank.flags & kTimeNonIncreasing)));
        const bool gap = std::isfinite(last_t) && st.t[i] - last_t > p.thigh.max_gap_s;
        last_t = st.t[i];
        if (gap && !acc) {
          ++gaps;
          CHECK(fail((o.thigh.flags & kTimeGap) && (o.shank.flags & kTimeGap)));
        }
        for (int seg = 0; seg < 2; ++seg) {
          const ClusterSample<double>& in = seg == 0 ? st.thigh[i] : st.shank[i];
          const std::uint32_t f = seg == 0 ? o.thigh.flags : o.shank.flags;
          // acc uses the accelerometer only: a non-finite gyro is not its input.
          const bool bad = acc ? !(std::isfinite(in.ax_g) && std::isfinite(in.ay_g)) : !finite3(in);
          nonfinite += bad;
          CHECK(fail(bad == ((f & kInputNonFinite) != 0)));
          if (m.flags_saturation) {
            const double range_g = p.thigh.accel_range_g, range_dps = p.thigh.gyro_range_dps;
            const bool gsat = std::isfinite(in.gz_dps) && std::abs(in.gz_dps) >= range_dps;
            // A half-finite accelerometer sample is already unusable (kInputNonFinite).
            const bool asat = std::isfinite(in.ax_g) && std::isfinite(in.ay_g) &&
                              (std::abs(in.ax_g) >= range_g || std::abs(in.ay_g) >= range_g);
            saturated += gsat || asat;
            if (gsat) CHECK(fail((f & kGyroSaturated) != 0));
            if (asat) CHECK(fail((f & kAccelSaturated) != 0));
            // No false alarm well inside the range (robust flags from 0.995 of full scale).
            if (std::isfinite(in.gz_dps) && std::abs(in.gz_dps) < 0.99 * range_dps) CHECK(fail(!(f & kGyroSaturated)));
          }
        }
        prev = o;
        have_prev = true;
      }
      CHECK(violations == 0);
      // The stream did exercise every rule.
      CHECK(dropped > 100);
      CHECK(nonfinite > 100);
      if (!acc) CHECK(gaps > 10);
      if (m.flags_saturation) CHECK(saturated > 100);
    }
  }
}

TEMPLATE_TEST_CASE("a NaN/Inf burst is recovered from by the documented rule", "[reliability][recovery]", float, double) {
  using S = TestType;
  const double tilt = 20.0, bias = 1.5;
  const KneeParams p;
  const long null_window = std::lround((p.thigh.null_window_s + p.thigh.check_period_s) * kRate) + 1;
  for (int kind = 0; kind < 4; ++kind) {  // 0 all NaN, 1 all +Inf, 2 gyro NaN only, 3 accel -Inf only
    for (auto& m : methods_under_test<S>(p, kRate, "C,F,robust")) {
      CAPTURE(m.name, kind);
      Rng r(7);
      auto clean = [&](double) {
        ClusterSample<double> c = reading<double>(tilt, bias + 0.02 * r.noise());
        c.ax_g += 0.0005 * r.noise();
        return c;
      };
      const ClusterSample<double> shank = reading<double>(0.0, 0.0);
      long i = 0;
      auto t_of = [&](long k) { return static_cast<double>(k) / kRate; };
      KneeOutput<S> o{};
      for (; i < 500; ++i) o = m.update(t_of(i), cast<S>(clean(t_of(i))), cast<S>(shank));
      const double before = static_cast<double>(o.thigh.tilt_deg);
      REQUIRE(std::abs(before - tilt) < 0.5);
      for (long k = 0; k < 100; ++k, ++i) {  // 1 s burst
        ClusterSample<double> c = clean(t_of(i));
        if (kind == 0) c = {kNaN, kNaN, kNaN};
        if (kind == 1) c = {kInf, kInf, kInf};
        if (kind == 2) c.gz_dps = kNaN;
        if (kind == 3) c.ay_g = -kInf;
        o = m.update(t_of(i), cast<S>(c), cast<S>(shank));
        REQUIRE(all_finite(o));
        REQUIRE((o.thigh.flags & kInputNonFinite));
        REQUIRE(!(o.shank.flags & kInputNonFinite));
      }
      // The tilt is held (gyro unusable) or integrates the nulled gyro (accelerometer unusable).
      CHECK(std::abs(static_cast<double>(o.thigh.tilt_deg) - before) < 0.5);
      long first_null = -1;
      for (long k = 0; k < 500; ++k, ++i) {
        o = m.update(t_of(i), cast<S>(clean(t_of(i))), cast<S>(shank));
        REQUIRE(all_finite(o));
        if (k == 0) CHECK(!(o.thigh.flags & kInputNonFinite));
        if (first_null < 0 && (o.thigh.flags & kNullUpdated)) first_null = k;
      }
      if (m.name != "robust") {
        // Auto-nulling (eqs. 6–7) needs one full window of valid samples, then the next check.
        CHECK(first_null >= 0);
        CHECK(first_null <= null_window);
        CHECK(first_null >= std::lround(p.thigh.null_window_s * kRate) - 1);
      }
      CHECK(std::abs(static_cast<double>(o.thigh.tilt_deg) - tilt) < 0.5);
    }
  }
}

TEMPLATE_TEST_CASE("motion lost in a burst is corrected by auto-reset, not by auto-null", "[reliability][recovery]",
                   float, double) {
  using S = TestType;
  const KneeParams p;
  for (auto& m : methods_under_test<S>(p, kRate, "C,F")) {
    CAPTURE(m.name);
    const ClusterSample<S> shank = cast<S>(reading<double>(0.0, 0.0));
    auto truth = [](double t) {  // still at 0°, a 30° raised-cosine move over 1 s from t = 3 s, still
      if (t < 3.0) return std::pair{0.0, 0.0};
      if (t > 4.0) return std::pair{30.0, 0.0};
      const double u = t - 3.0;
      return std::pair{30.0 * (u - std::sin(2 * kPi * u) / (2 * kPi)), 30.0 * (1 - std::cos(2 * kPi * u))};
    };
    KneeOutput<S> o{};
    for (long i = 0; i < 1000; ++i) {
      const double t = static_cast<double>(i) / kRate;
      auto [th, w] = truth(t);
      ClusterSample<double> c = reading<double>(th, w + 0.8);
      if (t >= 3.2 && t < 3.7) c.gz_dps = kNaN;  // the gyro drops out in mid-move
      o = m.update(t, cast<S>(c), shank);
    }
    const double err = static_cast<double>(o.thigh.tilt_deg) - 30.0;
    if (m.name == "C") CHECK(std::abs(err) > 10.0);  // the move made during the burst is lost for good
    if (m.name == "F") CHECK(std::abs(err) < 1.5);   // eqs. (8)–(9) pull it back within the threshold
  }
}

TEMPLATE_TEST_CASE("timestamps that repeat, go back, jump or are not finite follow the documented rule",
                   "[reliability][time]", float, double) {
  using S = TestType;
  const KneeParams p;
  for (auto& m : methods_under_test<S>(p, kRate)) {
    CAPTURE(m.name);
    const bool acc = m.name == "acc";
    long i = 0;
    double t = 0.0;
    KneeOutput<S> o{};
    auto move = [](double tt) { return 20.0 * std::sin(2 * kPi * 0.5 * tt); };
    auto feed = [&](double tt) {
      const double th = move(std::isfinite(tt) ? tt : t);
      return m.update(tt, cast<S>(reading<double>(th, 20.0 * kPi * std::cos(kPi * tt))), cast<S>(reading<double>(0, 0)));
    };
    for (; i < 300; ++i) o = feed(t = static_cast<double>(i) / kRate);
    SECTION("repeated, backwards and non-finite times are dropped and the state held") {
      for (double bad : {t, t - 0.005, t - 5.0, -1e300, kNaN, kInf, -kInf}) {
        const KneeOutput<S> d = feed(bad);
        CAPTURE(bad);
        CHECK((d.thigh.flags & kTimeNonIncreasing));
        CHECK((d.shank.flags & kTimeNonIncreasing));
        CHECK(d.thigh.tilt_deg == o.thigh.tilt_deg);
        CHECK(d.knee_deg == o.knee_deg);
        CHECK(all_finite(d));
      }
      const KneeOutput<S> next = feed(t + 0.01);
      CHECK(!(next.flags & (kTimeNonIncreasing | (kTimeNonIncreasing << kShankShift))));
    }
    SECTION("a clock that restarts from 0 is dropped until it passes the last accepted time") {
      const double last = t;
      long dropped = 0, kept = 0;
      for (long k = 0; k < 400; ++k) {
        const double tt = static_cast<double>(k) / kRate;
        const KneeOutput<S> d = feed(tt);
        const bool drop = (d.thigh.flags & kTimeNonIncreasing) != 0;
        CHECK(drop == !(tt > last));
        dropped += drop;
        kept += !drop;
      }
      CHECK(dropped == std::lround(last * kRate) + 1);
      CHECK(kept == 400 - dropped);
    }
    SECTION("a forward jump is a gap: one nominal period integrated, windows restart") {
      if (acc) return;  // the accelerometer tilt has no integral and no gap rule
      const KneeOutput<S> g = feed(t + 10.0);
      CHECK((g.thigh.flags & kTimeGap));
      CHECK((g.shank.flags & kTimeGap));
      const double step = std::abs(static_cast<double>(g.thigh.tilt_deg) - static_cast<double>(o.thigh.tilt_deg));
      CHECK(step <= std::abs(static_cast<double>(g.thigh.rate_dps)) / kRate + 1.0);
      if (m.name == "C" || m.name == "F") {
        // No re-null can happen before a full window of samples after the gap.
        bool early_null = false;
        for (long k = 1; k < std::lround(p.thigh.null_window_s * kRate) - 1; ++k)
          early_null = early_null || (feed(t + 10.0 + static_cast<double>(k) / kRate).thigh.flags & kNullUpdated);
        CHECK(!early_null);
      }
    }
  }
}

TEMPLATE_TEST_CASE("saturated sensors are flagged on their own segment", "[reliability][saturation]", float, double) {
  using S = TestType;
  const KneeParams p = saturating_params();
  for (auto& m : methods_under_test<S>(p, kRate)) {
    if (!m.flags_saturation) continue;
    CAPTURE(m.name);
    for (long i = 0; i < 400; ++i) {
      const double t = static_cast<double>(i) / kRate;
      ClusterSample<double> th = reading<double>(10, 0), sh = reading<double>(50, 0);
      const bool gsat = i >= 200 && i < 250, asat = i >= 300 && i < 320;
      if (gsat) th.gz_dps = 300.0;     // exactly full scale counts
      if (asat) sh.ax_g = -2.5;
      const KneeOutput<S> o = m.update(t, cast<S>(th), cast<S>(sh));
      CAPTURE(i);
      REQUIRE(all_finite(o));
      CHECK(((o.flags & kGyroSaturated) != 0) == gsat);
      CHECK(((o.flags & (kAccelSaturated << kShankShift)) != 0) == asat);
      CHECK(!(o.flags & (kGyroSaturated << kShankShift)));
      CHECK(!(o.flags & kAccelSaturated));
    }
  }
}
