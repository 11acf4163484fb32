// SPDX-License-Identifier: MIT
// The robust method (robust.hpp): each mechanism against analytic truth from chain_sim.hpp.
#include "chain_sim.hpp"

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
namespace rt = gyrogonio::robust_test;

// Every class template compiles in full for both scalars.
template class gyrogonio::RobustSegmentEstimator<float>;
template class gyrogonio::RobustSegmentEstimator<double>;
template class gyrogonio::RobustKneeEstimator<float>;
template class gyrogonio::RobustKneeEstimator<double>;

namespace {

constexpr double kRate = 100.0;

template <class S>
ClusterSample<S> cast(const ClusterSample<double>& s) {
  return {static_cast<S>(s.ax_g), static_cast<S>(s.ay_g), static_cast<S>(s.gz_dps)};
}

/// Still or rotating single segment: tilt(t) in degrees, exact derivative, white noise, offset.
struct SegmentTrial {
  std::vector<double> t, tilt;
  std::vector<ClusterSample<double>> s;
};

template <class Tilt, class Rate>
SegmentTrial segment_trial(double duration_s, Tilt tilt, Rate rate, double offset_dps, double gyro_noise_dps,
                           double accel_noise_g, std::uint64_t seed = 5) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01;
  SegmentTrial tr;
  for (int k = 0; k < static_cast<int>(duration_s * kRate); ++k) {
    const double t = k / kRate, th = rt::rad(tilt(t));
    tr.t.push_back(t);
    tr.tilt.push_back(tilt(t));
    tr.s.push_back({std::cos(th) + accel_noise_g * n01(rng), -std::sin(th) + accel_noise_g * n01(rng),
                    rate(t) + offset_dps + gyro_noise_dps * n01(rng)});
  }
  return tr;
}

struct KneeRun {
  std::vector<double> knee, vel;
  std::vector<std::uint32_t> flags;
  double rms_deg, vel_rms_dps;
};

template <class S = double>
KneeRun run_knee(const rt::Trial& tr, Method m, const KneeParams& kp = {}, const RobustParams& rp = {},
                 double from_s = 1.0) {
  AnyKneeEstimator<S> e(m, kp, kRate, {}, rp);
  KneeRun r;
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    const auto o = e.update(tr.t[i], cast<S>(tr.thigh[i]), cast<S>(tr.shank[i]));
    r.knee.push_back(static_cast<double>(o.knee_deg));
    r.vel.push_back(static_cast<double>(o.knee_vel_dps));
    r.flags.push_back(o.flags);
  }
  r.rms_deg = rt::rms(r.knee, tr.knee_deg, tr.t, from_s);
  r.vel_rms_dps = rt::rms(r.vel, tr.knee_vel_dps, tr.t, from_s);
  return r;
}

KneeParams ranges(double gyro_dps, double accel_g = std::numeric_limits<double>::infinity()) {
  KneeParams kp;
  kp.thigh.gyro_range_dps = kp.shank.gyro_range_dps = gyro_dps;
  kp.thigh.accel_range_g = kp.shank.accel_range_g = accel_g;
  return kp;
}

ChainGeometry geometry_of(const rt::Body& b) {
  return {b.thigh_m, b.shank_m, b.thigh_cluster_m, b.thigh_offset_m, b.shank_cluster_m, b.shank_offset_m};
}

}  // namespace

TEST_CASE("robust is a method everywhere a method is chosen", "[robust][methods]") {
  CHECK(parse_method("robust") == Method::Robust);
  CHECK(parse_method("ROBUST") == Method::Robust);
  CHECK(method_name(Method::Robust) == "robust");
  CHECK(kEveryMethod.back() == Method::Robust);
  for (Method m : kAllMethods) CHECK(m != Method::Robust);  // the paper's tables stay the paper's
  CHECK_THROWS_WITH(parse_method("robustly"), Catch::Matchers::ContainsSubstring("robust"));
  AnyKneeEstimator<double> e(Method::Robust, KneeParams{}, kRate);
  CHECK(e.method() == Method::Robust);
  CHECK(std::holds_alternative<RobustKneeEstimator<double>>(e.variant()));
}

