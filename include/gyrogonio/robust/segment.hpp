#pragma once
/// @file robust/segment.hpp
/// One segment by the robust method (robust.hpp): continuous inclination correction in the
/// near-inertial frame, rest detection, bias bound, saturation handling, alignment offset.

#include "gyrogonio/detail/prologue.hpp"
#include "gyrogonio/detail/robust_rest.hpp"
#include "gyrogonio/params.hpp"
#include "gyrogonio/robust/params.hpp"
#include "gyrogonio/sample.hpp"
#include "gyrogonio/tilt.hpp"
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace gyrogonio {

/// Tilt of one segment by the robust method. update() is noexcept and allocation free; all state is
/// double whatever Scalar is.
template <class Scalar>
class RobustSegmentEstimator {
  static_assert(std::is_floating_point_v<Scalar>, "RobustSegmentEstimator needs a floating-point Scalar");

 public:
  using scalar_type = Scalar;

  RobustSegmentEstimator(const RobustParams& p, double sample_rate_hz, const RobustLimits& limits = {},
                         const char* name = "segment")
      : p_((p.validate(sample_rate_hz), p)), lim_(limits), nominal_dt_s_(1.0 / sample_rate_hz),
        init_samples_(std::max(1L, detail::samples_in(p.init_window_s, sample_rate_hz))),
        check_samples_(std::max(1L, detail::samples_in(p.rest_check_period_s, sample_rate_hz))),
        rest_(static_cast<std::size_t>(std::max(3L, detail::samples_in(p.rest_window_s, sample_rate_hz)))) {
    detail::require(lim_.gyro_range_dps > 0.0, name, "gyro_range_dps", lim_.gyro_range_dps, "> 0 (inf: none)");
    detail::require(lim_.accel_range_g > 0.0, name, "accel_range_g", lim_.accel_range_g, "> 0 (inf: none)");
    detail::require(lim_.max_gap_s > nominal_dt_s_ && !std::isnan(lim_.max_gap_s), name, "max_gap_s", lim_.max_gap_s,
                    "max_gap_s > one sample period");
    gyro_clip_ = lim_.gyro_range_dps * (1.0 - p_.saturation_margin);
    accel_clip_ = lim_.accel_range_g * (1.0 - p_.saturation_margin);
  }

  /// One sample without compensation.
  SegmentOutput<Scalar> update(double t_s, const ClusterSample<Scalar>& s) noexcept { return update(t_s, s, 0.0, 0.0); }

  /// One sample; (kin_x_g, kin_y_g) is the modelled non-gravitational specific force at the
  /// cluster, in its own axes and in g, subtracted before the correction.
  SegmentOutput<Scalar> update(double t_s, const ClusterSample<Scalar>& s, double kin_x_g, double kin_y_g) noexcept {
    double dt = nominal_dt_s_;
    const auto step = clock_.advance(t_s, lim_.max_gap_s, nominal_dt_s_, dt);
    if (step == detail::SampleClock::Step::kDrop) return output(kTimeNonIncreasing | status_flags(), last_rate_, 0.0);
    std::uint32_t flags = 0;
    if (step == detail::SampleClock::Step::kGap) {
      flags |= kTimeGap;
      rest_.clear();
      leave_rest();
      bridge_.reset();  // a clip cannot be bridged across unknown motion
      recover_until_s_ = t_s + p_.reconverge_s;
    }

    const double ax = static_cast<double>(s.ax_g), ay = static_cast<double>(s.ay_g);
    const double gz = static_cast<double>(s.gz_dps);
    // Non-finite or implausible values (sample.hpp) are not used, as in the paper's methods; a
    // clipped accelerometer is left out of the correction.
    const bool gyro_ok = plausible_rate(gz), acc_finite = plausible_accel(ax, ay);
    const std::uint32_t f = detail::sample_flags(ax, ay, gz, gyro_ok, acc_finite, gyro_clip_, accel_clip_);
    flags |= f;
    const bool gyro_sat = (f & kGyroSaturated) != 0, acc_sat = (f & kAccelSaturated) != 0;
    if (gyro_sat) recover_until_s_ = t_s + p_.reconverge_s;
    const bool acc_ok = acc_finite && !acc_sat;
    double acc_tilt = acc_prev_deg_;
    if (acc_ok) {
      acc_tilt = std::atan2(-ay, ax) * kDegPerRad;
      if (have_acc_) acc_tilt = unwrap_near_deg(acc_tilt, acc_prev_deg_);
      acc_prev_deg_ = acc_tilt;
      have_acc_ = true;
    }

    if (initialising()) {
      if (acc_ok && gyro_ok) accumulate_init(ax, ay, gz);
      flags |= kInitialising;
      const double r = gyro_ok ? gz - null_ : 0.0;
      last_rate_ = r;
      return output(flags | status_flags(), r, 0.0);
    }

    double rate = 0.0;
    if (gyro_ok && gyro_sat && p_.bridge_clipped_gyro) {
      const double sign = gz > 0.0 ? 1.0 : -1.0;
      const double mag = bridge_.clipped(t_s, std::abs(gz), sign);
      bridge_.integrated((mag - std::abs(gz)) * dt);
      rate = sign * mag - null_;
    } else if (gyro_ok) {
      bridge_.clean(t_s, gz);
      rate = gz - null_;
    }
    theta_g_deg_ += rate * dt + bridge_.take_correction();
    if (theta_g_deg_ > 360.0 || theta_g_deg_ < -360.0) theta_g_deg_ = std::remainder(theta_g_deg_, 360.0);

    const double tau = recovering(t_s) ? p_.tau_recover_s : (at_rest_ ? p_.tau_rest_s : p_.tau_motion_s);
    if (acc_ok) {
      // Specific force, compensated, rotated into the near-inertial frame (x up when the tilt is right).
      const double fx = ax - kin_x_g, fy = ay - kin_y_g;
      const double c = std::cos(theta_g_deg_ * kRadPerDeg), sn = std::sin(theta_g_deg_ * kRadPerDeg);
      const double ix = c * fx - sn * fy, iy = sn * fx + c * fy;
      const double k = -std::expm1(-dt / tau);
      lp_x_ += k * (ix - lp_x_);
      lp_y_ += k * (iy - lp_y_);
    }
    const double delta_new = -std::atan2(lp_y_, lp_x_) * kDegPerRad;
    const double d_delta = wrap_deg(delta_new - delta_deg_);
    delta_deg_ += d_delta;
    if (delta_deg_ > 360.0 || delta_deg_ < -360.0) delta_deg_ = std::remainder(delta_deg_, 360.0);

    // Rest window: only clean samples; a clipped or missing value breaks the window.
    if (acc_ok && gyro_ok && !gyro_sat) {
      rest_.push(t_s, gz, ax, ay, acc_tilt);
    } else {
      rest_.clear();
      leave_rest();
    }
    if (at_rest_ && gyro_ok && std::abs(gz - rest_gyro_mean_) > 3.0 * gyro_threshold()) leave_rest();  // sudden motion
    if (++since_check_ >= check_samples_) {
      since_check_ = 0;
      if (check_rest(t_s)) flags |= kNullUpdated;
    }
    if (!at_rest_ && p_.bias_motion_tau_s > 0.0 && gyro_ok && !recovering(t_s) && !acc_sat) {
      // A null error e makes the gyro tilt drift at e and the correction follow at −e: feed the
      // correction's drift back into the null (the integral path of a PI complementary filter).
      null_ = clamp_null(null_ - d_delta / p_.bias_motion_tau_s);
    }

    last_rate_ = rate;
    return output(flags | status_flags(), rate, d_delta);
  }

  /// Back to the state after construction (the mounting offset is kept).
  void reset() noexcept {
    constexpr double inf = std::numeric_limits<double>::infinity();
    clock_.reset();
    have_acc_ = false;
    acc_prev_deg_ = 0.0;
    init_count_ = 0;
    ref_ax_ = ref_ay_ = ref_gz_ = 0.0;
    sum_ax_ = sum_ay_ = sum_gz_ = sum_dx_ = sum_dy_ = sum_ax2_ = sum_ay2_ = sum_gz2_ = 0.0;
    init_still_ = true;
    theta_g_deg_ = delta_deg_ = 0.0;
    lp_x_ = 1.0;
    lp_y_ = 0.0;
    null_ = trusted_null_ = 0.0;
    gyro_noise_dps_ = accel_noise_g_ = inf;
    at_rest_ = false;
    rest_since_s_ = inf;
    rest_gyro_mean_ = 0.0;
    since_check_ = 0;
    recover_until_s_ = -inf;
    last_rate_ = 0.0;
    rest_.clear();
    bridge_.reset();
  }

  bool initialising() const noexcept { return init_count_ < init_samples_; }
  bool at_rest() const noexcept { return at_rest_; }
  /// Tilt before the mounting offset is removed, degrees.
  double raw_tilt_deg() const noexcept {
    return initialising() ? init_tilt_deg() : wrap_deg(theta_g_deg_ + delta_deg_);
  }
  double tilt_deg() const noexcept { return wrap_deg(raw_tilt_deg() - offset_deg_); }
  double null_dps() const noexcept { return null_; }
  double trusted_null_dps() const noexcept { return trusted_null_; }
  void set_null_dps(double v) noexcept { null_ = trusted_null_ = v; }
  /// Measured sensor noise (SD over a still window): the base of the rest thresholds.
  double gyro_noise_dps() const noexcept { return gyro_noise_dps_; }
  double accel_noise_g() const noexcept { return accel_noise_g_; }
  double gyro_threshold() const noexcept {
    return std::clamp(p_.rest_noise_factor * gyro_noise_dps_, p_.rest_gyro_min_dps, p_.rest_gyro_max_dps);
  }
  double accel_threshold() const noexcept {
    return std::clamp(p_.rest_noise_factor * accel_noise_g_, p_.rest_accel_min_g, p_.rest_accel_max_g);
  }
  /// Mounting offset subtracted from the tilt output, degrees.
  double offset_deg() const noexcept { return offset_deg_; }
  void set_offset_deg(double v) noexcept { offset_deg_ = v; }
  /// Static-pose alignment: from now on the current tilt reads `stated_tilt_deg`.
  void align(double stated_tilt_deg) noexcept { offset_deg_ = wrap_deg(raw_tilt_deg() - stated_tilt_deg); }
  const RobustParams& params() const noexcept { return p_; }

 private:
  bool recovering(double t_s) const noexcept { return t_s < recover_until_s_; }

  std::uint32_t status_flags() const noexcept {
    std::uint32_t f = 0;
    if (at_rest_) f |= kAtRest;
    if (recovering(clock_.last_t_s()) || !init_still_) f |= kUncertain;
    return f;
  }

  double init_tilt_deg() const noexcept {
    if (init_count_ == 0) return 0.0;
    return std::atan2(-sum_ay_, sum_ax_) * kDegPerRad;
  }

  void accumulate_init(double ax, double ay, double gz) noexcept {
    if (init_count_ == 0) {
      ref_ax_ = ax;
      ref_ay_ = ay;
      ref_gz_ = gz;
    }
    // Sums of deviations from the first sample: the variances below do not cancel catastrophically.
    const double dx = ax - ref_ax_, dy = ay - ref_ay_, dg = gz - ref_gz_;
    sum_ax_ += ax;
    sum_ay_ += ay;
    sum_gz_ += dg;
    sum_dx_ += dx;
    sum_dy_ += dy;
    sum_ax2_ += dx * dx;
    sum_ay2_ += dy * dy;
    sum_gz2_ += dg * dg;
    ++init_count_;
    const double n = static_cast<double>(init_count_);
    null_ = trusted_null_ = ref_gz_ + sum_gz_ / n;
    if (init_count_ < init_samples_) return;
    // End of initialisation: tilt, null and the noise that the rest thresholds scale.
    const double mg = sum_gz_ / n, mx = sum_dx_ / n, my = sum_dy_ / n;
    gyro_noise_dps_ = std::sqrt(std::max(0.0, sum_gz2_ / n - mg * mg));
    accel_noise_g_ = std::sqrt(std::max(0.0, sum_ax2_ / n - mx * mx + sum_ay2_ / n - my * my));
    init_still_ = gyro_noise_dps_ <= p_.rest_gyro_max_dps / p_.rest_noise_factor &&
                  accel_noise_g_ <= p_.rest_accel_max_g / p_.rest_noise_factor;
    const double t0 = init_tilt_deg();
    theta_g_deg_ = t0;
    delta_deg_ = 0.0;
    const double norm = std::hypot(sum_ax_, sum_ay_) / n;
    lp_x_ = norm > 0.0 ? norm : 1.0;
    lp_y_ = 0.0;
  }

  double clamp_null(double v) const noexcept {
    return std::clamp(v, trusted_null_ - p_.bias_bound_dps, trusted_null_ + p_.bias_bound_dps);
  }

  void leave_rest() noexcept {
    at_rest_ = false;
    rest_since_s_ = std::numeric_limits<double>::infinity();
  }

  /// The rest test; returns true when the null was updated.
  bool check_rest(double t_s) noexcept {
    if (!rest_.full()) {
      leave_rest();
      return false;
    }
    const detail::RestStats st = rest_.stats();
    // Mean rate corrected by the accelerometer's own slope: postural sway at rest is not bias.
    const double rest_bias = st.gyro_mean_dps - st.accel_tilt_slope_dps;
    const bool still = st.gyro_sd_dps < gyro_threshold() && st.accel_sd_g < accel_threshold() &&
                       std::abs(rest_bias - trusted_null_) <= p_.bias_bound_dps;
    if (!still) {
      leave_rest();
      return false;
    }
    // The noise follows the rest windows slowly (a minimum over windows would be biased low and
    // make the thresholds shrink).
    const double gn = -std::expm1(-p_.rest_check_period_s / kNoiseTau_s);
    gyro_noise_dps_ += gn * (st.gyro_sd_dps - gyro_noise_dps_);
    accel_noise_g_ += gn * (st.accel_sd_g - accel_noise_g_);
    if (!at_rest_) {
      at_rest_ = true;
      rest_since_s_ = t_s;
      init_still_ = true;
    }
    rest_gyro_mean_ = st.gyro_mean_dps;
    const double g = -std::expm1(-p_.rest_check_period_s / p_.rest_null_tau_s);
    null_ = clamp_null(null_ + g * (rest_bias - null_));
    if (t_s - rest_since_s_ >= p_.trusted_rest_s) trusted_null_ = null_;
    return true;
  }

  SegmentOutput<Scalar> output(std::uint32_t flags, double rate, double correction) const noexcept {
    return {static_cast<Scalar>(tilt_deg()), static_cast<Scalar>(rate), static_cast<Scalar>(null_),
            static_cast<Scalar>(correction), flags};
  }

  static constexpr double kNoiseTau_s = 20.0;

  RobustParams p_;
  RobustLimits lim_;
  double nominal_dt_s_;
  long init_samples_;
  long check_samples_;
  double gyro_clip_{std::numeric_limits<double>::infinity()};
  double accel_clip_{std::numeric_limits<double>::infinity()};
  detail::RestWindow rest_;
  detail::ClipBridge bridge_{};

  // State (double in every build).
  detail::SampleClock clock_{};
  bool have_acc_{false};
  double acc_prev_deg_{0.0};
  long init_count_{0};
  double ref_ax_{0.0}, ref_ay_{0.0}, ref_gz_{0.0};
  double sum_ax_{0.0}, sum_ay_{0.0}, sum_gz_{0.0}, sum_dx_{0.0}, sum_dy_{0.0};
  double sum_ax2_{0.0}, sum_ay2_{0.0}, sum_gz2_{0.0};
  bool init_still_{true};
  double theta_g_deg_{0.0};  ///< gyro-propagated tilt: the near-inertial frame
  double delta_deg_{0.0};    ///< inclination correction: tilt = theta_g + delta
  double lp_x_{1.0}, lp_y_{0.0};  ///< low-passed specific force in the near-inertial frame, g
  double null_{0.0};
  double trusted_null_{0.0};
  double gyro_noise_dps_{std::numeric_limits<double>::infinity()};
  double accel_noise_g_{std::numeric_limits<double>::infinity()};
  bool at_rest_{false};
  double rest_since_s_{std::numeric_limits<double>::infinity()};
  double rest_gyro_mean_{0.0};
  long since_check_{0};
  double recover_until_s_{-std::numeric_limits<double>::infinity()};
  double offset_deg_{0.0};
  double last_rate_{0.0};
};

using RobustSegmentEstimatorf = RobustSegmentEstimator<float>;
using RobustSegmentEstimatord = RobustSegmentEstimator<double>;

}  // namespace gyrogonio
