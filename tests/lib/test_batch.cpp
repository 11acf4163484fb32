// SPDX-License-Identifier: MIT
// The lock-step batch path (batch.hpp) against the scalar path: every method, both scalars, both
// atan2s, trials of different lengths and rates of change, faulty trials on the scalar fallback.
#include "support.hpp"

#include "gyrogonio/batch.hpp"
#include "gyrogonio/methods.hpp"

#include <catch2/catch_template_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

using namespace gyrogonio;

namespace {

constexpr double kRate = 100.0;

template <class S>
struct TrialData {
  std::vector<double> t;
  std::vector<ClusterSample<S>> thigh, shank;
};

// A leg that stands still, swings, stands, with gyro offsets, sensor noise, linear acceleration
// while moving, and jittered sample times: nulls and resets both happen.
template <class S>
TrialData<S> make_trial(std::mt19937& rng, std::size_t n) {
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  TrialData<S> d;
  const double off_t = 3.0 * (u(rng) - 0.5), off_s = 3.0 * (u(rng) - 0.5);
  const double base_t = 360.0 * (u(rng) - 0.5), amp = 10.0 + 60.0 * u(rng), f = 0.3 + 1.2 * u(rng);
  const double still_s = 0.8 + 1.5 * u(rng);
  double t = 10.0 * u(rng);
  for (std::size_t k = 0; k < n; ++k) {
    t += (1.0 + 0.02 * (u(rng) - 0.5)) / kRate;
    const double phase = std::fmod(t, 2 * still_s + 4.0);
    const bool moving = phase > still_s && phase < still_s + 4.0;
    const double w = moving ? std::sin(2 * std::numbers::pi * f * (phase - still_s)) : 0.0;
    const double wd = moving ? 2 * std::numbers::pi * f * std::cos(2 * std::numbers::pi * f * (phase - still_s)) : 0.0;
    const double th = base_t + 0.3 * amp * w, sh = base_t + amp * (w + 0.5 * w * w);
    const double th_d = 0.3 * amp * wd, sh_d = amp * (wd + w * wd);
    const double lin = moving ? 0.05 : 0.0;
    auto cluster = [&](double tilt, double rate, double off) {
      const double r = tilt * test::kDeg;
      return ClusterSample<S>{static_cast<S>(std::cos(r) + 0.002 * noise(rng) + lin * noise(rng)),
                              static_cast<S>(-std::sin(r) + 0.002 * noise(rng) + lin * noise(rng)),
                              static_cast<S>(rate + off + 0.3 * noise(rng))};
    };
    d.t.push_back(t);
    d.thigh.push_back(cluster(th, th_d, off_t));
    d.shank.push_back(cluster(sh, sh_d, off_s));
  }
  return d;
}

template <class S>
struct Results {
  std::vector<S> knee, vel, thigh, shank;
  std::vector<std::uint32_t> flags;
  explicit Results(std::size_t n) : knee(n), vel(n), thigh(n), shank(n), flags(n) {}
  BatchOutput<S> view() { return {knee, vel, flags, thigh, shank}; }
};

double tolerance_for(double v) {
  // kBatchToleranceDeg, or one ulp of the value when the lanes and the scalar code round differently.
  return std::max(kBatchToleranceDeg, 2 * std::abs(v) * std::numeric_limits<double>::epsilon());
}

}  // namespace

