// SPDX-License-Identifier: MIT
// The evaluation API (eval/trial.hpp, eval/summary.hpp, eval/noise.hpp) on series in memory, against
// analytic values, scipy (tests/golden/gen_eval_summary.py) and `gyrogonio eval`'s figures for a
// shipped trial.
#include <gyrogonio/eval.hpp>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "../golden/eval_summary_vectors.hpp"
#include "eval_trial_expected.hpp"
#include "csv_columns.hpp"
#include "support.hpp"

namespace {

using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using gyrogonio::ClusterSample;

/// A trial built in memory: thigh still and level, the shank's tilt (and so the knee) a ramp, read
/// exactly by both accelerometers; the goniometer reads the knee plus `gonio_offset_deg`.
struct Constructed {
  std::vector<double> t, ref, truth, truth_vel;
  std::vector<ClusterSample<double>> thigh, shank;
  gyrogonio::EvalTrial view(double rate_hz) const {
    gyrogonio::EvalTrial v;
    v.name = "constructed";
    v.t_s = t;
    v.thigh = thigh;
    v.shank = shank;
    v.ref_knee_deg = ref;
    v.true_knee_deg = truth;
    v.true_knee_vel_dps = truth_vel;
    v.rate_hz = rate_hz;
    return v;
  }
};

Constructed ramp(std::size_t n, double rate_hz, double gonio_offset_deg) {
  Constructed c;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / rate_hz;
    const double knee = 10.0 + 5.0 * t;
    c.t.push_back(t);
    c.thigh.push_back(gyrogonio::test::reading<double>(0.0, 0.0));
    c.shank.push_back(gyrogonio::test::reading<double>(knee, 5.0));
    c.truth.push_back(knee);
    c.truth_vel.push_back(5.0);
    c.ref.push_back(knee + gonio_offset_deg);
  }
  return c;
}

const gyrogonio::RowResult& row(const gyrogonio::TrialResult& r, const std::string& key) {
  const auto it = std::find_if(r.rows.begin(), r.rows.end(), [&](const auto& x) { return x.row == key; });
  REQUIRE(it != r.rows.end());
  return *it;
}

}  // namespace

TEST_CASE("evaluate_trial on a constructed series: analytic RMS values", "[eval][api]") {
  const Constructed c = ramp(500, 100.0, 2.0);
  gyrogonio::EvalParams p;
  p.methods = {gyrogonio::Method::B, gyrogonio::Method::Acc};
  p.cutoffs_hz = {0.0, 5.0};
  const gyrogonio::TrialResult r = gyrogonio::evaluate_trial(c.view(100.0), p);
  CHECK(r.trial == "constructed");
  CHECK(r.samples == 500);
  CHECK(r.rate_hz == 100.0);
  CHECK_THAT(r.duration_s, WithinAbs(4.99, 1e-12));
  std::vector<std::string> keys;
  for (const auto& x : r.rows) keys.push_back(x.row);
  CHECK(keys == std::vector<std::string>{"B", "acc", "acc@5", "gonio", "gonio@5"});

  SECTION("the unfiltered goniometer: 0 from itself, its offset from the truth") {
    const auto& g = row(r, "gonio");
    CHECK(g.angle_raw == 0.0);
    CHECK(g.vel_raw == 0.0);
    CHECK_THAT(g.angle_true, WithinAbs(2.0, 1e-9));  // every sample is 2 deg off
    CHECK_THAT(g.vel_true, WithinAbs(0.0, 1e-9));    // a ramp's difference is its slope
  }
  SECTION("the unfiltered accelerometer reads the knee exactly: the goniometer's offset from the raw reference") {
    const auto& a = row(r, "acc");
    CHECK_THAT(a.angle_raw, WithinAbs(2.0, 1e-9));
    CHECK_THAT(a.angle_true, WithinAbs(0.0, 1e-9));
  }
  SECTION("a causal low-pass lags a ramp of slope s by s times its group delay (2nd-order Butterworth: sqrt(2) / (2 pi fc))") {
    // After the start-up transient the lag is constant, so the RMS over the trial approaches it.
    const double lag = 5.0 * std::numbers::sqrt2 / (2.0 * std::numbers::pi * 5.0);
    const auto lp = gyrogonio::causal_lowpass(c.truth, 2, 5.0, 100.0);
    CHECK_THAT(c.truth[400] - lp[400], WithinRel(lag, 0.02));
    // The goniometer row at 5 Hz: the 2 deg offset less that lag, but for the first tenth of a second.
    CHECK_THAT(row(r, "gonio@5").angle_true, WithinRel(2.0 - lag, 0.02));
    CHECK(row(r, "gonio@5").angle_true == gyrogonio::rms_difference(gyrogonio::causal_lowpass(c.ref, 2, 5.0, 100.0), c.truth));
  }
  SECTION("the method runs as AnyKneeEstimator over the trial") {
    const auto s = gyrogonio::run_method(c.view(100.0), gyrogonio::Method::B, p.knee, 100.0);
    CHECK(row(r, "B").angle_true == gyrogonio::rms_difference(s.knee_deg, c.truth));
  }
}

