// SPDX-License-Identifier: MIT
// Issue 13, "done when": robust started mid-motion is, from 10 s after its start, within 1.5x (or
// 0.3°) of the same recording's still-start run over the same stretch, scored with the still start's
// mounting offset, on walking, pendulum and sit-stand-sit at 100 Hz and 1 kHz. The recordings are
// the simulator's (tools/sim) with ground truth; the start in motion is the same recording cut
// (SimConfig::start_s), with gyro nulls drawn in ±2 °/s and, for walking and the pendulum, no rest
// for three minutes.
#include <gyrogonio/methods.hpp>

#include "sim.hpp"

#include <catch2/catch_test_macros.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace gyrogonio;

namespace {

struct Run {
  std::vector<double> t, knee, truth;
  std::vector<std::uint32_t> flags;
};

Run estimate(const sim::Trial& trial, double rate_hz) {
  KneeParams kp;
  kp.thigh.gyro_range_dps = kp.shank.gyro_range_dps = 100.0;  // the simulated gyro's full scale
  kp.thigh.accel_range_g = kp.shank.accel_range_g = 2.0;
  RobustKneeEstimator<double> est(kp, rate_hz);
  Run r;
  for (const sim::Row& row : trial.rows) {
    const auto o = est.update(row.t_s, {row.thigh_ax_g, row.thigh_ay_g, row.thigh_gz_dps},
                              {row.shank_ax_g, row.shank_ay_g, row.shank_gz_dps});
    r.t.push_back(row.t_s);
    r.knee.push_back(o.knee_deg);
    r.truth.push_back(row.true_knee_deg);
    r.flags.push_back(o.flags);
  }
  return r;
}

/// Mean of (estimate − truth) over t >= from: the mounting offset of a run.
double offset(const Run& r, double from) {
  double s = 0;
  long n = 0;
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    if (r.t[i] >= from) {
      s += r.knee[i] - r.truth[i];
      ++n;
    }
  }
  return s / static_cast<double>(n);
}

double rms(const Run& r, double from, double off) {
  double s = 0;
  long n = 0;
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    if (r.t[i] >= from) {
      const double e = r.knee[i] - r.truth[i] - off;
      s += e * e;
      ++n;
    }
  }
  return std::sqrt(s / static_cast<double>(n));
}

constexpr std::uint32_t kEitherUncertain = kUncertain | (kUncertain << kShankShift);
constexpr std::uint32_t kEitherInMotion = kInitInMotion | (kInitInMotion << kShankShift);

}  // namespace

TEST_CASE("robust started mid-motion is as good, 10 s on, as the same recording started still", "[robust][start]") {
  struct Case {
    const char* scenario;
    double start_s, duration_s;
  };
  // Walking and the pendulum start 40 s into three minutes of motion; sit-stand-sit mid-rise (4.6 s)
  // and mid-way between rising and sitting (10.8 s).
  const Case cases[] = {{"walking", 40.0, 180.0}, {"pendulum", 40.0, 180.0}, {"sit-stand-sit", 4.6, 0.0},
                        {"sit-stand-sit", 10.8, 0.0}};
  for (const Case& c : cases) {
    for (double rate : {100.0, 1000.0}) {
      for (std::uint64_t seed : {1u, 2u, 3u}) {
        sim::SimConfig cfg;
        cfg.scenario = c.scenario;
        cfg.rate_hz = rate;
        cfg.duration_s = c.duration_s;
        cfg.seed = seed;
        const Run still = estimate(sim::simulate(cfg), rate);
        cfg.start_s = c.start_s;
        const sim::Trial cut = sim::simulate(cfg);
        REQUIRE(cut.rows.front().t_s >= c.start_s - 1e-3);
        const Run moving = estimate(cut, rate);
        const double from = c.start_s + 10.0;
        const double off = offset(still, from);
        const double r_still = rms(still, from, off), r_moving = rms(moving, from, off);
        std::printf("start in motion: %-13s %5.0f Hz seed %llu start %5.1f s: RMS from +10 s still %.3f, moving %.3f deg\n",
                    c.scenario, rate, static_cast<unsigned long long>(seed), c.start_s, r_still, r_moving);
        INFO(c.scenario << " at " << rate << " Hz, seed " << seed << ": still " << r_still << ", moving " << r_moving);
        CHECK((r_moving <= 1.5 * r_still || r_moving <= r_still + 0.3));
        // The still start never sees a start in motion; the cut one does, with kUncertain at once.
        std::uint32_t still_flags = 0;
        for (auto f : still.flags) still_flags |= f;
        CHECK((still_flags & kEitherInMotion) == 0);
        const std::size_t after_init = static_cast<std::size_t>(1.05 * rate);
        CHECK((moving.flags[after_init] & kEitherInMotion) != 0);
        CHECK((moving.flags[after_init] & kEitherUncertain) != 0);
        if (std::string(c.scenario) != "walking") {
          // Converged (the pendulum in motion, from the correction's drift; sit-stand at its first
          // trusted rest): kUncertain cleared, not held forever.
          CHECK((moving.flags.back() & kEitherUncertain) == 0);
        }
      }
    }
  }
}