TEST_CASE("robust parameters are validated with their name and range", "[robust][params]") {
  using Catch::Matchers::ContainsSubstring;
  RobustParams p;
  CHECK_NOTHROW(p.validate(kRate));
  p.tau_motion_s = 0.0;
  CHECK_THROWS_WITH(p.validate(kRate), ContainsSubstring("robust.tau_motion_s") && ContainsSubstring("<="));
  p = {};
  p.rest_noise_factor = 0.5;
  CHECK_THROWS_WITH((RobustKneeEstimator<float>(KneeParams{}, kRate, p)), ContainsSubstring("rest_noise_factor"));
  p = {};
  p.rest_window_s = 0.01;  // one sample: a window needs three
  CHECK_THROWS_WITH(p.validate(kRate), ContainsSubstring("rest_window_s"));
  p = {};
  p.angular_accel_lowpass_hz = 60.0;
  CHECK_THROWS_WITH(p.validate(kRate), ContainsSubstring("angular_accel_lowpass_hz") && ContainsSubstring("50"));
  p = {};
  p.chain = static_cast<ChainModel>(7);
  CHECK_THROWS_WITH(p.validate(kRate), ContainsSubstring("chain"));
  p = {};
  p.geometry.shank_length_m = -0.4;
  CHECK_THROWS_WITH(p.validate(kRate), ContainsSubstring("geometry.shank_length_m"));
  KneeParams kp;
  kp.shank.gyro_range_dps = -1.0;
  CHECK_THROWS_WITH((RobustKneeEstimator<double>(kp, kRate)), ContainsSubstring("gyro_range_dps"));
}

TEMPLATE_TEST_CASE("a still segment: initial tilt, null, noise and rest", "[robust][rest]", float, double) {
  const auto tr = segment_trial(6.0, [](double) { return 30.0; }, [](double) { return 0.0; }, 1.3, 0.5, 0.003);
  RobustSegmentEstimator<TestType> e(RobustParams{}, kRate);
  std::vector<SegmentOutput<TestType>> out;
  for (std::size_t i = 0; i < tr.t.size(); ++i) out.push_back(e.update(tr.t[i], cast<TestType>(tr.s[i])));
  CHECK((out.front().flags & kInitialising) != 0);
  CHECK((out[150].flags & kInitialising) == 0);
  // rest needs a full window after initialisation (1 s + 1 s) and then holds
  CHECK((out[150].flags & kAtRest) == 0);
  for (std::size_t i = 220; i < out.size(); ++i) REQUIRE((out[i].flags & kAtRest) != 0);
  CHECK(static_cast<double>(out.back().tilt_deg) == Catch::Approx(30.0).margin(0.1));
  CHECK(static_cast<double>(out.back().null_dps) == Catch::Approx(1.3).margin(0.1));
  // the measured noise is the simulated noise
  CHECK(e.gyro_noise_dps() == Catch::Approx(0.5).epsilon(0.15));
  CHECK(e.accel_noise_g() == Catch::Approx(0.003 * std::sqrt(2.0)).epsilon(0.15));
  CHECK((out.back().flags & kUncertain) == 0);
}