TEST_CASE("evaluate_trial: input errors name the trial", "[eval][api]") {
  const Constructed c = ramp(200, 100.0, 0.0);
  gyrogonio::EvalParams p;
  p.methods = {gyrogonio::Method::Acc};
  p.cutoffs_hz = {0.0};
  SECTION("fewer than 3 samples") {
    gyrogonio::EvalTrial v = c.view(100.0);
    v.t_s = v.t_s.first(2);
    v.thigh = v.thigh.first(2);
    v.shank = v.shank.first(2);
    v.ref_knee_deg = v.ref_knee_deg.first(2);
    v.true_knee_deg = {};
    v.true_knee_vel_dps = {};
    REQUIRE_THROWS_WITH(gyrogonio::evaluate_trial(v, p), ContainsSubstring("constructed: too few samples"));
  }
  SECTION("a cut-off at half the rate") {
    p.cutoffs_hz = {50.0};
    REQUIRE_THROWS_WITH(gyrogonio::evaluate_trial(c.view(100.0), p), ContainsSubstring("constructed: cut-off 50 Hz"));
  }
  SECTION("a reference filter above half the rate") {
    p.reference.cutoff_hz = 60.0;
    REQUIRE_THROWS_WITH(gyrogonio::evaluate_trial(c.view(100.0), p),
                        ContainsSubstring("constructed: reference processing: "));
  }
  SECTION("evaluate_trials keeps each trial's exception and scores the others") {
    p.cutoffs_hz = {0.0};
    std::vector<gyrogonio::EvalTrial> v = {c.view(100.0), c.view(100.0)};
    v[1].name = "bad";
    v[1].ref_knee_deg = v[1].ref_knee_deg.first(10);
    std::vector<gyrogonio::TrialResult> out(2);
    std::vector<std::exception_ptr> err(2);
    gyrogonio::evaluate_trials(v, p, out, err);
    CHECK(!err[0]);
    REQUIRE(err[1]);
    REQUIRE_THROWS_WITH(std::rethrow_exception(err[1]), ContainsSubstring("bad: "));
    CHECK(out[0].rows.size() == 2);
  }
}

TEST_CASE("row keys", "[eval][api]") {
  CHECK(gyrogonio::row_key("acc", 0.0) == "acc");
  CHECK(gyrogonio::row_key("acc", 10.0) == "acc@10");
  CHECK(gyrogonio::row_key("gonio", 2.5) == "gonio@2.5");
  CHECK(gyrogonio::row_key("gonio", 0.01) == "gonio@0.01");
  CHECK(gyrogonio::split_row_key("acc@1.5") == std::pair<std::string, double>{"acc", 1.5});
  CHECK(gyrogonio::split_row_key("F") == std::pair<std::string, double>{"F", 0.0});
  CHECK(gyrogonio::split_row_key("acc@x").second == 0.0);
}

