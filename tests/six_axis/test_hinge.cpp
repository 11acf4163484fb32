// SPDX-License-Identifier: MIT
// Hinge-axis identification (include/gyrogonio/hinge.hpp) on simulated knees: thigh and shank as
// rigid bodies joined by a hinge of known axis, thigh motion in 3-D (flexion, ab/adduction and
// rotation), each gyro board at a random mounting, with white noise and a constant bias. The
// identified axes must lie within 2° of the true ones (after the +z sign rule) for every seed.
#include "gyrogonio/hinge.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <array>
#include <cmath>
#include <random>
#include <vector>

using namespace gyrogonio;
namespace dq = gyrogonio::detail;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Knee {
  std::vector<std::array<double, 3>> thigh, shank;  // gyro, °/s, each in its board's axes
  std::array<double, 3> j_thigh{}, j_shank{};       // true hinge axis in each board's axes
};

dq::Quat random_quat(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  return dq::quat_normalised({n(rng), n(rng), n(rng), n(rng)});
}

/// Segment frames: x along the segment, z the hinge (lateral). The knee angle turns the shank
/// frame about z relative to the thigh's.
Knee simulate_knee(unsigned seed, double duration_s, double rate_hz = 100.0) {
  std::mt19937 rng(seed);
  const dq::Mat3 m1 = dq::quat_matrix(random_quat(rng)), m2 = dq::quat_matrix(random_quat(rng));
  std::uniform_real_distribution<double> ub(-0.5, 0.5);
  const dq::Vec3 b1{ub(rng), ub(rng), ub(rng)}, b2{ub(rng), ub(rng), ub(rng)};
  std::normal_distribution<double> noise(0.0, 0.2);
  std::uniform_real_distribution<double> ph(0, 2 * kPi);
  const double p1 = ph(rng), p2 = ph(rng), p3 = ph(rng), p4 = ph(rng);
  Knee k;
  const dq::Vec3 z{0, 0, 1};
  k.j_thigh = dq::hinge_sign(dq::mat_t_vec(m1, z));
  k.j_shank = dq::hinge_sign(dq::mat_t_vec(m2, z));
  const long n = std::lround(duration_s * rate_hz);
  for (long i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / rate_hz;
    const double f = 2 * kPi * 0.9 * t;  // gait-like cadence
    // thigh body rate: flexion about z, ab/adduction about y, rotation about x (°/s)
    const dq::Vec3 wt{20 * std::sin(2 * kPi * 0.45 * t + p1), 15 * std::sin(2 * kPi * 0.6 * t + p2),
                      60 * std::sin(f + p3)};
    const double knee = (30 + 30 * std::sin(f + p4)) * kPi / 180;  // rad
    const double knee_rate = 30 * 2 * kPi * 0.9 * std::cos(f + p4);  // °/s
    // shank body rate in shank axes: Rz(knee)ᵀ ω_thigh + knee rate about z
    const double c = std::cos(knee), s = std::sin(knee);
    const dq::Vec3 ws{c * wt[0] + s * wt[1], -s * wt[0] + c * wt[1], wt[2] + knee_rate};
    dq::Vec3 g1 = dq::mat_t_vec(m1, wt), g2 = dq::mat_t_vec(m2, ws);
    for (int a = 0; a < 3; ++a) {
      g1[a] += b1[a] + noise(rng);
      g2[a] += b2[a] + noise(rng);
    }
    k.thigh.push_back(g1);
    k.shank.push_back(g2);
  }
  return k;
}

double angle_deg(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  const double c = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) /
                   std::sqrt((a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) * (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]));
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180 / kPi;
}

}  // namespace

TEST_CASE("hinge axes: offline identification at random mountings, 25 seeds", "[six_axis][hinge]") {
  double worst = 0;
  for (unsigned seed = 1; seed <= 25; ++seed) {
    const Knee k = simulate_knee(seed, 60.0);
    const HingeAxes h = identify_hinge_axes(k.thigh, k.shank);
    REQUIRE(h.valid);
    const double e1 = angle_deg(h.thigh, k.j_thigh), e2 = angle_deg(h.shank, k.j_shank);
    CAPTURE(seed, e1, e2, h.residual_rms_dps);
    CHECK(e1 < 2.0);
    CHECK(e2 < 2.0);
    CHECK(h.thigh[2] >= 0.0);  // the sign rule: the board's +z within 90°
    CHECK(h.shank[2] >= 0.0);
    worst = std::max({worst, e1, e2});
  }
  std::printf("hinge axes offline, 25 random mountings, 60 s: worst error %.3f deg\n", worst);
}

TEST_CASE("hinge axes: online, converging within the first movements and refined", "[six_axis][hinge]") {
  double worst_early = 0, worst_end = 0;
  for (unsigned seed = 101; seed <= 125; ++seed) {
    const Knee k = simulate_knee(seed, 60.0);
    HingeAxisEstimator<1024> est;
    double early = -1;
    for (std::size_t i = 0; i < k.thigh.size(); ++i) {
      est.update(k.thigh[i], k.shank[i]);
      if (i == 1000) {  // 10 s: about nine gait-like cycles
        REQUIRE(est.axes().valid);
        early = std::max(angle_deg(est.axes().thigh, k.j_thigh), angle_deg(est.axes().shank, k.j_shank));
      }
    }
    const double end = std::max(angle_deg(est.axes().thigh, k.j_thigh), angle_deg(est.axes().shank, k.j_shank));
    CAPTURE(seed, early, end);
    CHECK(early < 5.0);
    CHECK(end < 2.0);
    worst_early = std::max(worst_early, early);
    worst_end = std::max(worst_end, end);
  }
  std::printf("hinge axes online, 25 random mountings: worst error %.3f deg at 10 s, %.3f deg at 60 s\n", worst_early,
              worst_end);
}

TEST_CASE("hinge axes: degenerate input and parameters", "[six_axis][hinge]") {
  // no motion: nothing to identify
  std::vector<std::array<double, 3>> still(500, {0.1, -0.1, 0.05});
  CHECK_FALSE(identify_hinge_axes(still, still).valid);
  HingeAxisEstimator<64> est(HingeAxisParams{.min_samples = 20});
  for (const auto& w : still) CHECK_FALSE(est.update(w, w));
  CHECK_FALSE(est.axes().valid);
  // NaN samples are skipped, not propagated
  Knee k = simulate_knee(7, 30.0);
  for (std::size_t i = 0; i < k.thigh.size(); i += 37) k.thigh[i][1] = std::nan("");
  const HingeAxes h = identify_hinge_axes(k.thigh, k.shank);
  REQUIRE(h.valid);
  CHECK(angle_deg(h.thigh, k.j_thigh) < 2.0);
  CHECK(std::isfinite(h.residual_rms_dps));
  std::vector<std::array<double, 3>> shorter(k.shank.begin(), k.shank.end() - 1);
  CHECK_THROWS_AS(identify_hinge_axes(k.thigh, shorter), std::invalid_argument);
  HingeAxisParams bad;
  bad.min_samples = 5000;
  CHECK_THROWS_WITH(HingeAxisEstimator<1024>(bad), Catch::Matchers::ContainsSubstring("min_samples"));
  bad = {};
  bad.min_rate_dps = -1;
  CHECK_THROWS_WITH(identify_hinge_axes(k.thigh, k.shank, bad), Catch::Matchers::ContainsSubstring("min_rate_dps"));
}