TEST_CASE("rest detection uses gyro and accelerometer, scaled to the measured noise", "[robust][rest]") {
  auto rest_fraction = [](const SegmentTrial& tr, double from_s) {
    RobustSegmentEstimator<double> e(RobustParams{}, kRate);
    int rest = 0, n = 0;
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
      const auto o = e.update(tr.t[i], tr.s[i]);
      if (tr.t[i] < from_s) continue;
      ++n;
      rest += (o.flags & kAtRest) ? 1 : 0;
    }
    return static_cast<double>(rest) / n;
  };
  SECTION("noisy sensors at rest: still detected (the paper's fixed 0.1° test is not)") {
    // accelerometer tilt SD ≈ 0.7°, seven times the paper's σ
    const auto tr = segment_trial(20.0, [](double) { return -10.0; }, [](double) { return 0.0; }, 0.4, 2.0, 0.012);
    CHECK(rest_fraction(tr, 3.0) > 0.95);
    SegmentEstimator<double, AutoNuller, AutoResetter> f(SegmentParams{}, kRate);
    int nulls = 0;
    for (std::size_t i = 0; i < tr.t.size(); ++i) nulls += (f.update(tr.t[i], tr.s[i]).flags & kNullUpdated) ? 1 : 0;
    CHECK(nulls == 0);
  }
  SECTION("a slow rotation the gyro SD alone would call rest is not rest") {
    // 1 s windows of a 3 °/s rotation: gyro SD is pure noise, but the accelerometer moves 3°
    const auto tr = segment_trial(
        20.0, [](double t) { return t < 2.0 ? 0.0 : 3.0 * (t - 2.0); }, [](double t) { return t < 2.0 ? 0.0 : 3.0; },
        0.4, 0.5, 0.003);
    CHECK(rest_fraction(tr, 4.0) == 0.0);
  }
  SECTION("the gyro alone: a shaking segment whose accelerometer tilt is constant is not at rest") {
    std::mt19937_64 rng(2);
    std::normal_distribution<double> n01;
    SegmentTrial tr = segment_trial(12.0, [](double) { return 5.0; }, [](double) { return 0.0; }, 0.4, 0.5, 0.003);
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
      if (tr.t[i] > 3.0) tr.s[i].gz_dps += 8.0 * std::sin(2 * rt::kPi * 7.0 * tr.t[i]);  // 7 Hz tremor, ±0.18°
    }
    CHECK(rest_fraction(tr, 4.5) == 0.0);
  }
  SECTION("postural sway is not bias: the null is the gyro mean minus the accelerometer's slope") {
    const double bias = 1.0;
    const auto tr = segment_trial(
        60.0, [](double t) { return 2.0 + 0.4 * std::sin(2 * rt::kPi * 0.25 * t); },
        [](double t) { return 0.4 * 2 * rt::kPi * 0.25 * std::cos(2 * rt::kPi * 0.25 * t); }, bias, 0.5, 0.003);
    RobustSegmentEstimator<double> e(RobustParams{}, kRate);
    double worst = 0.0;
    int rest = 0;
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
      const auto o = e.update(tr.t[i], tr.s[i]);
      if (tr.t[i] > 20.0) worst = std::max(worst, std::abs(o.null_dps - bias));
      rest += (o.flags & kAtRest) ? 1 : 0;
    }
    CHECK(rest > static_cast<int>(tr.t.size()) / 2);  // sway of 0.4° counts as rest
    CHECK(worst < 0.15);                               // the sway's own rate (±0.63 °/s) is not taken for bias
  }
}

TEST_CASE("the null stays within its bound of the last trusted null", "[robust][bound]") {
  RobustParams p;
  p.bias_bound_dps = 1.0;
  SECTION("a jump in gyro output at rest beyond the bound is not followed") {
    const auto tr = segment_trial(
        30.0, [](double) { return 0.0; }, [](double) { return 0.0; }, 0.5, 0.5, 0.003);
    RobustSegmentEstimator<double> e(p, kRate);
    double max_null = -1e9;
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
      ClusterSample<double> s = tr.s[i];
      if (tr.t[i] > 10.0) s.gz_dps += 3.0;  // e.g. a slow rotation the accelerometer cannot see
      const auto o = e.update(tr.t[i], s);
      max_null = std::max(max_null, o.null_dps);
      if (tr.t[i] > 12.0) REQUIRE((o.flags & kAtRest) == 0);  // outside the bound: not rest
    }
    CHECK(e.trusted_null_dps() == Catch::Approx(0.5).margin(0.1));
    CHECK(max_null <= e.trusted_null_dps() + p.bias_bound_dps + 1e-12);
  }
  SECTION("a change within the bound is followed") {
    const auto tr = segment_trial(30.0, [](double) { return 0.0; }, [](double) { return 0.0; }, 0.5, 0.5, 0.003);
    RobustSegmentEstimator<double> e(p, kRate);
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
      ClusterSample<double> s = tr.s[i];
      if (tr.t[i] > 10.0) s.gz_dps += 0.6;
      e.update(tr.t[i], s);
    }
    CHECK(e.null_dps() == Catch::Approx(1.1).margin(0.1));
    CHECK(e.trusted_null_dps() == Catch::Approx(1.1).margin(0.1));  // a long rest re-centres the bound
  }
}

