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

/// What the plausibility and saturation rules say of one cluster sample.
struct SampleCheck {
  bool gyro_ok;     ///< the rate can be used
  bool accel_ok;    ///< the accelerometer values can be used (plausible; saturation is separate)
  bool gyro_sat;    ///< usable rate at or beyond the gyro clip level
  bool accel_sat;   ///< usable accelerometer value at or beyond the accelerometer clip level
  std::uint32_t flags;  ///< kInputNonFinite, kGyroSaturated, kAccelSaturated as they apply
};

/// Applies the rules to (ax, ay, gz); a clip level of +inf never saturates.
inline SampleCheck check_sample(double ax_g, double ay_g, double gz_dps, double gyro_clip_dps,
                                double accel_clip_g) noexcept {
  SampleCheck c{};
  // NaN fails every comparison, so these also reject non-finite values.
  c.gyro_ok = plausible_rate(gz_dps);
  c.accel_ok = plausible_accel(ax_g, ay_g);
  if (!c.gyro_ok || !c.accel_ok) c.flags |= kInputNonFinite;
  if (c.gyro_ok && std::abs(gz_dps) >= gyro_clip_dps) {
    c.flags |= kGyroSaturated;
    c.gyro_sat = true;
  }
  if (c.accel_ok && (std::abs(ax_g) >= accel_clip_g || std::abs(ay_g) >= accel_clip_g)) {
    c.flags |= kAccelSaturated;
    c.accel_sat = true;
  }
  return c;
}

}  // namespace gyrogonio::detail
