// SPDX-License-Identifier: MIT
// The 3-D inclination estimator (include/gyrogonio/inclination.hpp) against analytic truth:
// static tilts, a pure rotation about a known axis, a constant gyro bias, a start in motion,
// input and time faults, float against double, state round trips and parameter validation.
#include "sim6.hpp"

#include "gyrogonio/inclination.hpp"

#include <catch2/catch_template_test_macros.hpp>
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

using namespace gyrogonio;
using six_axis_test::angle_deg;
using six_axis_test::SimSpec;
using six_axis_test::SimTrial;

template class gyrogonio::InclinationEstimator<float>;
template class gyrogonio::InclinationEstimator<double>;

namespace {

template <class Scalar>
ImuSample<Scalar> sample(const std::array<double, 6>& s) {
  return {Scalar(s[0]), Scalar(s[1]), Scalar(s[2]), Scalar(s[3]), Scalar(s[4]), Scalar(s[5])};
}

template <class Scalar>
std::array<double, 3> up_of(const InclinationOutput<Scalar>& o) {
  return {double(o.up[0]), double(o.up[1]), double(o.up[2])};
}

/// Largest up error (degrees) after t_from, and the outputs.
template <class Scalar>
double max_error_after(const SimTrial& tr, const InclinationParams& p, double t_from,
                       std::vector<InclinationOutput<Scalar>>* outs = nullptr) {
  InclinationEstimator<Scalar> e(p, 1.0 / (tr.t[1] - tr.t[0]));
  double worst = 0;
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    const auto o = e.update(tr.t[i], sample<Scalar>(tr.imu[i]));
    if (outs) outs->push_back(o);
    if (tr.t[i] >= t_from) worst = std::max(worst, angle_deg(up_of(o), tr.up[i]));
  }
  return worst;
}

gyrogonio::detail::Quat random_quat(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  return gyrogonio::detail::quat_normalised({n(rng), n(rng), n(rng), n(rng)});
}

/// Varied 3-D rotation: every sensor axis spends time horizontal.
gyrogonio::detail::Vec3 tumbling(double t) {
  return {60 * std::sin(0.9 * t), 45 * std::sin(0.61 * t + 1), 50 * std::sin(0.37 * t + 2)};
}

}  // namespace

TEMPLATE_TEST_CASE("inclination: static tilts at any orientation", "[six_axis]", float, double) {
  std::mt19937 rng(42);
  for (int k = 0; k < 20; ++k) {
    SimSpec s;
    s.duration_s = 5;
    s.q0 = random_quat(rng);
    s.omega_dps = [](double) { return gyrogonio::detail::Vec3{}; };
    const SimTrial tr = simulate6(s);
    std::vector<InclinationOutput<TestType>> outs;
    // The first sample already snaps to the accelerometer: no still start is needed, none is assumed.
    CHECK(max_error_after<TestType>(tr, InclinationParams{}, 0.0, &outs) < 1e-3);
    const auto& last = outs.back();
    CHECK(std::abs(double(last.tilt_deg) - std::acos(tr.up.back()[0]) * 180 / 3.14159265358979323846) < 1e-3);
    CHECK(std::abs(double(last.sagittal_tilt_deg) -
                   std::atan2(-tr.up.back()[1], tr.up.back()[0]) * 180 / 3.14159265358979323846) < 1e-3);
    const double n = std::sqrt(double(last.up[0]) * last.up[0] + double(last.up[1]) * last.up[1] +
                               double(last.up[2]) * last.up[2]);
    CHECK(std::abs(n - 1.0) < 1e-5);
    CHECK((last.flags & kAtRest) != 0);  // rest_min_s = 1.5 s of stillness
  }
}