TEST_CASE("slow bias tracking during motion follows a drifting gyro", "[robust][bias]") {
  // Five minutes of continuous swinging (never still) while both gyros drift 1 °/s per minute.
  rt::Errors err;
  err.drift_dps_per_min = 1.0;
  const rt::Trial tr = rt::simulate(rt::pendulum(20, 0.75, 300), rt::Body{}, err, kRate, 11);
  RobustParams on, off;
  on.bias_motion_tau_s = 60.0;
  off.bias_motion_tau_s = 0.0;
  const KneeRun a = run_knee(tr, Method::Robust, {}, on), b = run_knee(tr, Method::Robust, {}, off);
  CAPTURE(a.rms_deg, b.rms_deg);
  CHECK(a.rms_deg < 0.7 * b.rms_deg);
  // and the null really tracked: the drift reached 5 °/s (beyond the bound) only by re-trusting at the end
  RobustKneeEstimator<double> e(KneeParams{}, kRate, on);
  for (std::size_t i = 0; i < tr.t.size() / 2; ++i) e.update(tr.t[i], tr.thigh[i], tr.shank[i]);
  const double true_thigh_bias = err.thigh_bias_dps + err.drift_dps_per_min * tr.t[tr.t.size() / 2] / 60.0;
  CHECK(e.thigh().null_dps() == Catch::Approx(std::min(true_thigh_bias, e.thigh().trusted_null_dps() + 1.5)).margin(0.5));
}

TEST_CASE("chain compensation: the model's kinematic specific force is the chain's", "[robust][compensation]") {
  // Noise-free sensors; the library's cluster-axis formulas against the generator's world-frame ones.
  rt::Errors ideal;
  ideal.gyro_noise_dps = ideal.accel_noise_g = ideal.thigh_bias_dps = ideal.shank_bias_dps = 0.0;
  const rt::Body body;
  for (const auto& [motion, model] : {std::pair{rt::walking(0.9, 12), ChainModel::kHipFixed},
                                      std::pair{rt::sit_stand(1), ChainModel::kAnkleFixed}}) {
    const rt::Trial tr = rt::simulate(motion, body, ideal, 10000.0, 1);
    double worst = 0.0;
    for (std::size_t i = 1; i + 1 < tr.t.size(); ++i) {
      const double dt = tr.t[i + 1] - tr.t[i - 1];
      const double wt = rt::rad(tr.thigh[i].gz_dps), ws = rt::rad(tr.shank[i].gz_dps);
      const double at = rt::rad(tr.thigh[i + 1].gz_dps - tr.thigh[i - 1].gz_dps) / dt;
      const double as = rt::rad(tr.shank[i + 1].gz_dps - tr.shank[i - 1].gz_dps) / dt;
      const auto k = detail::chain_kinematics(model, geometry_of(body), wt, at, ws, as, rt::rad(tr.knee_deg[i]));
      const double th = rt::rad(tr.thigh_deg[i]), sh = rt::rad(tr.shank_deg[i]);
      worst = std::max({worst, std::abs(tr.thigh[i].ax_g - std::cos(th) - k.thigh_x_g),
                        std::abs(tr.thigh[i].ay_g + std::sin(th) - k.thigh_y_g),
                        std::abs(tr.shank[i].ax_g - std::cos(sh) - k.shank_x_g),
                        std::abs(tr.shank[i].ay_g + std::sin(sh) - k.shank_y_g)});
    }
    CHECK(worst < 5e-5);  // g; central differences at 10 kHz (the error falls with the step: it is theirs)
  }
  SECTION("a wrong model is detectably wrong (the test can fail)") {
    const rt::Trial tr = rt::simulate(rt::walking(0.9, 12), body, ideal, 1000.0, 1);
    double worst = 0.0;
    for (std::size_t i = 1; i + 1 < tr.t.size(); i += 10) {
      const double dt = tr.t[i + 1] - tr.t[i - 1];
      const auto k = detail::chain_kinematics(
          ChainModel::kAnkleFixed, geometry_of(body), rt::rad(tr.thigh[i].gz_dps),
          rt::rad(tr.thigh[i + 1].gz_dps - tr.thigh[i - 1].gz_dps) / dt, rt::rad(tr.shank[i].gz_dps),
          rt::rad(tr.shank[i + 1].gz_dps - tr.shank[i - 1].gz_dps) / dt, rt::rad(tr.knee_deg[i]));
      worst = std::max(worst, std::abs(tr.shank[i].ay_g + std::sin(rt::rad(tr.shank_deg[i])) - k.shank_y_g));
    }
    CHECK(worst > 0.05);
  }
}

