// SPDX-License-Identifier: MIT
// One sample type (sample.hpp): every knee estimator's update(KneeSample) is its update(t, thigh, shank)
// bit for bit (every method of the table, float and double, concrete and through AnyKneeEstimator, on
// shipped trials), and so is SixAxisKnee's update(KneeImuSample); the batch and evaluation views hand
// out their samples as KneeSamples. (tools/io's TrialRow as the sample: tests/cli/test_io.cpp.)
#include "csv_columns.hpp"

#include <gyrogonio/batch.hpp>
#include <gyrogonio/concepts.hpp>
#include <gyrogonio/eval.hpp>
#include <gyrogonio/methods.hpp>
#include <gyrogonio/six_axis_knee.hpp>

#include <catch2/catch_template_test_macros.hpp>
#include <catch2/catch_test_macros.hpp>

#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

using namespace gyrogonio;

namespace {

/// The seven sensor columns of a canonical trial under data/ (docs/conventions.md), as read.
std::vector<KneeSample<double>> shipped_trial(const std::string& name) {
  const auto cols = test::read_columns(std::string(GYROGONIO_SOURCE_DIR) + "/data/" + name, test::sensor_columns());
  REQUIRE(cols);
  const auto& c = *cols;
  std::vector<KneeSample<double>> rows;
  for (std::size_t k = 0; k < c[0].size(); ++k) {
    rows.push_back({c[0][k], {c[1][k], c[2][k], c[3][k]}, {c[4][k], c[5][k], c[6][k]}});
  }
  REQUIRE(rows.size() > 500);  // the shortest shipped trial, model_sweep_01, has 604 rows
  return rows;
}

template <class S>
KneeSample<S> cast(const KneeSample<double>& k) {
  auto c = [](const ClusterSample<double>& s) {
    return ClusterSample<S>{static_cast<S>(s.ax_g), static_cast<S>(s.ay_g), static_cast<S>(s.gz_dps)};
  };
  return {k.t_s, c(k.thigh), c(k.shank)};
}

/// Field by field (the structs have padding), each field's bytes.
template <class T>
bool bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}
template <class S>
bool same(const SegmentOutput<S>& a, const SegmentOutput<S>& b) {
  return bits(a.tilt_deg, b.tilt_deg) && bits(a.rate_dps, b.rate_dps) && bits(a.null_dps, b.null_dps) &&
         bits(a.reset_deg, b.reset_deg) && a.flags == b.flags;
}
template <class S>
bool same(const KneeOutput<S>& a, const KneeOutput<S>& b) {
  return bits(a.t_s, b.t_s) && bits(a.knee_deg, b.knee_deg) && bits(a.knee_vel_dps, b.knee_vel_dps) &&
         same(a.thigh, b.thigh) && same(a.shank, b.shank) && a.flags == b.flags;
}
template <class S>
bool same(const InclinationOutput<S>& a, const InclinationOutput<S>& b) {
  return bits(a.up, b.up) && bits(a.tilt_deg, b.tilt_deg) && bits(a.sagittal_tilt_deg, b.sagittal_tilt_deg) &&
         bits(a.rate_dps, b.rate_dps) && bits(a.bias_dps, b.bias_dps) && a.flags == b.flags;
}
template <class S>
bool same(const SixAxisKneeOutput<S>& a, const SixAxisKneeOutput<S>& b) {
  return bits(a.knee_deg, b.knee_deg) && bits(a.knee_vel_dps, b.knee_vel_dps) && same(a.thigh, b.thigh) &&
         same(a.shank, b.shank) && bits(a.thigh_axis, b.thigh_axis) && bits(a.shank_axis, b.shank_axis) &&
         a.axes_known == b.axes_known && a.flags == b.flags;
}

/// Two estimators built alike, one fed update(t, thigh, shank), the other update(sample): the number
/// of samples at which their outputs differ in any bit.
template <class E, class Sample>
std::size_t differing(E by_parts, E by_sample, const std::vector<Sample>& rows) {
  std::size_t n = 0;
  for (const Sample& s : rows) {
    if (!same(by_parts.update(s.t_s, s.thigh, s.shank), by_sample.update(s))) ++n;
  }
  return n;
}

template <class S>
using Planar = ClusterSample<S>;
static_assert(KneeEstimatorOf<AnyKneeEstimator<double>, Planar<double>>);
static_assert(KneeEstimatorOf<AnyKneeEstimator<float>, Planar<float>>);
static_assert(KneeEstimatorOf<MethodF<float>, Planar<float>>);
static_assert(KneeEstimatorOf<AccelOnlyKneeEstimator<double>, Planar<double>>);
static_assert(KneeEstimatorOf<RobustKneeEstimator<double>, Planar<double>>);
static_assert(KneeEstimatorOf<SixAxisKnee<double>, ImuSample<double>>);
static_assert(KneeEstimatorOf<SixAxisKnee<float>, ImuSample<float>>);
// The README's spelling: the three braced into one sample.
static_assert(requires(MethodF<double> e, AnyKneeEstimator<float> a, double t, ClusterSample<double> c,
                       ClusterSample<float> f) {
  e.update({t, c, c});
  a.update({t, f, f});
});

}  // namespace