TEMPLATE_TEST_CASE("inclination: pure rotation about a known axis", "[six_axis]", float, double) {
  SECTION("about sensor x, horizontal at the start: the up vector turns in the y-z plane") {
    SimSpec s;
    s.duration_s = 30;
    // at rest for 2 s, then 90 °/s about x, reached smoothly over 1 s (a sampled gyro cannot show a step)
    auto angle = [](double t) {  // rotation angle so far, degrees
      if (t < 2) return 0.0;
      if (t < 3) return 90.0 * (t - 2 - std::sin(3.14159265358979323846 * (t - 2)) / 3.14159265358979323846) / 2.0;
      return 45.0 + 90.0 * (t - 3);
    };
    s.omega_dps = [](double t) {
      const double w = t < 2 ? 0.0 : (t < 3 ? 45.0 * (1 - std::cos(3.14159265358979323846 * (t - 2))) : 90.0);
      return gyrogonio::detail::Vec3{w, 0, 0};
    };
    const SimTrial tr = simulate6(s);
    // Analytic: the up vector in sensor axes is (0, sin φ, cos φ) with φ = the angle turned.
    for (std::size_t i = 0; i < tr.t.size(); i += 500) {
      const double phi = angle(tr.t[i]) * 3.14159265358979323846 / 180.0;
      CHECK(std::abs(tr.up[i][0]) < 1e-9);
      CHECK(std::abs(tr.up[i][1] - std::sin(phi)) < 1e-6);
      CHECK(std::abs(tr.up[i][2] - std::cos(phi)) < 1e-6);
    }
    CHECK(max_error_after<TestType>(tr, InclinationParams{}, 0.0) < 0.05);
  }
  SECTION("about the vertical: the inclination never changes") {
    SimSpec s;
    s.duration_s = 30;
    s.q0 = gyrogonio::detail::quat_from_rotvec({0.4, -0.3, 0});
    // the vertical in sensor axes is the initial up
    const auto r = gyrogonio::detail::quat_matrix(s.q0);
    const gyrogonio::detail::Vec3 v{r[6], r[7], r[8]};
    s.omega_dps = [v](double t) {
      const double w = 200 * std::sin(t);
      return gyrogonio::detail::Vec3{w * v[0], w * v[1], w * v[2]};
    };
    const SimTrial tr = simulate6(s);
    CHECK(angle_deg(tr.up.front(), tr.up.back()) < 1e-6);
    CHECK(max_error_after<TestType>(tr, InclinationParams{}, 0.0) < 0.05);
  }
}

TEMPLATE_TEST_CASE("inclination: a constant gyro bias is estimated on three axes", "[six_axis]", float, double) {
  const gyrogonio::detail::Vec3 bias{0.8, -0.5, 0.3};
  SECTION("at rest, from the rest detector") {
    SimSpec s;
    s.duration_s = 20;
    s.q0 = gyrogonio::detail::quat_from_rotvec({0.3, 0.2, 0.1});
    s.omega_dps = [](double) { return gyrogonio::detail::Vec3{}; };
    s.bias_dps = bias;
    std::vector<InclinationOutput<TestType>> outs;
    const SimTrial tr = simulate6(s);
    // before the rest is detected (1.5 s) the bias integrates; once it is estimated the error goes
    CHECK(max_error_after<TestType>(tr, InclinationParams{}, 15.0, &outs) < 0.05);
    CHECK(angle_deg(up_of(outs[300]), tr.up[300]) > 0.5);
    for (int i = 0; i < 3; ++i) CHECK(std::abs(double(outs.back().bias_dps[i]) - bias[i]) < 0.005);
    CHECK(std::abs(double(outs.back().rate_dps[0])) < 0.005);
  }
  SECTION("in motion only (no rest), from the correction") {
    SimSpec s;
    s.duration_s = 240;
    s.omega_dps = tumbling;
    s.bias_dps = bias;
    std::vector<InclinationOutput<TestType>> outs;
    const SimTrial tr = simulate6(s);
    const double worst_late = max_error_after<TestType>(tr, InclinationParams{}, 120.0, &outs);
    for (const auto& o : outs) CHECK((o.flags & kAtRest) == 0);
    for (int i = 0; i < 3; ++i) CHECK(std::abs(double(outs.back().bias_dps[i]) - bias[i]) < 0.05);
    // Without bias estimation the same motion is worse: the estimate is what removes the error.
    InclinationParams off;
    off.bias_motion_tau_s = 0;
    const double worst_off = max_error_after<TestType>(tr, off, 120.0);
    CAPTURE(worst_late, worst_off);
    CHECK(worst_late < 0.2);
    CHECK(worst_off > 5 * worst_late);
  }
}