TEST_CASE("chain compensation lowers the error of continuous motion", "[robust][compensation]") {
  const rt::Body body;
  for (const auto& [name, motion] : {std::pair{"pendulum", rt::pendulum()}, std::pair{"walking", rt::walking()}}) {
    CAPTURE(name);
    const rt::Trial tr = rt::simulate(motion, body, rt::Errors{}, kRate, 7);
    RobustParams none, hip;
    none.chain = ChainModel::kNone;
    hip.chain = ChainModel::kHipFixed;
    hip.geometry = geometry_of(body);
    const double e_none = run_knee(tr, Method::Robust, {}, none).rms_deg;
    const double e_hip = run_knee(tr, Method::Robust, {}, hip).rms_deg;
    CAPTURE(e_none, e_hip);
    CHECK(e_hip < 0.8 * e_none);
    CHECK(e_hip < 1.0);
  }
}

TEST_CASE("cluster distances can be estimated from a recording", "[robust][compensation]") {
  rt::Body body;  // thigh cluster 0.20 m above the knee, shank cluster 0.20 m above the ankle, offsets 4 and 3 cm
  rt::Errors err;
  err.thigh_bias_dps = err.shank_bias_dps = 0.0;
  const rt::Trial tr = rt::simulate(rt::walking(0.9, 30), body, err, kRate, 4);
  std::vector<ChainFitSample> x;
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    x.push_back({tr.t[i], tr.thigh[i].ax_g, tr.thigh[i].ay_g, tr.thigh[i].gz_dps, tr.shank[i].ax_g, tr.shank[i].ay_g,
                 tr.shank[i].gz_dps, tr.thigh_deg[i], tr.shank_deg[i]});
  }
  ChainGeometry start;  // default: 0.45, 0.43, clusters 0.20, offsets 0
  start.thigh_length_m = 0.40;
  const ChainGeometry g = fit_chain_geometry(ChainModel::kHipFixed, x, start);
  CHECK(g.thigh_length_m == Catch::Approx(body.thigh_m).margin(0.02));
  CHECK(g.thigh_cluster_m == Catch::Approx(body.thigh_cluster_m).margin(0.02));
  CHECK(g.thigh_offset_m == Catch::Approx(body.thigh_offset_m).margin(0.01));
  CHECK(g.shank_length_m - g.shank_cluster_m == Catch::Approx(body.shank_m - body.shank_cluster_m).margin(0.02));
  CHECK(g.shank_offset_m == Catch::Approx(body.shank_offset_m).margin(0.01));
  // a still recording cannot be fitted
  std::vector<ChainFitSample> still(x.begin(), x.begin() + 250);
  CHECK_THROWS_AS(fit_chain_geometry(ChainModel::kHipFixed, still), std::invalid_argument);
  const ChainFit all = fit_chain(ChainModel::kHipFixed, x, start);
  CHECK((all.thigh_length && all.thigh_cluster && all.thigh_offset && all.shank_cluster && all.shank_offset));
  CHECK_FALSE(all.shank_length);  // not observable with the hip fixed
}

