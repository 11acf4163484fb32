// SPDX-License-Identifier: MIT
#pragma once
/// @file robust/segment.hpp
/// One segment by the robust method (robust.hpp): continuous inclination correction in the
/// near-inertial frame, rest detection, bias bound, saturation handling, alignment offset.
/// Kept as one header because it is one class and its state: the steps of RobustSegmentEstimator
/// (initialisation, correction, convergence, rest checks) share all of its members; the parts with a
/// state of their own (the rest window, the clip bridge) are in detail/robust_rest.hpp.

#include "gyrogonio/detail/prologue.hpp"
#include "gyrogonio/detail/robust_rest.hpp"
#include "gyrogonio/detail/stillness.hpp"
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

/// Everything of a RobustSegmentEstimator that changes, as plain data (the parameters are not in
/// it): an estimator of the same parameters and rate given it by set_state() continues bit for bit.
struct RobustSegmentState {
  double t_prev_s{0.0};
  bool started{false};
  bool have_acc{false};
  double acc_prev_deg{0.0};
  long init_count{0};
  double ref_ax{0.0}, ref_ay{0.0}, ref_gz{0.0};
  double sum_ax{0.0}, sum_ay{0.0}, sum_gz{0.0}, sum_dx{0.0}, sum_dy{0.0};
  double sum_ax2{0.0}, sum_ay2{0.0}, sum_gz2{0.0};
  bool converged{true};
  bool tracking{false};
  double prior_null_dps{0.0};
  double unconverged_since_s{std::numeric_limits<double>::infinity()};
  double drift_lp_dps{0.0};
  double settled_from_s{-std::numeric_limits<double>::infinity()};
  double theta_g_deg{0.0}, delta_deg{0.0};
  double lp_x_g{1.0}, lp_y_g{0.0};
  double null_dps{0.0}, trusted_null_dps{0.0};
  double gyro_noise_dps{std::numeric_limits<double>::infinity()};
  double accel_noise_g{std::numeric_limits<double>::infinity()};
  bool at_rest{false};
  double rest_since_s{std::numeric_limits<double>::infinity()};
  double rest_gyro_mean_dps{0.0};
  long since_check{0};
  double recover_until_s{-std::numeric_limits<double>::infinity()};
  double offset_deg{0.0};
  double last_rate_dps{0.0};
  detail::RestWindow::State rest{};
  detail::ClipBridge::State bridge{};
};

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
      settled_from_s_ = recover_until_s_ + 3.0 * p_.tau_motion_s;
    }

    const double ax = static_cast<double>(s.ax_g), ay = static_cast<double>(s.ay_g);
    const double gz = static_cast<double>(s.gz_dps);
    // Non-finite or implausible values (sample.hpp) are not used, as in the paper's methods; a
    // clipped accelerometer is left out of the correction.
    const bool gyro_ok = plausible_rate(gz), acc_finite = plausible_accel(ax, ay);
    const std::uint32_t f = detail::sample_flags(ax, ay, gz, gyro_ok, acc_finite, gyro_clip_, accel_clip_);
    flags |= f;
    const bool gyro_sat = (f & kGyroSaturated) != 0, acc_sat = (f & kAccelSaturated) != 0;
    if (gyro_sat) {
      recover_until_s_ = t_s + p_.reconverge_s;
      settled_from_s_ = recover_until_s_ + 3.0 * p_.tau_motion_s;
    }
    const bool acc_ok = acc_finite && !acc_sat;
    double acc_tilt = acc_prev_deg_;
    if (acc_ok) {
      acc_tilt = std::atan2(-ay, ax) * kDegPerRad;
      if (have_acc_) acc_tilt = unwrap_near_deg(acc_tilt, acc_prev_deg_);
      acc_prev_deg_ = acc_tilt;
      have_acc_ = true;
    }

    if (initialising()) {
      if (acc_ok && gyro_ok) {
        track_during_init(dt, gz, ax, ay, acc_tilt);
        accumulate_init(ax, ay, gz, t_s);
      }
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
    const double d_delta = correct(acc_ok, ax - kin_x_g, ay - kin_y_g, dt, tau);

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
    if (!converged_) {
      // Not while the correction still works off a clip or a gap: its drift would be taken for bias.
      converge_in_motion(t_s, dt, d_delta, gyro_ok && t_s >= settled_from_s_ && !acc_sat);
    } else if (!at_rest_ && p_.bias_motion_tau_s > 0.0 && gyro_ok && !recovering(t_s) && !acc_sat) {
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
    init_ = {};
    sum_ax_ = sum_ay_ = 0.0;
    converged_ = true;
    tracking_ = false;
    drift_lp_dps_ = 0.0;
    settled_from_s_ = -inf;
    unconverged_since_s_ = inf;
    prior_null_ = 0.0;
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

  bool initialising() const noexcept { return init_.n < init_samples_; }
  bool at_rest() const noexcept { return at_rest_; }
  /// Tilt before the mounting offset is removed, degrees.
  double raw_tilt_deg() const noexcept {
    return initialising() ? init_tilt_deg() : wrap_deg(theta_g_deg_ + delta_deg_);
  }
  double tilt_deg() const noexcept { return wrap_deg(raw_tilt_deg() - offset_deg_); }
  double null_dps() const noexcept { return null_; }
  double trusted_null_dps() const noexcept { return trusted_null_; }
  /// Sets the null (and the bias bound's centre). Before the end of initialisation it is also the
  /// prior: the null used when the initialisation window turns out not to be still (a still window
  /// measures its own null, which wins).
  void set_null_dps(double v) noexcept {
    null_ = trusted_null_ = v;
    if (initialising()) {
      prior_null_ = v;
    }
  }
  /// False from the end of an initialisation window in motion until the null has converged (a rest,
  /// or the correction's drift below converged_drift_dps); kUncertain meanwhile.
  bool converged() const noexcept { return converged_; }
  /// Measured sensor noise (SD over a still window): the base of the rest thresholds.
  double gyro_noise_dps() const noexcept { return gyro_noise_dps_; }
  double accel_noise_g() const noexcept { return accel_noise_g_; }
  double gyro_threshold() const noexcept {
    return std::clamp(p_.rest_noise_factor * gyro_noise_dps_, p_.rest_gyro_min_dps, p_.rest_gyro_max_dps);
  }
  double accel_threshold() const noexcept {
    return std::clamp(p_.rest_noise_factor * accel_noise_g_, p_.rest_accel_min_g, p_.rest_accel_max_g);
  }
  using State = RobustSegmentState;
  State get_state() const {
    return {clock_.last_t_s(), clock_.started(), have_acc_, acc_prev_deg_, init_.n, init_.ref_ax, init_.ref_ay,
            init_.ref_gz, sum_ax_, sum_ay_, init_.dg, init_.dx, init_.dy, init_.dx2, init_.dy2, init_.dg2, converged_, tracking_,
            prior_null_, unconverged_since_s_, drift_lp_dps_, settled_from_s_, theta_g_deg_, delta_deg_, lp_x_, lp_y_, null_,
            trusted_null_, gyro_noise_dps_, accel_noise_g_, at_rest_, rest_since_s_, rest_gyro_mean_, since_check_,
            recover_until_s_, offset_deg_, last_rate_, rest_.get_state(), bridge_.get_state()};
  }
  /// Throws std::invalid_argument when the rest window's length differs (another rest_window_s or rate).
  void set_state(const State& s) {
    rest_.set_state(s.rest);
    bridge_.set_state(s.bridge);
    clock_.restore(s.t_prev_s, s.started);
    have_acc_ = s.have_acc;
    acc_prev_deg_ = s.acc_prev_deg;
    init_ = {s.ref_ax, s.ref_ay, s.ref_gz, s.sum_dx, s.sum_dy, s.sum_gz, s.sum_ax2, s.sum_ay2, s.sum_gz2, s.init_count};
    sum_ax_ = s.sum_ax;
    sum_ay_ = s.sum_ay;
    converged_ = s.converged;
    tracking_ = s.tracking;
    prior_null_ = s.prior_null_dps;
    unconverged_since_s_ = s.unconverged_since_s;
    drift_lp_dps_ = s.drift_lp_dps;
    settled_from_s_ = s.settled_from_s;
    theta_g_deg_ = s.theta_g_deg;
    delta_deg_ = s.delta_deg;
    lp_x_ = s.lp_x_g;
    lp_y_ = s.lp_y_g;
    null_ = s.null_dps;
    trusted_null_ = s.trusted_null_dps;
    gyro_noise_dps_ = s.gyro_noise_dps;
    accel_noise_g_ = s.accel_noise_g;
    at_rest_ = s.at_rest;
    rest_since_s_ = s.rest_since_s;
    rest_gyro_mean_ = s.rest_gyro_mean_dps;
    since_check_ = s.since_check;
    recover_until_s_ = s.recover_until_s;
    offset_deg_ = s.offset_deg;
    last_rate_ = s.last_rate_dps;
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
    if (recovering(clock_.last_t_s())) f |= kUncertain;
    if (!converged_) f |= kUncertain | kInitInMotion;  // started in motion, not yet converged
    return f;
  }

  double init_tilt_deg() const noexcept {
    if (init_.n == 0) return 0.0;
    return std::atan2(-sum_ay_, sum_ax_) * kDegPerRad;
  }

  /// The inclination correction, one sample: (fx, fy) is the compensated specific force (g).
  /// Returns the change of the correction, degrees.
  double correct(bool acc_ok, double fx, double fy, double dt, double tau) noexcept {
    if (acc_ok) {
      // Specific force rotated into the near-inertial frame (x up when the tilt is right).
      const double c = std::cos(theta_g_deg_ * kRadPerDeg), sn = std::sin(theta_g_deg_ * kRadPerDeg);
      const double ix = c * fx - sn * fy, iy = sn * fx + c * fy;
      if (dt != memo_dt_ || tau != memo_tau_) {  // the same step and τ as last time: the same gain
        memo_dt_ = dt;
        memo_tau_ = tau;
        memo_k_ = -std::expm1(-dt / tau);
      }
      const double k = memo_k_;
      lp_x_ += k * (ix - lp_x_);
      lp_y_ += k * (iy - lp_y_);
    }
    const double delta_new = -std::atan2(lp_y_, lp_x_) * kDegPerRad;
    const double d_delta = wrap_deg(delta_new - delta_deg_);
    delta_deg_ += d_delta;
    if (delta_deg_ > 360.0 || delta_deg_ < -360.0) delta_deg_ = std::remainder(delta_deg_, 360.0);
    return d_delta;
  }

  /// Tilt tracking from the first sample of the window, seeded by the accelerometer, integrating
  /// with the prior null and corrected continuously (tau_motion_s). Used only if the window turns
  /// out not to be still; a still window's end overwrites it (accumulate_init()).
  void track_during_init(double dt, double gz, double ax, double ay, double acc_tilt_deg) noexcept {
    if (!tracking_) {
      tracking_ = true;
      theta_g_deg_ = acc_tilt_deg;
      delta_deg_ = 0.0;
      const double norm = std::hypot(ax, ay);
      lp_x_ = norm > 0.0 ? norm : 1.0;
      lp_y_ = 0.0;
      return;
    }
    theta_g_deg_ += (gz - prior_null_) * dt;
    if (theta_g_deg_ > 360.0 || theta_g_deg_ < -360.0) theta_g_deg_ = std::remainder(theta_g_deg_, 360.0);
    correct(true, ax, ay, dt, p_.tau_motion_s);
  }

  /// Not converged (the window was in motion): the null follows the correction's drift with
  /// start_bias_tau_s, within start_bias_max_dps of the prior, until the low-passed drift stays below
  /// converged_drift_dps after 3 start_bias_tau_s (or a rest converges it, check_rest()).
  void converge_in_motion(double t_s, double dt, double d_delta, bool usable) noexcept {
    if (at_rest_ || !usable) return;
    const double lo = prior_null_ - p_.start_bias_max_dps, hi = prior_null_ + p_.start_bias_max_dps;
    null_ = std::clamp(null_ - d_delta / p_.start_bias_tau_s, lo, hi);
    const double k = -std::expm1(-dt / p_.start_bias_tau_s);
    drift_lp_dps_ += k * (d_delta / derivative_step(dt) - drift_lp_dps_);
    if (t_s - unconverged_since_s_ >= 3.0 * p_.start_bias_tau_s && std::abs(drift_lp_dps_) < p_.converged_drift_dps) {
      converged_ = true;
      trusted_null_ = null_;
    }
  }

  void accumulate_init(double ax, double ay, double gz, double t_s) noexcept {
    sum_ax_ += ax;
    sum_ay_ += ay;
    init_.add(ax, ay, gz);
    const double n = static_cast<double>(init_.n);
    null_ = trusted_null_ = init_.ref_gz + init_.dg / n;
    if (init_.n < init_samples_) return;
    // End of initialisation: tilt, null and the noise that the rest thresholds scale.
    gyro_noise_dps_ = std::sqrt(std::max(0.0, init_.gyro_var()));
    accel_noise_g_ = std::sqrt(std::max(0.0, init_.accel_var()));
    const bool still = gyro_noise_dps_ <= p_.rest_gyro_max_dps / p_.rest_noise_factor &&
                       accel_noise_g_ <= p_.rest_accel_max_g / p_.rest_noise_factor;
    if (!still && tracking_) {
      // A window in motion yields no null: the prior (a loaded state, set_null_dps(), else 0) and
      // the tilt tracked since the first sample carry on until the null converges.
      null_ = trusted_null_ = prior_null_;
      converged_ = false;
      unconverged_since_s_ = t_s;
      drift_lp_dps_ = 0.0;
      return;
    }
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
    // In O(1) where the window certainly moves (the two passes would find the same): most checks in motion.
    if (rest_.certainly_moving(gyro_threshold(), accel_threshold())) {
      leave_rest();
      return false;
    }
    const detail::RestStats st = rest_.stats();
    // Mean rate corrected by the accelerometer's own slope: postural sway at rest is not bias.
    const double rest_bias = st.gyro_mean_dps - st.accel_tilt_slope_dps;
    // Not converged, there is no trusted null yet to bound the rest estimate by.
    const bool still = st.gyro_sd_dps < gyro_threshold() && st.accel_sd_g < accel_threshold() &&
                       (!converged_ || std::abs(rest_bias - trusted_null_) <= p_.bias_bound_dps);
    if (!still) {
      leave_rest();
      return false;
    }
    // The noise follows the rest windows slowly (a minimum over windows would be biased low and
    // make the thresholds shrink).
    const double gn = noise_gain_;
    gyro_noise_dps_ += gn * (st.gyro_sd_dps - gyro_noise_dps_);
    accel_noise_g_ += gn * (st.accel_sd_g - accel_noise_g_);
    if (!at_rest_) {
      at_rest_ = true;
      rest_since_s_ = t_s;
      if (!converged_) {
        // The window in motion measured no noise: the first rest's SDs set the thresholds.
        gyro_noise_dps_ = st.gyro_sd_dps;
        accel_noise_g_ = st.accel_sd_g;
      }
    }
    rest_gyro_mean_ = st.gyro_mean_dps;
    const double g = rest_null_gain_;
    null_ = converged_ ? clamp_null(null_ + g * (rest_bias - null_)) : null_ + g * (rest_bias - null_);
    if (t_s - rest_since_s_ >= p_.trusted_rest_s) {
      trusted_null_ = null_;
      converged_ = true;  // a start in motion converges at its first trusted rest
    }
    return true;
  }

  SegmentOutput<Scalar> output(std::uint32_t flags, double rate, double correction) const noexcept {
    return {static_cast<Scalar>(tilt_deg()), static_cast<Scalar>(rate), static_cast<Scalar>(null_),
            static_cast<Scalar>(correction), flags};
  }

  static constexpr double kNoiseTau_s = 20.0;

  RobustParams p_;
  RobustLimits lim_;
  // Gains of the rest test's two low-passes (per check), fixed by the parameters.
  double noise_gain_{-std::expm1(-p_.rest_check_period_s / kNoiseTau_s)};
  double rest_null_gain_{-std::expm1(-p_.rest_check_period_s / p_.rest_null_tau_s)};
  // The correction's gain for the last (dt, τ): a cache, not state (NaN: nothing cached).
  double memo_dt_{std::numeric_limits<double>::quiet_NaN()};
  double memo_tau_{std::numeric_limits<double>::quiet_NaN()};
  double memo_k_{0.0};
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
  detail::StillnessSums init_{};     ///< the initialisation window's deviation sums (and its count, n)
  double sum_ax_{0.0}, sum_ay_{0.0};  ///< and its raw specific-force sums, for the initial tilt
  bool converged_{true};        ///< false from a window in motion until converged (kUncertain)
  bool tracking_{false};        ///< tilt tracking started inside the initialisation window
  double prior_null_{0.0};      ///< the null a window in motion falls back to
  double unconverged_since_s_{std::numeric_limits<double>::infinity()};
  double drift_lp_dps_{0.0};    ///< low-passed drift of the correction while not converged
  double settled_from_s_{-std::numeric_limits<double>::infinity()};  ///< 3 tau_motion_s after recovering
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