TEMPLATE_TEST_CASE("the batch path equals the scalar path", "[batch]", float, double) {
  using S = TestType;
  std::mt19937 rng(42);
  // 21 trials: three full groups of lanes less three, lengths from shorter than the
  // initialisation window to 30 s, two with faults for the scalar fallback.
  std::vector<TrialData<S>> data;
  std::vector<std::size_t> lengths{3000, 10, 49, 50, 51, 1200, 2999, 800, 61, 1, 2000, 1500,
                                   700,  333, 2500, 90, 1000, 1777, 256, 257, 2048};
  for (std::size_t n : lengths) data.push_back(make_trial<S>(rng, n));
  data[5].thigh[600].gz_dps = std::numeric_limits<S>::quiet_NaN();  // fault: scalar path
  data[11].t[700] += 1.0;                                           // a gap: scalar path
  for (std::size_t k = 701; k < data[11].t.size(); ++k) data[11].t[k] += 1.0;

  const bool fast = GENERATE(false, true);
  const double vel_lp = GENERATE(0.0, 10.0);
  KneeParams p;
  p.thigh.fast_atan2 = p.shank.fast_atan2 = fast;
  p.velocity_lowpass_hz = vel_lp;
  p.thigh.previous_null_dps = 0.4;
  p.shank.previous_null_dps = -0.7;
  p.thigh.gyro_range_dps = 40.0;  // some samples saturate
  CAPTURE(fast, vel_lp);

  for (Method m : kAllMethods) {
    CAPTURE(method_name(m));
    std::vector<BatchTrial<S>> trials;
    std::vector<Results<S>> results;
    for (std::size_t i = 0; i < data.size(); ++i) {
      BatchTrial<S> tr{data[i].t, data[i].thigh, data[i].shank};
      if (i % 3 == 0) tr.thigh_previous_null_dps = 0.1 * static_cast<double>(i);
      if (i % 4 == 1) tr.shank_previous_null_dps = -0.05 * static_cast<double>(i);
      trials.push_back(tr);
      results.emplace_back(data[i].t.size());
    }
    std::vector<BatchOutput<S>> outs;
    for (auto& r : results) outs.push_back(r.view());
    const BatchStats st = estimate_batch<S>(m, p, kRate, trials, outs, AccelOnlyParams{2.5});
    if (m == Method::Acc) {
      CHECK(st.scalar_trials == data.size());
    } else {
      CHECK(st.scalar_trials == 2);
      CHECK(st.lane_trials == data.size() - 2);
    }

    std::uint32_t seen = 0;
    double worst = 0.0;
    for (std::size_t i = 0; i < data.size(); ++i) {
      KneeParams q = p;
      if (trials[i].thigh_previous_null_dps) q.thigh.previous_null_dps = *trials[i].thigh_previous_null_dps;
      if (trials[i].shank_previous_null_dps) q.shank.previous_null_dps = *trials[i].shank_previous_null_dps;
      AnyKneeEstimator<S> e(m, q, kRate, AccelOnlyParams{2.5});
      for (std::size_t k = 0; k < data[i].t.size(); ++k) {
        const auto o = e.update(data[i].t[k], data[i].thigh[k], data[i].shank[k]);
        const Results<S>& r = results[i];
        seen |= o.flags;
        REQUIRE(r.flags[k] == o.flags);
        for (auto [a, b] : {std::pair{r.knee[k], o.knee_deg}, std::pair{r.vel[k], o.knee_vel_dps},
                            std::pair{r.thigh[k], o.thigh.tilt_deg}, std::pair{r.shank[k], o.shank.tilt_deg}}) {
          const double diff = std::abs(static_cast<double>(a) - static_cast<double>(b));
          worst = std::max(worst, diff);
          REQUIRE(diff <= tolerance_for(static_cast<double>(b)));
        }
      }
    }
    CHECK(worst <= kBatchToleranceDeg);
    if (m == Method::C || m == Method::F) CHECK((seen & kNullUpdated) != 0);
    if (m == Method::D || m == Method::E || m == Method::F) CHECK((seen & kResetApplied) != 0);
    if (m != Method::Acc) CHECK((seen & kGyroSaturated) != 0);
  }
}

TEST_CASE("the fast lanes stay close to the paper-faithful scalar path", "[batch]") {
  std::mt19937 rng(7);
  std::vector<TrialData<double>> data;
  for (int i = 0; i < 8; ++i) data.push_back(make_trial<double>(rng, 3000));
  KneeParams fast;
  fast.thigh.fast_atan2 = fast.shank.fast_atan2 = true;
  std::vector<BatchTrial<double>> trials;
  std::vector<Results<double>> results;
  for (auto& d : data) {
    trials.push_back({d.t, d.thigh, d.shank});
    results.emplace_back(d.t.size());
  }
  std::vector<BatchOutput<double>> outs;
  for (auto& r : results) outs.push_back(r.view());
  estimate_batch<double>(Method::F, fast, kRate, trials, outs);
  double worst = 0.0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    MethodF<double> e(KneeParams{}, kRate);
    for (std::size_t k = 0; k < data[i].t.size(); ++k) {
      const auto o = e.update(data[i].t[k], data[i].thigh[k], data[i].shank[k]);
      worst = std::max(worst, std::abs(results[i].knee[k] - o.knee_deg));
    }
  }
  // The atan2 error (3.4e-7°) enters through the initial tilt and the resets, not amplified.
  CHECK(worst < 1e-5);
}