TEST_CASE("a segment that does not move keeps its distances, the other's are fitted", "[robust][compensation]") {
  rt::Body body;
  rt::Errors err;
  err.thigh_bias_dps = err.shank_bias_dps = 0.0;
  const rt::Trial tr = rt::simulate(rt::pendulum(), body, err, kRate, 4);  // seated: thigh still, shank swinging
  std::vector<ChainFitSample> x;
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    x.push_back({tr.t[i], tr.thigh[i].ax_g, tr.thigh[i].ay_g, tr.thigh[i].gz_dps, tr.shank[i].ax_g, tr.shank[i].ay_g,
                 tr.shank[i].gz_dps, tr.thigh_deg[i], tr.shank_deg[i]});
  }
  ChainGeometry start;
  start.thigh_length_m = 0.40;  // wrong, and it must stay as given
  start.thigh_offset_m = -0.02;
  const ChainFit f = fit_chain(ChainModel::kHipFixed, x, start);
  CHECK(f.thigh_moving < 100);
  CHECK(f.shank_moving >= 100);
  CHECK_FALSE((f.thigh_length || f.thigh_cluster || f.thigh_offset));
  CHECK(f.geometry.thigh_length_m == start.thigh_length_m);
  CHECK(f.geometry.thigh_cluster_m == start.thigh_cluster_m);
  CHECK(f.geometry.thigh_offset_m == start.thigh_offset_m);
  CHECK((f.shank_cluster && f.shank_offset));
  CHECK(f.geometry.shank_length_m - f.geometry.shank_cluster_m ==
        Catch::Approx(body.shank_m - body.shank_cluster_m).margin(0.02));
  CHECK(f.geometry.shank_offset_m == Catch::Approx(body.shank_offset_m).margin(0.01));
}

TEMPLATE_TEST_CASE("gyro saturation: flagged, nulling suspended, uncertain until re-converged", "[robust][saturation]",
                   float, double) {
  rt::Errors err;
  err.gyro_range_dps = 100.0;
  err.gyro_lsb_dps = 100.0 / 2048;  // a 12-bit converter: the top code is one lsb below full scale
  const rt::Trial tr = rt::simulate(rt::pendulum(35, 0.75, 30), rt::Body{}, err, kRate, 9);  // peaks ≈ 190 °/s
  AnyKneeEstimator<TestType> e(Method::Robust, ranges(100.0), kRate);
  const RobustParams p;
  double last_sat_t = -1.0, null_at_sat = 0.0;
  int sat = 0, sat_not_uncertain = 0, null_moved_while_sat = 0, uncertain_late = 0;
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    const auto o = e.update(tr.t[i], cast<TestType>(tr.thigh[i]), cast<TestType>(tr.shank[i]));
    const std::uint32_t sf = o.flags >> kShankShift;
    if (sf & kGyroSaturated) {
      if (last_sat_t < tr.t[i] - 0.011) null_at_sat = static_cast<double>(o.shank.null_dps);
      ++sat;
      sat_not_uncertain += (sf & kUncertain) ? 0 : 1;
      null_moved_while_sat += static_cast<double>(o.shank.null_dps) != null_at_sat ? 1 : 0;
      last_sat_t = tr.t[i];
    } else if (last_sat_t > 0 && tr.t[i] > last_sat_t + p.reconverge_s + 0.011) {
      uncertain_late += (sf & kUncertain) ? 1 : 0;
    } else if (last_sat_t > 0 && tr.t[i] < last_sat_t + p.reconverge_s - 0.011) {
      REQUIRE((sf & kUncertain) != 0);
    }
    if (tr.t[i] > last_sat_t + p.reconverge_s + 0.02 && last_sat_t > 0) CHECK((o.flags & kUncertain) == 0);
  }
  CHECK(sat > 100);
  CHECK(sat_not_uncertain == 0);
  CHECK(null_moved_while_sat == 0);
  CHECK(uncertain_late == 0);
}

