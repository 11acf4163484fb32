// SPDX-License-Identifier: MIT
#pragma once
/// @file detail/prologue.hpp
/// The time and plausibility rules every segment estimator applies before it estimates anything
/// (the paper's methods A–F, the accelerometer alone, robust), written once:
/// - a sample whose time is not finite or does not increase is dropped (kTimeNonIncreasing);
/// - a step above max_gap_s is a gap (kTimeGap), integrated over one nominal period;
/// - a non-finite or implausible value (sample.hpp) is not used (kInputNonFinite);
/// - a value at or beyond its clip level is saturated (kGyroSaturated, kAccelSaturated).

#include "gyrogonio/sample.hpp"

#include <cmath>
#include <cstdint>

namespace gyrogonio::detail {

/// The time base of one estimator: the last accepted time and whether there is one.
class SampleClock {
 public:
  enum class Step : std::uint8_t {
    kDrop,   ///< time not finite or not increasing: the sample is dropped, nothing changes
    kFirst,  ///< the first accepted sample: dt is the nominal period
    kNext,   ///< dt is the step from the last accepted sample
    kGap,    ///< the step exceeded max_gap_s: dt is the nominal period
  };

  /// True when `t_s` would be accepted (finite and after the last accepted time).
  bool accepts(double t_s) const noexcept { return std::isfinite(t_s) && (!have_ || t_s > t_prev_s_); }

  /// Accepts `t_s` when it can be; `dt_s` is the step to integrate over.
  Step advance(double t_s, double max_gap_s, double nominal_dt_s, double& dt_s) noexcept {
    if (!accepts(t_s)) return Step::kDrop;
    Step step = Step::kFirst;
    dt_s = nominal_dt_s;
    if (have_) {
      dt_s = t_s - t_prev_s_;
      step = Step::kNext;
      if (dt_s > max_gap_s) {
        dt_s = nominal_dt_s;
        step = Step::kGap;
      }
    }
    t_prev_s_ = t_s;
    have_ = true;
    return step;
  }

  /// Accepts `t_s` unconditionally (the caller checked accepts()).
  void commit(double t_s) noexcept {
    t_prev_s_ = t_s;
    have_ = true;
  }

  /// Back to a saved clock (a state's last_t_s() and started()): reset(), then commit(t_s) if started.
  void restore(double t_s, bool started) noexcept {
    t_prev_s_ = started ? t_s : 0.0;
    have_ = started;
  }

  bool started() const noexcept { return have_; }
  /// The last accepted time (0 before the first).
  double last_t_s() const noexcept { return t_prev_s_; }
  void reset() noexcept {
    t_prev_s_ = 0.0;
    have_ = false;
  }

 private:
  double t_prev_s_{0.0};
  bool have_{false};
};

/// The flags the plausibility and saturation rules give one cluster sample whose plausibility
/// (plausible_rate(gz), plausible_accel(ax, ay): sample.hpp) the caller has found: kInputNonFinite when
/// either is not usable, kGyroSaturated / kAccelSaturated for a usable value at or beyond its clip
/// level (+inf never saturates). A function of flags rather than a struct: GCC 12 keeps the bools in
/// registers this way (measured with bench/compare_trees.sh: a struct return cost 1-3 % more
/// instructions per sample).
inline std::uint32_t sample_flags(double ax_g, double ay_g, double gz_dps, bool gyro_ok, bool accel_ok,
                                  double gyro_clip_dps, double accel_clip_g) noexcept {
  std::uint32_t f = 0;
  if (!gyro_ok || !accel_ok) f |= kInputNonFinite;
  if (gyro_ok && std::abs(gz_dps) >= gyro_clip_dps) f |= kGyroSaturated;
  if (accel_ok && (std::abs(ax_g) >= accel_clip_g || std::abs(ay_g) >= accel_clip_g)) f |= kAccelSaturated;
  return f;
}

}  // namespace gyrogonio::detail