TEST_CASE("the batch path rejects mismatched columns and outputs", "[batch]") {
  using Catch::Matchers::ContainsSubstring;
  std::vector<double> t{0.0, 0.01, 0.02};
  std::vector<ClusterSampled> a(3, ClusterSampled{1, 0, 0}), b(2, ClusterSampled{1, 0, 0});
  std::vector<double> knee(3), short_out(2);
  std::vector<BatchTrial<double>> bad{{t, a, b}};
  std::vector<BatchOutput<double>> outs{{knee}};
  CHECK_THROWS_WITH(estimate_batch<double>(Method::F, {}, kRate, bad, outs), ContainsSubstring("trial 0"));
  std::vector<BatchTrial<double>> good{{t, a, a}};
  std::vector<BatchOutput<double>> bad_out{{short_out}};
  CHECK_THROWS_WITH(estimate_batch<double>(Method::F, {}, kRate, good, bad_out), ContainsSubstring("another length"));
  CHECK_THROWS_WITH(estimate_batch<double>(Method::F, {}, kRate, good, {}), ContainsSubstring("outputs"));
  CHECK_THROWS(estimate_batch<double>(Method::F, {}, -1.0, good, outs));
}

TEST_CASE("the batch path writes only the outputs asked for", "[batch]") {
  std::mt19937 rng(3);
  auto d = make_trial<double>(rng, 400);
  std::vector<double> knee(400, -1.0);
  std::vector<BatchTrial<double>> trials{{d.t, d.thigh, d.shank}};
  std::vector<BatchOutput<double>> outs{{knee}};
  const auto st = estimate_batch<double>(Method::B, {}, kRate, trials, outs);
  CHECK(st.lane_trials == 1);
  MethodB<double> e(KneeParams{}, kRate);
  for (std::size_t k = 0; k < 400; ++k) CHECK(knee[k] == e.update(d.t[k], d.thigh[k], d.shank[k]).knee_deg);
}

TEMPLATE_TEST_CASE("the AVX2 lanes of a portable build give the baseline lanes' bytes", "[batch][dispatch]", float,
                   double) {
  using S = TestType;
  CHECK(batch_lane_width(BatchIsa::kBaseline) == kBatchLanes);
  if (batch_lane_width(BatchIsa::kBest) == kBatchLanes) {
    SKIP("this build or CPU has one lane width only (GYROGONIO_BATCH_DISPATCH " << GYROGONIO_BATCH_DISPATCH << ")");
  }
  CHECK(batch_lane_width(BatchIsa::kBest) == 4);
  std::mt19937 rng(11);
  // 11 trials: two groups of 4 and a partial one, and 5 of 2 and a partial one; lengths that end
  // inside and at the edge of a chunk.
  std::vector<TrialData<S>> data;
  for (std::size_t n : {2000, 64, 65, 1, 49, 1500, 128, 3000, 700, 129, 10}) data.push_back(make_trial<S>(rng, n));
  const bool fast = GENERATE(false, true);
  const double vel_lp = GENERATE(0.0, 10.0);
  KneeParams p;
  p.thigh.fast_atan2 = p.shank.fast_atan2 = fast;
  p.velocity_lowpass_hz = vel_lp;
  p.thigh.gyro_range_dps = 40.0;
  CAPTURE(fast, vel_lp);
  for (Method m : kAllMethods) {
    if (!batch_lanes_support(m)) continue;
    CAPTURE(method_name(m));
    std::vector<BatchTrial<S>> trials;
    std::vector<Results<S>> wide, base;
    for (std::size_t i = 0; i < data.size(); ++i) {
      BatchTrial<S> tr{data[i].t, data[i].thigh, data[i].shank};
      if (i % 3 == 0) tr.thigh_previous_null_dps = 0.1 * static_cast<double>(i);
      trials.push_back(tr);
      wide.emplace_back(data[i].t.size());
      base.emplace_back(data[i].t.size());
    }
    std::vector<BatchOutput<S>> wo, bo;
    for (auto& r : wide) wo.push_back(r.view());
    for (auto& r : base) bo.push_back(r.view());
    const BatchStats sw = estimate_batch<S>(BatchIsa::kBest, m, p, kRate, trials, wo);
    const BatchStats sb = estimate_batch<S>(BatchIsa::kBaseline, m, p, kRate, trials, bo);
    CHECK(sw.lane_width == 4);
    CHECK(sb.lane_width == kBatchLanes);
    CHECK(sw.lane_trials == data.size());
    CHECK(sb.lane_trials == data.size());
    for (std::size_t i = 0; i < data.size(); ++i) {
      CAPTURE(i);
      // The same bytes: compared as bits, so that even a NaN or a signed zero would have to agree.
      auto same = [](const std::vector<S>& a, const std::vector<S>& b) {
        return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(S)) == 0;
      };
      CHECK(same(wide[i].knee, base[i].knee));
      CHECK(same(wide[i].vel, base[i].vel));
      CHECK(same(wide[i].thigh, base[i].thigh));
      CHECK(same(wide[i].shank, base[i].shank));
      CHECK(wide[i].flags == base[i].flags);
    }
  }
}