TEST_CASE("summary figures across trials agree with numpy and scipy.stats.ttest_rel", "[eval][api][golden]") {
  namespace g = golden_summary;
  std::vector<gyrogonio::TrialResult> res(g::kTrials);
  for (int i = 0; i < g::kTrials; ++i) {
    res[i].trial = "trial" + std::to_string(i);
    for (int r = 2; r >= 0; --r) {  // rows in reverse: row_order restores the paper's order
      gyrogonio::RowResult x;
      x.row = g::kRows[r];
      x.angle_ref = g::kValues[r][0][i];
      x.vel_ref = g::kValues[r][1][i];
      res[i].rows.push_back(x);
    }
  }
  const auto keys = gyrogonio::row_order(res);
  REQUIRE(keys == std::vector<std::string>{"A", "B", "acc"});
  SECTION("mean (SD)") {
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 2; ++k) {
        const auto ms = gyrogonio::mean_sd(gyrogonio::metric_column(res, keys[r], k));
        CHECK(ms.n == g::kTrials);
        CHECK_THAT(ms.mean, WithinRel(g::kMeanSd[r][k][0], 1e-13));
        CHECK_THAT(ms.sd, WithinRel(g::kMeanSd[r][k][1], 1e-12));
      }
    }
  }
  for (auto adjust : {gyrogonio::PAdjust::kNone, gyrogonio::PAdjust::kHolm}) {
    const bool holm = adjust == gyrogonio::PAdjust::kHolm;
    SECTION(std::string("pairwise t-tests, ") + (holm ? "Holm" : "unadjusted")) {
      for (int k = 0; k < 2; ++k) {
        const auto tests = gyrogonio::pairwise_ttests(res, keys, k, adjust);
        REQUIRE(tests.size() == 3);
        std::size_t i = 0;
        for (const auto& c : g::kPairs) {
          if (c.metric != k) continue;
          INFO(keys[c.a] << " - " << keys[c.b] << ", metric " << k);
          CHECK_THAT(tests[i].mean_diff, WithinRel(c.mean_diff, 1e-12));
          CHECK_THAT(tests[i].t, WithinRel(c.t, 1e-10));
          CHECK_THAT(tests[i].p, WithinRel(holm ? c.p_holm : c.p, 1e-9));
          CHECK(tests[i].df == c.df);
          ++i;
        }
      }
    }
    SECTION(std::string("each column's best and the tests against it, ") + (holm ? "Holm" : "unadjusted")) {
      for (const auto& c : g::kVsBest) {
        const auto m = gyrogonio::column_tests(res, keys, c.metric, adjust);
        CHECK(m.best == keys[c.best]);
        REQUIRE(m.vs.count(keys[c.other]) == 1);
        const auto& tt = m.vs.at(keys[c.other]);
        CHECK_THAT(tt.t, WithinRel(c.t, 1e-10));
        CHECK_THAT(tt.p, WithinRel(holm ? c.p_holm : c.p, 1e-9));
        CHECK(gyrogonio::significant(m, keys[c.other], 0.01) == ((holm ? c.p_holm : c.p) < 0.01));
      }
    }
  }
}

TEST_CASE("noise_residuals: Table 5 on a constructed series", "[eval][api]") {
  // The goniometer: a constant knee plus a 20 Hz ripple of amplitude A (the paper's FES pick-up).
  // Its residual above the 2.5 Hz band is the ripple itself: RMS A / sqrt(2) in angle and, through
  // the backward difference, 2 sin(pi f / fs) fs A / sqrt(2) in velocity.
  const double fs = 200.0, f = 20.0, amp = 0.5;
  Constructed c;
  for (int i = 0; i < 4000; ++i) {
    const double t = i / fs;
    c.t.push_back(t);
    c.thigh.push_back(gyrogonio::test::reading<double>(0.0, 0.0));
    c.shank.push_back(gyrogonio::test::reading<double>(30.0, 0.0));
    c.ref.push_back(30.0 + amp * std::sin(2.0 * std::numbers::pi * f * t));
  }
  gyrogonio::EvalTrial v = c.view(fs);
  v.true_knee_deg = {};
  v.true_knee_vel_dps = {};
  const std::vector<double> cut = {0.0, 5.0};
  const auto r = gyrogonio::noise_residuals(v, gyrogonio::Method::B, gyrogonio::KneeParams{}, cut);
  const auto& gonio = r.residual_rms[0][gyrogonio::kNoiseGonio];
  REQUIRE(gonio.size() == 2);
  CHECK_THAT(gonio[0], WithinRel(amp / std::numbers::sqrt2, 0.01));
  const double vel = 2.0 * std::sin(std::numbers::pi * f / fs) * fs * amp / std::numbers::sqrt2;
  CHECK_THAT(r.residual_rms[1][gyrogonio::kNoiseGonio][0], WithinRel(vel, 0.01));
  // A 2nd-order causal low-pass at 5 Hz passes |H(20 Hz)| = 1 / sqrt(1 + (20 / 5)^4) of it (bilinear
  // warping moves this by a few per cent at fs = 200 Hz).
  CHECK_THAT(gonio[1], WithinRel(amp / std::numbers::sqrt2 / std::sqrt(1.0 + 256.0), 0.15));
  // The accelerometer and the gyro integral of a still, exactly read pair: no residual.
  CHECK_THAT(r.residual_rms[0][gyrogonio::kNoiseAccel][0], WithinAbs(0.0, 1e-9));
  CHECK_THAT(r.residual_rms[0][gyrogonio::kNoiseGyro][0], WithinAbs(0.0, 1e-9));
}