TEST_CASE("bridging the clipped gyro recovers most of the lost angle", "[robust][saturation]") {
  rt::Errors err;
  err.gyro_range_dps = 100.0;
  for (const auto& motion : {rt::pendulum(35, 0.75, 30), rt::walking()}) {
    const rt::Trial tr = rt::simulate(motion, rt::Body{}, err, kRate, 9);
    RobustParams bridge, clip;
    clip.bridge_clipped_gyro = false;
    const KneeRun a = run_knee(tr, Method::Robust, ranges(100.0), bridge);
    const KneeRun b = run_knee(tr, Method::Robust, ranges(100.0), clip);
    CAPTURE(a.rms_deg, b.rms_deg, a.vel_rms_dps, b.vel_rms_dps);
    CHECK(a.rms_deg < 0.6 * b.rms_deg);
    CHECK(a.vel_rms_dps < b.vel_rms_dps);
  }
}

TEST_CASE("clipped accelerometer samples are not trusted", "[robust][saturation]") {
  const auto tr = segment_trial(10.0, [](double) { return 20.0; }, [](double) { return 0.0; }, 0.0, 0.2, 0.002);
  RobustLimits lim;
  lim.accel_range_g = 2.0;
  RobustSegmentEstimator<double> e(RobustParams{}, kRate, lim);
  int flagged = 0, clipped = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    ClusterSample<double> s = tr.s[i];
    if (tr.t[i] > 4.0 && tr.t[i] < 6.0 && i % 2 == 0) {
      s.ay_g = 2.0;  // impacts clipping one axis
      ++clipped;
    }
    const auto o = e.update(tr.t[i], s);
    flagged += (o.flags & kAccelSaturated) ? 1 : 0;
    if (tr.t[i] > 3.0) worst = std::max(worst, std::abs(o.tilt_deg - 20.0));
  }
  CHECK(clipped > 90);
  CHECK(flagged == clipped);
  CHECK(worst < 0.3);
}

TEST_CASE("static-pose alignment removes each cluster's mounting offset", "[robust][alignment]") {
  // Standing straight for 3 s (thigh and shank vertical), then sitting down and standing up.
  rt::Motion m;
  m.fixed = rt::Fixed::kAnkle;
  m.thigh.step(3, 2.4, -88).step(10, 2.2, 88);
  m.shank.step(3, 2.4, 6).step(10, 2.2, -6);
  m.duration_s = 16;
  rt::Errors err;
  err.thigh_misalign_deg = 4.0;
  err.shank_misalign_deg = -3.0;
  const rt::Trial tr = rt::simulate(m, rt::Body{}, err, kRate, 2);
  RobustParams plain, aligned;
  aligned.align_at_start = true;  // knee 0°, shank vertical
  const KneeRun a = run_knee(tr, Method::Robust, {}, plain), b = run_knee(tr, Method::Robust, {}, aligned);
  CAPTURE(a.rms_deg, b.rms_deg);
  CHECK(a.rms_deg > 5.0);  // the 7° between the clusters' mountings
  CHECK(b.rms_deg < 1.0);
  SECTION("a stated sitting angle, later in the trial") {
    RobustKneeEstimator<double> e(KneeParams{}, kRate);
    double err_after = 0.0;
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
      const auto o = e.update(tr.t[i], tr.thigh[i], tr.shank[i]);
      if (std::abs(tr.t[i] - 9.0) < 1e-9) e.align(94.0, 6.0);  // sitting: knee 94°, shank 6°
      if (tr.t[i] > 9.0 && tr.t[i] < 9.5) err_after = std::max(err_after, std::abs(o.knee_deg - tr.knee_deg[i]));
    }
    CHECK(e.thigh().offset_deg() == Catch::Approx(4.0).margin(0.3));  // axes turned by δ read tilt + δ
    CHECK(e.shank().offset_deg() == Catch::Approx(-3.0).margin(0.3));
    CHECK(err_after < 0.5);
  }
}

