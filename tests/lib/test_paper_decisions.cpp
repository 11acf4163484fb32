// SPDX-License-Identifier: MIT
// The points the paper leaves open, each pinned by a test that fails under its alternative
// (scripts/mutate-decisions applies each alternative and shows its test failing):
//   population SD in eq. (6)          -> "the stillness SD is the population SD"
//   windows end at the current sample -> "the stillness window ends at and includes the current sample"
//   check phase                       -> "checks run at the first post-initialisation sample and every period"
//   cumulative reset (eq. 9)          -> test_estimator.cpp "a reset fires only above lambda and not again on stale history"
//   gd truncated (16.6 -> 16)         -> test_estimator.cpp "coefficients follow the paper at 100 Hz ..."
#include "support.hpp"

#include "gyrogonio/nuller.hpp"
#include "gyrogonio/resetter.hpp"
#include "gyrogonio/segment.hpp"

#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>

#include <cmath>
#include <vector>

using namespace gyrogonio;

TEST_CASE("the stillness SD is the population SD (divide by N)", "[decisions]") {
  // 45 samples: 22 at +a, 22 at -a, one at 0. Population SD a*sqrt(44/45) = 0.0993 < 0.1 = sigma;
  // the sample SD (N - 1) would be a = 0.1004 > sigma, and the window would not count as still.
  const SegmentParams p;
  const SegmentCoefficients c(p, 100.0);
  REQUIRE(c.null_samples == 45);
  AutoNuller n(p, c);
  const double a = 0.1004;
  for (int k = 0; k < 45; ++k) n.push(k == 44 ? 0.0 : (k % 2 == 0 ? a : -a), 0.25, true, true);
  double null_dps = 0.0;
  CHECK(n.check(null_dps));
  CHECK(n.last_sd_deg() == Catch::Approx(a * std::sqrt(44.0 / 45.0)).epsilon(1e-12));
  CHECK(null_dps == Catch::Approx(0.25).epsilon(1e-15));
}

TEST_CASE("the stillness window ends at and includes the current sample", "[decisions]") {
  // One outlier 45 samples back, then 45 still samples ending with the current one: the window of
  // the last 45 (this sample included) is still; the 45 before this sample would hold the outlier.
  // The gyro reads its index, so the null tells which samples were averaged.
  const SegmentParams p;
  const SegmentCoefficients c(p, 100.0);
  AutoNuller n(p, c);
  for (int k = 0; k <= 45; ++k) n.push(k == 0 ? 5.0 : 0.0, static_cast<double>(k), true, true);
  double null_dps = 0.0;
  REQUIRE(n.check(null_dps));
  CHECK(null_dps == Catch::Approx(23.0).epsilon(1e-15));  // mean of 1..45, not of 0..44

  // Through the segment estimator: the window is pushed before the check of the same sample.
  SegmentEstimator<double, AutoNuller, NoResetter> seg(p, 100.0);
  std::vector<std::uint32_t> flags;
  for (int k = 0; k < 200; ++k) {
    // Still and level except one tilted accelerometer sample at k = 15: the window that first holds
    // only still samples is the one ending at k = 60 (16..60), checked at k = 60.
    const double tilt = k == 15 ? 3.0 : 0.0;
    const auto s = test::reading<double>(tilt, 0.0, 0.5);
    flags.push_back(seg.update(k * 0.01, s).flags);
  }
  CHECK((flags[50] & kNullUpdated) == 0);  // window 6..50 holds the outlier
  CHECK((flags[60] & kNullUpdated) != 0);  // window 16..60 does not
}

TEST_CASE("checks run at the first post-initialisation sample and every period", "[decisions]") {
  const SegmentParams p;  // 0.5 s initialisation (50 samples), 0.1 s check period (10 samples)
  SegmentEstimator<double, AutoNuller, NoResetter> seg(p, 100.0);
  std::vector<int> updated;
  for (int k = 0; k < 120; ++k) {
    const auto o = seg.update(k * 0.01, test::reading<double>(10.0, 0.0, -0.3));
    if (o.flags & kNullUpdated) updated.push_back(k);
  }
  CHECK(updated == std::vector<int>{50, 60, 70, 80, 90, 100, 110});
}
