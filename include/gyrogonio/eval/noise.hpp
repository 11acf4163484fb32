// SPDX-License-Identifier: MIT
#pragma once
/// @file eval/noise.hpp
/// Table 5 of Williamson & Andrews 2001 for one trial: the high-frequency residual RMS
/// (hf_residual_rms) of the goniometer, a rate-gyro method's integral and the accelerometer's tilt,
/// in angle and in velocity, unfiltered and after a causal low-pass at each cut-off.
#include "gyrogonio/eval/stats.hpp"
#include "gyrogonio/eval/trial.hpp"

#include <array>
#include <cmath>
#include <span>
#include <vector>

namespace gyrogonio {

/// The signals of Table 5, in its column order.
enum NoiseSignal : int { kNoiseGonio = 0, kNoiseGyro = 1, kNoiseAccel = 2 };
inline constexpr int kNoiseSignals = 3;

/// residual_rms[q][s][c]: quantity q (0 angle, deg; 1 velocity, deg/s), signal s (NoiseSignal),
/// cut-off c (as given). The goniometer's are NaN when the trial has no reference.
struct NoiseResiduals {
  std::array<std::array<std::vector<double>, kNoiseSignals>, 2> residual_rms;
};

/// Table 5's figures of one trial: the goniometer (its velocity by eq. (10)), method `gyro` and the
/// unfiltered accelerometer (Method::Acc) run over the trial with `knee` (and the trial's
/// previous-day nulls) at t.rate_hz.
/// @throws std::invalid_argument for a cut-off not below half the rate, a rate not above 5 Hz
///         (the 2.5 Hz stage) or parameters out of range.
inline NoiseResiduals noise_residuals(const EvalTrial& t, Method gyro, const KneeParams& knee,
                                      std::span<const double> cutoffs_hz) {
  const KneeParams kp = trial_knee_params(t, knee);
  const KneeSeries g = run_method(t, gyro, kp, t.rate_hz);
  const KneeSeries a = run_method(t, Method::Acc, kp, t.rate_hz, AccelOnlyParams{0.0, 2});
  std::vector<double> gonio_vel;
  if (!t.ref_knee_deg.empty()) gonio_vel = difference_velocity(t.t_s, t.ref_knee_deg);
  const std::span<const double> x[2][kNoiseSignals] = {{t.ref_knee_deg, g.knee_deg, a.knee_deg},
                                                       {gonio_vel, g.knee_vel_dps, a.knee_vel_dps}};
  NoiseResiduals r;
  for (int q = 0; q < 2; ++q) {
    for (int s = 0; s < kNoiseSignals; ++s) {
      for (double c : cutoffs_hz) {
        r.residual_rms[q][s].push_back(x[q][s].empty() ? NAN : hf_residual_rms(x[q][s], t.rate_hz, c));
      }
    }
  }
  return r;
}

}  // namespace gyrogonio