namespace {

/// A shipped trial's CSV read into memory (the columns this test needs; strtod, as the tools'
/// reader rounds) with its previous-day nulls.
struct Shipped {
  std::vector<double> t, ref, truth, truth_vel;
  std::vector<ClusterSample<double>> thigh, shank;
  double thigh_null{0.0}, shank_null{0.0};
};

Shipped read_shipped(const std::string& stem) {
  Shipped s;
  std::vector<std::string> names = gyrogonio::test::sensor_columns();
  for (const char* n : {"ref_knee_deg", "true_knee_deg", "true_knee_vel_dps"}) names.emplace_back(n);
  const auto cols = gyrogonio::test::read_columns(stem + ".csv", names);
  REQUIRE(cols);
  const auto& c = *cols;
  std::size_t incomplete = 0;
  for (std::size_t k = 0; k < c[0].size(); ++k) {
    for (const auto& column : c) incomplete += std::isfinite(column[k]) ? 0 : 1;
    s.t.push_back(c[0][k]);
    s.thigh.push_back({c[1][k], c[2][k], c[3][k]});
    s.shank.push_back({c[4][k], c[5][k], c[6][k]});
    s.ref.push_back(c[7][k]);
    s.truth.push_back(c[8][k]);
    s.truth_vel.push_back(c[9][k]);
  }
  REQUIRE(incomplete == 0);  // every row complete
  std::string line;
  std::ifstream nulls(stem + ".nulls.csv");
  std::getline(nulls, line);
  while (std::getline(nulls, line)) {
    const auto comma = line.find(',');
    const double x = std::strtod(line.c_str() + comma + 1, nullptr);
    (line.rfind("thigh", 0) == 0 ? s.thigh_null : s.shank_null) = x;
  }
  return s;
}

}  // namespace

TEST_CASE("a shipped trial through the API: gyrogonio eval's figures", "[eval][api][data]") {
  namespace x = eval_trial_expected;
  const std::string stem = std::string(GYROGONIO_SOURCE_DIR) + "/data/" + x::kStem;
  if (!std::ifstream(stem + ".csv")) SKIP("data/" << x::kStem << ".csv is not present");
  const Shipped s = read_shipped(stem);
  // The nominal rate as the tools take it: 1 / the median time step.
  std::vector<double> dt;
  for (std::size_t i = 1; i < s.t.size(); ++i) dt.push_back(s.t[i] - s.t[i - 1]);
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  gyrogonio::EvalTrial v;
  v.name = x::kStem;
  v.t_s = s.t;
  v.thigh = s.thigh;
  v.shank = s.shank;
  v.ref_knee_deg = s.ref;
  v.true_knee_deg = s.truth;
  v.true_knee_vel_dps = s.truth_vel;
  v.rate_hz = 1.0 / dt[dt.size() / 2];
  v.thigh_previous_null_dps = s.thigh_null;
  v.shank_previous_null_dps = s.shank_null;
  // eval's defaults: methods A-F and acc, cut-offs none,10,5,2.5,1.5,1, the paper's parameters.
  gyrogonio::EvalParams p;
  p.methods = {gyrogonio::Method::A, gyrogonio::Method::B, gyrogonio::Method::C, gyrogonio::Method::D,
               gyrogonio::Method::E, gyrogonio::Method::F, gyrogonio::Method::Acc};
  p.cutoffs_hz = {0.0, 10.0, 5.0, 2.5, 1.5, 1.0};
  for (bool batch : {false, true}) {
    INFO((batch ? "evaluate_trials" : "evaluate_trial"));
    gyrogonio::TrialResult r;
    if (batch) {
      std::vector<gyrogonio::TrialResult> out(1);
      std::vector<std::exception_ptr> err(1);
      gyrogonio::evaluate_trials(std::span<const gyrogonio::EvalTrial>(&v, 1), p, out, err);
      REQUIRE(!err[0]);
      r = out[0];
    } else {
      r = gyrogonio::evaluate_trial(v, p);
    }
    CHECK(r.samples == x::kSamples);
    CHECK(r.rate_hz == x::kRateHz);
    CHECK(r.duration_s == x::kDurationS);
    REQUIRE(r.rows.size() == std::size(x::kRows));
    for (std::size_t i = 0; i < r.rows.size(); ++i) {
      INFO(x::kRows[i].row);
      CHECK(r.rows[i].row == x::kRows[i].row);
      for (int k = 0; k < gyrogonio::kMetricCount; ++k) {
        INFO(gyrogonio::kMetricNames[k]);
        // Equal to the last bit in the default build; a build with FP contraction may differ slightly.
        CHECK_THAT(gyrogonio::metric(r.rows[i], k), WithinRel(x::kRows[i].v[k], 1e-12));
      }
    }
  }
}
