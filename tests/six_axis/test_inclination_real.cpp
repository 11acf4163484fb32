// SPDX-License-Identifier: MIT
// The 3-D inclination estimator on the ten real BROAD trials of ../shared/real-data/broad-6axis/
// (Laidig et al., Data 6(7):72, 2021, CC BY 4.0; not part of the repository: the test skips only when
// the folder is absent). Bar (issue 14): each trial's RMS over the rows with movement == 1 at or below
// VQF 6D online's figure in the folder's README, and the mean at or below 0.6°.
//
// The defaults of InclinationParams were chosen on the tuning trials 01, 08, 15 (kTrials); the other
// seven are held out. output_lead_s = 4 ms is this IMU's delay against the optical clock, measured on
// the same tuning trials (docs/six-axis.md): a property of the sensor, not a library default.
#include "broad6.hpp"
#include "shared_data.hpp"

#include <catch2/catch_test_macros.hpp>

#include <cstdio>
#include <filesystem>
#include <string>

using namespace six_axis_test;

namespace {
gyrogonio::InclinationParams broad_params() {
  gyrogonio::InclinationParams p;
  p.output_lead_s = 0.004;
  return p;
}
}  // namespace

TEST_CASE("BROAD 6-axis: inclination RMS per trial at or below VQF online, mean <= 0.6 deg", "[six_axis][real]") {
  (void)test::real_data_or_skip("broad-6axis");  // skips, or fails in CI (tests/shared_data.hpp)
  double sum_on = 0, sum_off = 0, sum_plain = 0;
  for (const auto& t : kTrials) {
    const auto path = broad6_dir() / (std::string(t.file) + ".csv.gz");
    REQUIRE(std::filesystem::exists(path));  // the folder is there: every trial must be
    const Broad6 b = load_broad6(path);
    REQUIRE(b.t.size() > 40000);
    std::vector<std::uint32_t> flags;
    const Score on = score(b, run_online<double>(b, broad_params(), &flags));
    const Score off = score(b, run_offline<double>(b, broad_params()));
    const Score plain = score(b, run_online<double>(b, gyrogonio::InclinationParams{}));
    std::printf("BROAD %.2s: online %.3f, offline %.3f, online without lead %.3f (VQF online %.2f) deg\n", t.file,
                on.moving_deg, off.moving_deg, plain.moving_deg, t.vqf_online_deg);
    CAPTURE(t.file, on.moving_deg, off.moving_deg, plain.moving_deg, t.vqf_online_deg);
    CHECK(on.moving_deg <= t.vqf_online_deg);
    CHECK(off.moving_deg <= t.vqf_online_deg);
    // the rest the trial starts with is found (every trial starts and ends at rest)
    int rest = 0, n = 0;
    for (std::size_t i = 0; i < b.t.size() && b.t[i] < 10.0; ++i) {
      if (b.t[i] < 5.0) continue;
      ++n;
      rest += (flags[i] & gyrogonio::kAtRest) ? 1 : 0;
    }
    CHECK(rest > 0.9 * n);
    sum_on += on.moving_deg;
    sum_off += off.moving_deg;
    sum_plain += plain.moving_deg;
  }
  std::printf("BROAD mean: online %.3f, offline %.3f, online without lead %.3f deg (VQF online 0.82)\n",
              sum_on / 10, sum_off / 10, sum_plain / 10);
  CHECK(sum_on / 10 <= 0.6);
  CHECK(sum_off / 10 <= 0.6);
  // The sensor's delay is real: without the lead the online mean is worse (0.956 measured).
  CHECK(sum_plain > sum_on + 0.5);
}

TEST_CASE("BROAD 6-axis: float and double agree on a real trial", "[six_axis][real]") {
  (void)test::real_data_or_skip("broad-6axis");  // skips, or fails in CI (tests/shared_data.hpp)
  const Broad6 b = load_broad6(broad6_dir() / "21_undisturbed_fast_combined.csv.gz");
  const Score d = score(b, run_online<double>(b, broad_params()));
  const Score f = score(b, run_online<float>(b, broad_params()));
  CAPTURE(d.moving_deg, f.moving_deg);
  CHECK(std::abs(d.moving_deg - f.moving_deg) < 0.01);
}