TEMPLATE_TEST_CASE("inclination: start in motion with linear acceleration", "[six_axis]", float, double) {
  SimSpec s;
  s.duration_s = 60;
  s.q0 = gyrogonio::detail::quat_from_rotvec({1.0, -0.5, 0.2});
  s.omega_dps = tumbling;
  // 0.2–0.3 g of horizontal and vertical shaking near 1 Hz (a few cm), zero mean over each period
  s.accel_world_g = [](double t) {
    return gyrogonio::detail::Vec3{0.3 * std::sin(6.3 * t), 0.2 * std::cos(8.2 * t), 0.2 * std::sin(5.0 * t)};
  };
  const SimTrial tr = simulate6(s);
  std::vector<InclinationOutput<TestType>> outs;
  const double late = max_error_after<TestType>(tr, InclinationParams{}, 15.0, &outs);
  CAPTURE(late);
  CHECK(late < 0.5);
  // the specific force alone is far off (the bar this beats)
  double acc_worst = 0;
  for (std::size_t i = 0; i < tr.t.size(); ++i)
    acc_worst = std::max(acc_worst, angle_deg({tr.imu[i][0], tr.imu[i][1], tr.imu[i][2]}, tr.up[i]));
  CHECK(acc_worst > 10.0);
  CHECK((outs.front().flags & kInitialising) != 0);
  CHECK((outs.front().flags & kUncertain) != 0);
  CHECK((outs.back().flags & (kInitialising | kUncertain)) == 0);
}

TEMPLATE_TEST_CASE("inclination: NaN, saturation and time faults keep outputs finite", "[six_axis]", float,
                   double) {
  SimSpec s;
  s.duration_s = 40;
  s.omega_dps = tumbling;
  const SimTrial tr = simulate6(s);
  InclinationParams p;
  p.gyro_range_dps = 55;
  p.accel_range_g = 2;
  InclinationEstimator<TestType> e(p, 200.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::uint32_t seen = 0;
  double worst_end = 0;
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    auto raw = tr.imu[i];
    double t = tr.t[i];
    if (i % 997 == 5) raw[i % 6] = nan;
    if (i % 1301 == 7) raw[3] = std::numeric_limits<double>::infinity();
    if (i == 3000) t = tr.t[i - 10];  // time goes back
    if (i == 3001) t = nan;
    if (i >= 4000) t += 0.5;          // a gap of half a second (the motion in it is lost)
    const auto o = e.update(t, sample<TestType>(raw));
    seen |= o.flags;
    for (int k = 0; k < 3; ++k) {
      REQUIRE(std::isfinite(double(o.up[k])));
      REQUIRE(std::isfinite(double(o.bias_dps[k])));
      REQUIRE(std::isfinite(double(o.rate_dps[k])));
    }
    REQUIRE(std::isfinite(double(o.tilt_deg)));
    if (i == 3000 || i == 3001) CHECK((o.flags & kTimeNonIncreasing) != 0);
    if (i == 4000) CHECK((o.flags & kTimeGap) != 0);
    if (i >= 4000 && i < 4000 + 200) CHECK((o.flags & kUncertain) != 0);
    if (tr.t[i] > 38) worst_end = std::max(worst_end, angle_deg(up_of(o), tr.up[i]));
  }
  CHECK((seen & kInputNonFinite) != 0);
  CHECK((seen & kGyroSaturated) != 0);
  // The gap lost the orientation change inside it; the correction brings it back.
  CAPTURE(worst_end);
  CHECK(worst_end < 2.0);
  // Before the first valid sample the output is a finite default.
  InclinationEstimator<TestType> f(p, 200.0);
  const auto o = f.update(0.0, ImuSample<TestType>{TestType(nan), 0, 1, 0, 0, 0});
  CHECK((o.flags & kInitialising) != 0);
  CHECK(std::isfinite(double(o.up[2])));
}

TEST_CASE("inclination: float and double agree", "[six_axis]") {
  SimSpec s;
  s.duration_s = 60;
  s.omega_dps = tumbling;
  s.bias_dps = {0.4, -0.2, 0.1};
  const SimTrial tr = simulate6(s);
  InclinationEstimator<float> ef(InclinationParams{}, 200.0);
  InclinationEstimator<double> ed(InclinationParams{}, 200.0);
  double worst = 0;
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    const auto of = ef.update(tr.t[i], sample<float>(tr.imu[i]));
    const auto od = ed.update(tr.t[i], sample<double>(tr.imu[i]));
    worst = std::max(worst, angle_deg(up_of(of), up_of(od)));
  }
  CAPTURE(worst);
  CHECK(worst < 0.01);
}