TEST_CASE("time faults: dropped, gaps flagged uncertain", "[robust][time]") {
  const auto tr = segment_trial(6.0, [](double) { return 10.0; }, [](double) { return 0.0; }, 0.3, 0.3, 0.002);
  RobustSegmentEstimator<double> e(RobustParams{}, kRate);
  for (std::size_t i = 0; i < 300; ++i) e.update(tr.t[i], tr.s[i]);
  const auto same = e.update(tr.t[299], tr.s[300]);
  CHECK((same.flags & kTimeNonIncreasing) != 0);
  const auto nan_t = e.update(std::nan(""), tr.s[300]);
  CHECK((nan_t.flags & kTimeNonIncreasing) != 0);
  const auto gap = e.update(tr.t[299] + 2.0, tr.s[300]);
  CHECK((gap.flags & kTimeGap) != 0);
  CHECK((gap.flags & kUncertain) != 0);
  CHECK((gap.flags & kAtRest) == 0);
  ClusterSample<double> bad = tr.s[301];
  bad.gz_dps = std::numeric_limits<double>::quiet_NaN();
  const auto nan_in = e.update(tr.t[299] + 2.01, bad);
  CHECK((nan_in.flags & kInputNonFinite) != 0);
  CHECK(std::isfinite(nan_in.tilt_deg));
  CHECK(nan_in.tilt_deg == Catch::Approx(10.0).margin(0.3));
}

TEST_CASE("float and double agree", "[robust][scalar]") {
  rt::Errors err;
  err.gyro_range_dps = 100.0;
  const rt::Trial tr = rt::simulate(rt::walking(0.9, 20), rt::Body{}, err, kRate, 5);
  const KneeRun f = run_knee<float>(tr, Method::Robust, ranges(100.0));
  const KneeRun d = run_knee<double>(tr, Method::Robust, ranges(100.0));
  double worst = 0.0;
  for (std::size_t i = 0; i < f.knee.size(); ++i) worst = std::max(worst, std::abs(f.knee[i] - d.knee[i]));
  CHECK(worst < 0.05);  // inputs rounded to float; state is double in both
}

TEST_CASE("robust against the paper's methods on trials where they are known to fail", "[robust][compare]") {
  rt::Errors err;  // bias, noise, 3 % scale error, drift
  err.gyro_scale_error = 0.03;
  err.drift_dps_per_min = 0.2;
  for (const auto& [name, motion, margin] :
       {std::tuple{"pendulum", rt::pendulum(), 0.5}, std::tuple{"walking", rt::walking(), 0.5}}) {
    CAPTURE(name);
    const rt::Trial tr = rt::simulate(motion, rt::Body{}, err, kRate, 7);
    const double robust = run_knee(tr, Method::Robust).rms_deg;
    double best_paper = 1e9;
    for (Method m : kAllMethods) best_paper = std::min(best_paper, run_knee(tr, m).rms_deg);
    CAPTURE(robust, best_paper);
    CHECK(robust < margin * best_paper);
  }
  SECTION("sit-stand-sit, the paper's own case: no worse than method F") {
    const rt::Trial tr = rt::simulate(rt::sit_stand(3), rt::Body{}, err, kRate, 7);
    const double robust = run_knee(tr, Method::Robust).rms_deg, f = run_knee(tr, Method::F).rms_deg;
    CAPTURE(robust, f);
    CHECK(robust <= f * 1.05);
  }
}
