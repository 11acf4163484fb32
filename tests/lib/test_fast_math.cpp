// SPDX-License-Identifier: MIT
// fast_atan2 (fast_math.hpp): its stated maximum error on a dense grid, its octant handling, and
// that the paper's σ = 0.1° stillness test (eq. 6) does not notice it.
#include "support.hpp"

#include "gyrogonio/fast_math.hpp"
#include "gyrogonio/methods.hpp"

#include <catch2/catch_template_test_macros.hpp>
#include <catch2/catch_test_macros.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

using namespace gyrogonio;

namespace {
double err_at(double y, double x) { return std::abs(fast_atan2(y, x) - std::atan2(y, x)); }
}  // namespace

TEST_CASE("fast_atan2 stays within its stated error", "[fast_math]") {
  SECTION("every direction: 4 M angles on circles from 1e-6 to 1e6") {
    double worst = 0.0;
    const int n = 1 << 22;
    for (double radius : {1e-6, 1e-3, 1.0, 2.0, 1e3, 1e6}) {
      for (int k = 0; k < n; k += (radius == 1.0 ? 1 : 7)) {
        const double a = -std::numbers::pi + 2 * std::numbers::pi * (k + 0.5) / n;
        worst = std::max(worst, err_at(radius * std::sin(a), radius * std::cos(a)));
      }
    }
    CHECK(worst <= kFastAtan2MaxErrorRad);
    CHECK(worst > 0.5 * kFastAtan2MaxErrorRad);  // the bound is tight, not a loose guess
  }
  SECTION("a 2001 x 2001 grid over [-2, 2] g, the accelerometer's range") {
    double worst = 0.0;
    for (int i = -1000; i <= 1000; ++i) {
      for (int j = -1000; j <= 1000; ++j) worst = std::max(worst, err_at(i * 2e-3, j * 2e-3 + 1e-9));
    }
    CHECK(worst <= kFastAtan2MaxErrorRad);
  }
  SECTION("axes and octant edges are exact or within the bound") {
    CHECK(fast_atan2(0.0, 1.0) == 0.0);
    CHECK(fast_atan2(0.0, 0.0) == 0.0);
    CHECK(fast_atan2(1.0, 0.0) == std::numbers::pi / 2);
    CHECK(fast_atan2(-1.0, 0.0) == -std::numbers::pi / 2);
    CHECK(fast_atan2(0.0, -1.0) == std::numbers::pi);
    for (double y : {1.0, -1.0}) {
      for (double x : {1.0, -1.0}) CHECK(err_at(y, x) <= kFastAtan2MaxErrorRad);
    }
  }
}

TEST_CASE("fast_atan2 on GCC vectors equals the scalar version bit for bit", "[fast_math]") {
  using V4 = double __attribute__((vector_size(32)));
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int k = 0; k < 100000; ++k) {
    V4 y, x, r;
    for (int l = 0; l < 4; ++l) {
      y[l] = u(rng);
      x[l] = u(rng);
    }
    fast_atan2_lanes(y, x, r);
    for (int l = 0; l < 4; ++l) REQUIRE(r[l] == fast_atan2(y[l], x[l]));
  }
}

TEST_CASE("fast_atan2 is off by default: the paper-faithful mode uses std::atan2", "[fast_math]") {
  CHECK_FALSE(SegmentParams{}.fast_atan2);
  CHECK_FALSE(AccelOnlyParams{}.fast_atan2);
  const double ax = std::cos(0.3), ay = -std::sin(0.3);
  SegmentEstimator<double, StartOfTrialNuller, NoResetter> e(SegmentParams{}, 100.0);
  const auto o = e.update(0.0, {ax, ay, 0.0});
  CHECK(o.tilt_deg == std::atan2(-ay, ax) * kDegPerRad);
}

// The stillness test of eq. (6) compares the SD of 45 accelerometer tilts with σ = 0.1°. A tilt
// error e(θ) moves that SD by at most max|e − mean e| <= 2 * 3.4e-7°, so only windows whose SD
// lies that close to σ can flip. Noisy still and slowly moving segments, many seeds, every
// tilt: the flags, nulls and resets of method F must be the same with and without fast_atan2.
TEMPLATE_TEST_CASE("the sigma = 0.1 deg stillness test does not notice fast_atan2", "[fast_math]", float, double) {
  using S = TestType;
  constexpr double kRate = 100.0;
  int windows_checked = 0, still = 0, moving = 0;
  double worst_tilt_diff = 0.0, worst_sd_diff = 0.0;
  for (int seed = 0; seed < 24; ++seed) {
    std::mt19937 rng(static_cast<std::uint32_t>(seed));
    std::normal_distribution<double> noise(0.0, 1.0);
    const double tilt0 = -170.0 + 15.0 * seed;   // all around the circle
    const double noise_deg = 0.03 + 0.004 * seed;  // SD of the accelerometer tilt from 0.03° to 0.12°
    SegmentParams p_std, p_fast;
    p_fast.fast_atan2 = true;
    SegmentEstimator<S, AutoNuller, AutoResetter> a(p_std, kRate), b(p_fast, kRate);
    for (int k = 0; k < 3000; ++k) {
      const double t = k / kRate;
      // Still, then a slow swing, then still: both outcomes of the test occur.
      const double swing = (t > 10 && t < 20) ? 5.0 * std::sin(0.2 * std::numbers::pi * (t - 10)) : 0.0;
      const double th = (tilt0 + swing + noise_deg * noise(rng)) * test::kDeg;
      const ClusterSample<S> s{static_cast<S>(std::cos(th)), static_cast<S>(-std::sin(th)),
                               static_cast<S>(0.5 + 0.2 * noise(rng))};
      const auto oa = a.update(t, s);
      const auto ob = b.update(t, s);
      REQUIRE(oa.flags == ob.flags);
      worst_tilt_diff = std::max(worst_tilt_diff, std::abs(double(oa.tilt_deg) - double(ob.tilt_deg)));
      if (k >= 50 && (k - 50) % 10 == 0) {
        ++windows_checked;
        (a.nuller().last_sd_deg() < 0.1 ? still : moving) += 1;
        worst_sd_diff = std::max(worst_sd_diff, std::abs(a.nuller().last_sd_deg() - b.nuller().last_sd_deg()));
      }
    }
  }
  CHECK(still > 100);
  CHECK(moving > 100);
  CHECK(windows_checked > 5000);
  CHECK(worst_sd_diff <= 2 * kFastAtan2MaxErrorRad * kDegPerRad);
  // Tilt differences stay at the 1e-7° scale of the atan2 error, plus the output's rounding to S.
  CHECK(worst_tilt_diff < 1e-5 + 2 * 180.0 * std::numeric_limits<S>::epsilon());
}