TEST_CASE("inclination: state round trip and reset", "[six_axis]") {
  SimSpec s;
  s.duration_s = 20;
  s.omega_dps = tumbling;
  const SimTrial tr = simulate6(s);
  InclinationEstimator<double> a(InclinationParams{}, 200.0);
  for (std::size_t i = 0; i < 2000; ++i) a.update(tr.t[i], sample<double>(tr.imu[i]));
  const InclinationState st = a.get_state();
  InclinationEstimator<double> b(InclinationParams{}, 200.0);
  b.set_state(st);
  for (std::size_t i = 2000; i < tr.t.size(); ++i) {
    const auto oa = a.update(tr.t[i], sample<double>(tr.imu[i]));
    const auto ob = b.update(tr.t[i], sample<double>(tr.imu[i]));
    REQUIRE(oa.up == ob.up);
    REQUIRE(oa.flags == ob.flags);
  }
  a.reset();
  InclinationEstimator<double> fresh(InclinationParams{}, 200.0);
  for (std::size_t i = 0; i < 500; ++i) {
    const auto oa = a.update(tr.t[i], sample<double>(tr.imu[i]));
    const auto of = fresh.update(tr.t[i], sample<double>(tr.imu[i]));
    REQUIRE(oa.up == of.up);
  }
}

TEST_CASE("inclination: parameters are validated with their name and range", "[six_axis]") {
  auto throws_naming = [](InclinationParams p, const char* name) {
    CHECK_THROWS_WITH(InclinationEstimator<double>(p, 200.0), Catch::Matchers::ContainsSubstring(name) &&
                                                                  Catch::Matchers::ContainsSubstring("range"));
  };
  InclinationParams p;
  p.tau_acc_s = 0.001;
  throws_naming(p, "tau_acc_s");
  p = {};
  p.rest_gyro_dps = -1;
  throws_naming(p, "rest_gyro_dps");
  p = {};
  p.bias_motion_tau_s = std::numeric_limits<double>::quiet_NaN();
  throws_naming(p, "bias_motion_tau_s");
  p = {};
  p.output_lead_s = 2;
  throws_naming(p, "output_lead_s");
  p = {};
  p.max_gap_s = 0.001;
  throws_naming(p, "max_gap_s");
  CHECK_THROWS_WITH(InclinationEstimator<double>(InclinationParams{}, 0.0),
                    Catch::Matchers::ContainsSubstring("sample_rate_hz"));
}

TEST_CASE("inclination: the offline smoother beats the online pass on the same motion", "[six_axis]") {
  SimSpec s;
  s.duration_s = 90;
  s.omega_dps = tumbling;
  s.bias_dps = {0.3, 0.2, -0.2};
  s.accel_world_g = [](double t) {
    return gyrogonio::detail::Vec3{0.3 * std::sin(6.3 * t), 0.2 * std::cos(8.2 * t), 0.2 * std::sin(5.0 * t)};
  };
  const SimTrial tr = simulate6(s);
  std::vector<ImuSample<double>> in;
  for (const auto& x : tr.imu) in.push_back(sample<double>(x));
  std::vector<InclinationOutput<double>> off(in.size());
  smooth_inclination<double>(InclinationParams{}, 200.0, tr.t, in, off);
  std::vector<InclinationOutput<double>> on;
  max_error_after<double>(tr, InclinationParams{}, 0.0, &on);
  double e_on = 0, e_off = 0;
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    e_on += std::pow(angle_deg(up_of(on[i]), tr.up[i]), 2);
    e_off += std::pow(angle_deg(up_of(off[i]), tr.up[i]), 2);
  }
  e_on = std::sqrt(e_on / double(tr.t.size()));
  e_off = std::sqrt(e_off / double(tr.t.size()));
  CAPTURE(e_on, e_off);
  CHECK(e_off < 0.8 * e_on);
  // the start, uncertain online, is settled offline: the backward pass alone, converged there
  CHECK((off.front().flags & kUncertain) == 0);
  CHECK((on[100].flags & kUncertain) != 0);
  const double start_on = angle_deg(up_of(on[100]), tr.up[100]), start_off = angle_deg(up_of(off[100]), tr.up[100]);
  CAPTURE(start_on, start_off);
  CHECK(start_off < 0.5);
  CHECK(start_on > 2 * start_off);
  std::vector<InclinationOutput<double>> short_out(3);
  CHECK_THROWS_AS(smooth_inclination<double>(InclinationParams{}, 200.0, tr.t, in, short_out), std::invalid_argument);
}