TEMPLATE_TEST_CASE("update(KneeSample) is update(t, thigh, shank) bit for bit, every method", "[sample]", float,
                   double) {
  using S = TestType;
  KneeParams kp;
  kp.thigh.gyro_range_dps = kp.shank.gyro_range_dps = 400.0;
  kp.velocity_lowpass_hz = 10.0;
  const AccelOnlyParams acc{6.0, 2};
  for (const char* name : {"able_sit_stand_sit_01.csv", "fes_sit_stand_sit_01.csv", "walking.csv"}) {
    std::vector<KneeSample<S>> rows;
    for (const auto& r : shipped_trial(name)) rows.push_back(cast<S>(r));
    for (const Method m : kEveryMethod) {
      CAPTURE(name, method_name(m));
      const AnyKneeEstimator<S> any(m, kp, 100.0, acc);
      CHECK(differing(any, any, rows) == 0);
      visit_method(m, [&](auto tag) {  // the method's own estimator (MethodEstimator)
        using Row = MethodRow<decltype(tag)::value>;
        const auto e = Row::template make<S>(kp, 100.0, acc, RobustParams{});
        static_assert(KneeEstimatorOf<std::remove_const_t<decltype(e)>, ClusterSample<S>>);
        CHECK(differing(e, e, rows) == 0);
      });
    }
  }
}

TEMPLATE_TEST_CASE("SixAxisKnee: update(KneeImuSample) is update(t, thigh, shank) bit for bit", "[sample][six_axis]",
                   float, double) {
  using S = TestType;
  // Two boards on a hinge about a tilted axis, flexing, with seeded noise: enough motion for the online
  // hinge identification to run (the comparison holds whatever it finds).
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<KneeImuSample<S>> rows;
  for (int k = 0; k < 3000; ++k) {
    const double t = 0.01 * k, w = 2.0 * std::sin(1.3 * t), q = 0.4 * std::sin(0.7 * t);
    auto imu = [&](double tilt, double rate, double tilt_axis) {
      return ImuSample<S>{static_cast<S>(std::cos(tilt) + noise(rng)), static_cast<S>(-std::sin(tilt) + noise(rng)),
                          static_cast<S>(0.1 + noise(rng)), static_cast<S>(tilt_axis * rate * 57.3 + noise(rng)),
                          static_cast<S>(noise(rng)), static_cast<S>(rate * 57.3 + noise(rng))};
    };
    rows.push_back({t, imu(q, 0.28 * std::cos(0.7 * t), 0.1), imu(q - std::abs(w), 2.6 * std::cos(1.3 * t), -0.2)});
  }
  SECTION("axes identified online") {
    SixAxisKneeParams p;
    p.align_at_start = true;
    const SixAxisKnee<S> e(p, 100.0);
    CHECK(differing(e, e, rows) == 0);
  }
  SECTION("axes stated") {
    SixAxisKneeParams p;
    p.thigh_hinge_axis = std::array<double, 3>{0.1, 0.0, 1.0};
    p.shank_hinge_axis = std::array<double, 3>{-0.2, 0.0, 1.0};
    const SixAxisKnee<S> e(p, 100.0);
    CHECK(differing(e, e, rows) == 0);
  }
}

TEST_CASE("BatchTrial and EvalTrial hand out their samples as KneeSamples", "[sample][batch]") {
  const std::vector<KneeSample<double>> rows = shipped_trial("model_sweep_01.csv");
  std::vector<double> t;
  std::vector<ClusterSample<double>> th, sh;
  for (const auto& r : rows) {
    t.push_back(r.t_s);
    th.push_back(r.thigh);
    sh.push_back(r.shank);
  }
  const BatchTrial<double> bt{t, th, sh};
  EvalTrial et;
  et.t_s = t;
  et.thigh = th;
  et.shank = sh;
  for (std::size_t k = 0; k < rows.size(); k += 97) {
    const KneeSample<double> a = bt.sample(k), b = et.sample(k);
    CHECK(bits(a.t_s, rows[k].t_s));
    CHECK(bits(a.thigh, rows[k].thigh));
    CHECK(bits(a.shank, rows[k].shank));
    CHECK(bits(b.t_s, a.t_s));
    CHECK(bits(b.thigh, a.thigh));
    CHECK(bits(b.shank, a.shank));
  }
}
