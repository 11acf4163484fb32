#pragma once
/// @file robust.hpp
/// `--method robust`: a continuous-correction knee estimator beside the paper's methods A–F.
///
/// Williamson & Andrews 2001 correct the gyro integral by discrete resets toward the low-passed
/// accelerometer tilt (eqs. 8–9) and re-null only when the accelerometer tilt is still (eqs. 6–7).
/// Under sustained motion the low-passed tilt is itself biased (centripetal and tangential terms do
/// not average out in the cluster frame), and the stillness test depends on an absolute threshold
/// that real accelerometer noise exceeds. This estimator keeps the paper's sensors (a 2-axis
/// accelerometer and one rate gyro per segment) and replaces both mechanisms:
///
/// - **Continuous inclination correction.** The specific force is rotated by the gyro-propagated
///   tilt into a near-inertial frame and low-passed there; the tilt is the gyro tilt corrected so
///   that the low-passed vector is vertical. In the inertial frame every acceleration of the cluster
///   averages to zero over any interval that starts and ends at the same velocity, so the low-pass
///   converges to gravity during continuous swinging, where a low-passed tilt angle does not.
///   This is the planar form of the inclination correction of D. Laidig and T. Seel, "VQF: Highly
///   accurate IMU orientation estimation with bias estimation and magnetic disturbance rejection",
///   Information Fusion 91:187–204, 2023 (doi:10.1016/j.inffus.2022.10.014), written from the idea.
/// - **Rest detection** from the gyro and the accelerometer together, over rest_window_s, with
///   thresholds a factor above each sensor's measured noise; at rest the null moves toward the mean
///   gyro minus the accelerometer tilt's slope (so slow postural sway does not bias it).
/// - **A bias bound** relative to the last trusted null (one held through a long rest), and optional
///   slow bias tracking during motion from the drift of the correction itself (the integral path of
///   a PI complementary filter; off by default, see RobustParams::bias_motion_tau_s).
/// - **Chain compensation.** The cluster's own tangential and centripetal acceleration (from its
///   gyro and the gyro's derivative) and the acceleration of its joint (from the other segment's
///   rate, angular acceleration and the current knee angle) are subtracted from the specific force,
///   for a chain whose hip (or ankle) is taken as fixed. fit_chain_geometry() estimates the
///   distances from a recording.
/// - **Saturation.** A gyro at full scale suspends nulling and marks the tilt kUncertain until the
///   correction has re-converged (reconverge_s, with tau_recover_s); the rate above full scale is
///   bridged by a cubic through the slopes on entry and exit (detail::ClipBridge); clipped
///   accelerometer samples are left out of the correction.
/// - **Alignment.** A static pose of stated angles removes each cluster's mounting offset.

#include "gyrogonio/butterworth.hpp"
#include "gyrogonio/detail/robust_rest.hpp"
#include "gyrogonio/knee.hpp"
#include "gyrogonio/params.hpp"
#include "gyrogonio/sample.hpp"
#include "gyrogonio/segment.hpp"
#include "gyrogonio/tilt.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace gyrogonio {

inline constexpr double kStandardGravity_mps2 = 9.80665;

/// Which joint of the leg the compensation takes as fixed.
enum class ChainModel : std::uint8_t {
  kNone,        ///< no compensation: the specific force is used as measured
  kHipFixed,    ///< hip still (seated swinging, gait with a small hip motion): thigh about the hip, shank about the knee
  kAnkleFixed,  ///< ankle still (sit-to-stand, standing): shank about the ankle, thigh about the knee
};

/// Where the clusters sit. Distances along a segment are measured from its distal joint (thigh:
/// from the knee; shank: from the ankle), offsets along the cluster's y axis. Metres.
struct ChainGeometry {
  double thigh_length_m{0.45};   ///< hip to knee. Default 0.45 m
  double shank_length_m{0.43};   ///< knee to ankle. Default 0.43 m
  double thigh_cluster_m{0.20};  ///< knee to thigh cluster, along the thigh. Default 0.20 m
  double thigh_offset_m{0.0};    ///< thigh cluster off the segment axis, along cluster y. Default 0 m
  double shank_cluster_m{0.20};  ///< ankle to shank cluster, along the shank. Default 0.20 m
  double shank_offset_m{0.0};    ///< shank cluster off the segment axis, along cluster y. Default 0 m
};

/// Parameters of the robust method. Physical and rate independent; defaults documented.
struct RobustParams {
  double init_window_s{1.0};      ///< initial tilt, null and sensor noise measured over this (the subject still). Default 1 s
  double tau_motion_s{1.0};       ///< correction time constant while moving. Default 1 s
  double tau_rest_s{1.0};         ///< correction time constant at rest (a shorter one measured no better). Default 1 s
  double tau_recover_s{1.0};      ///< correction time constant after saturation or a time gap. Default 1 s
  double reconverge_s{1.5};       ///< kUncertain is held this long after the last saturated sample or gap. Default 1.5 s
  double rest_window_s{1.0};      ///< rest-detection window. Default 1 s
  double rest_check_period_s{0.1};  ///< the rest test runs this often. Default 0.1 s
  double rest_noise_factor{2.0};  ///< rest if the windowed SDs are below this times the measured noise. Default 2
  double rest_gyro_min_dps{0.05}; ///< floor of the gyro threshold (a quantised, noise-free gyro). Default 0.05 °/s
  double rest_gyro_max_dps{5.0};  ///< ceiling of the gyro threshold. Default 5 °/s
  double rest_accel_min_g{0.001}; ///< floor of the accelerometer threshold. Default 0.001 g
  double rest_accel_max_g{0.05};  ///< ceiling of the accelerometer threshold. Default 0.05 g
  double rest_null_tau_s{2.0};    ///< at rest the null approaches the rest estimate with this time constant. Default 2 s
  double trusted_rest_s{3.0};     ///< a rest this long makes the null "trusted" (the bound's centre). Default 3 s
  double bias_bound_dps{1.5};     ///< the null stays within this of the last trusted null. Default 1.5 °/s
  double bias_motion_tau_s{0.0};  ///< slow bias tracking during motion, time constant; 0 = off. Default off (see docs/robust.md; 60 s suits a gyro drifting ~1 °/s per minute)
  bool bridge_clipped_gyro{true}; ///< estimate the rate above full scale while clipped (detail::ClipBridge). Default on
  double saturation_margin{0.005};///< |x| >= (1 − margin)·range counts as clipped (ADC codes stop below full scale). Default 0.005
  ChainModel chain{ChainModel::kHipFixed};  ///< specific-force compensation. Default hip fixed (see docs/robust.md)
  ChainGeometry geometry{};       ///< cluster distances for the compensation
  double angular_accel_lowpass_hz{15.0};  ///< low-pass on the differentiated gyro used by the compensation. Default 15 Hz
  bool align_at_start{false};     ///< remove mounting offsets at the end of the initialisation window. Default off
  double align_knee_deg{0.0};     ///< the stated knee flexion of that pose (0 standing straight). Default 0°
  double align_shank_tilt_deg{0.0};  ///< the stated shank tilt of that pose (0 vertical). Default 0°

  /// Throws std::invalid_argument naming the parameter, its value and the allowed range.
  void validate(double sample_rate_hz) const {
    using detail::require;
    const char* seg = "robust";
    require(std::isfinite(sample_rate_hz) && sample_rate_hz > 0.0 && sample_rate_hz <= 1e6, seg, "sample_rate_hz",
            sample_rate_hz, "0 < sample_rate_hz <= 1e6");
    const double min_s = 1.0 / sample_rate_hz;
    auto positive_time = [&](const char* name, double v, double samples) {
      std::ostringstream r;
      r << samples << " sample(s) (" << samples * min_s << " s) <= " << name << " <= 3600 s";
      require(std::isfinite(v) && v >= samples * min_s * (1.0 - 1e-9) && v <= 3600.0 &&
                  detail::samples_in(v, sample_rate_hz) <= detail::kMaxWindowSamples,
              seg, name, v, r.str().c_str());
    };
    positive_time("init_window_s", init_window_s, 1);
    positive_time("tau_motion_s", tau_motion_s, 1);
    positive_time("tau_rest_s", tau_rest_s, 1);
    positive_time("tau_recover_s", tau_recover_s, 1);
    positive_time("rest_window_s", rest_window_s, 3);
    positive_time("rest_check_period_s", rest_check_period_s, 1);
    require(std::isfinite(reconverge_s) && reconverge_s >= 0.0 && reconverge_s <= 3600.0, seg, "reconverge_s",
            reconverge_s, "0 <= reconverge_s <= 3600 s");
    require(std::isfinite(rest_noise_factor) && rest_noise_factor >= 1.0 && rest_noise_factor <= 100.0, seg,
            "rest_noise_factor", rest_noise_factor, "1 <= rest_noise_factor <= 100");
    require(std::isfinite(rest_gyro_min_dps) && rest_gyro_min_dps > 0.0, seg, "rest_gyro_min_dps", rest_gyro_min_dps,
            "0 < rest_gyro_min_dps");
    require(std::isfinite(rest_gyro_max_dps) && rest_gyro_max_dps >= rest_gyro_min_dps, seg, "rest_gyro_max_dps",
            rest_gyro_max_dps, "rest_gyro_min_dps <= rest_gyro_max_dps (finite)");
    require(std::isfinite(rest_accel_min_g) && rest_accel_min_g > 0.0, seg, "rest_accel_min_g", rest_accel_min_g,
            "0 < rest_accel_min_g");
    require(std::isfinite(rest_accel_max_g) && rest_accel_max_g >= rest_accel_min_g, seg, "rest_accel_max_g",
            rest_accel_max_g, "rest_accel_min_g <= rest_accel_max_g (finite)");
    positive_time("rest_null_tau_s", rest_null_tau_s, 1);
    require(std::isfinite(trusted_rest_s) && trusted_rest_s >= 0.0 && trusted_rest_s <= 3600.0, seg,
            "trusted_rest_s", trusted_rest_s, "0 <= trusted_rest_s <= 3600 s");
    require(std::isfinite(bias_bound_dps) && bias_bound_dps >= 0.0, seg, "bias_bound_dps", bias_bound_dps,
            "0 <= bias_bound_dps (finite)");
    require(std::isfinite(bias_motion_tau_s) && (bias_motion_tau_s == 0.0 || bias_motion_tau_s >= min_s), seg,
            "bias_motion_tau_s", bias_motion_tau_s, "0 (off) or >= one sample period");
    require(std::isfinite(saturation_margin) && saturation_margin >= 0.0 && saturation_margin < 0.5, seg,
            "saturation_margin", saturation_margin, "0 <= saturation_margin < 0.5");
    require(chain == ChainModel::kNone || chain == ChainModel::kHipFixed || chain == ChainModel::kAnkleFixed, seg,
            "chain", static_cast<double>(chain), "none (0), hip (1) or ankle (2)");
    auto length = [&](const char* name, double v, bool signed_ok) {
      require(std::isfinite(v) && std::abs(v) <= 5.0 && (signed_ok || v >= 0.0), seg, name, v,
              signed_ok ? "|value| <= 5 m" : "0 <= value <= 5 m");
    };
    length("geometry.thigh_length_m", geometry.thigh_length_m, false);
    length("geometry.shank_length_m", geometry.shank_length_m, false);
    length("geometry.thigh_cluster_m", geometry.thigh_cluster_m, true);
    length("geometry.thigh_offset_m", geometry.thigh_offset_m, true);
    length("geometry.shank_cluster_m", geometry.shank_cluster_m, true);
    length("geometry.shank_offset_m", geometry.shank_offset_m, true);
    std::ostringstream fr;
    fr << "0 < angular_accel_lowpass_hz < sample_rate_hz / 2 = " << sample_rate_hz / 2;
    require(std::isfinite(angular_accel_lowpass_hz) && angular_accel_lowpass_hz > 0.0 &&
                angular_accel_lowpass_hz < sample_rate_hz / 2,
            seg, "angular_accel_lowpass_hz", angular_accel_lowpass_hz, fr.str().c_str());
    require(std::isfinite(align_knee_deg) && std::abs(align_knee_deg) <= 180.0, seg, "align_knee_deg",
            align_knee_deg, "-180 <= align_knee_deg <= 180");
    require(std::isfinite(align_shank_tilt_deg) && std::abs(align_shank_tilt_deg) <= 180.0, seg,
            "align_shank_tilt_deg", align_shank_tilt_deg, "-180 <= align_shank_tilt_deg <= 180");
  }
};

/// Limits of one cluster that the robust method shares with the paper's SegmentParams.
struct RobustLimits {
  double gyro_range_dps{std::numeric_limits<double>::infinity()};
  double accel_range_g{std::numeric_limits<double>::infinity()};
  double max_gap_s{0.25};
  static RobustLimits from(const SegmentParams& p) noexcept { return {p.gyro_range_dps, p.accel_range_g, p.max_gap_s}; }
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
    std::uint32_t flags = 0;
    if (!std::isfinite(t_s) || (have_time_ && !(t_s > t_prev_s_))) {
      return output(flags | kTimeNonIncreasing | status_flags(), last_rate_, 0.0);
    }
    double dt = nominal_dt_s_;
    if (have_time_) {
      dt = t_s - t_prev_s_;
      if (dt > lim_.max_gap_s) {
        flags |= kTimeGap;
        dt = nominal_dt_s_;
        rest_.clear();
        leave_rest();
        bridge_.reset();  // a clip cannot be bridged across unknown motion
        recover_until_s_ = t_s + p_.reconverge_s;
      }
    }
    t_prev_s_ = t_s;
    have_time_ = true;

    const double ax = static_cast<double>(s.ax_g), ay = static_cast<double>(s.ay_g);
    const double gz = static_cast<double>(s.gz_dps);
    // Non-finite or implausible values (sample.hpp) are not used, as in the paper's methods.
    const bool gyro_ok = plausible_rate(gz);
    const bool acc_finite = plausible_accel(ax, ay);
    if (!gyro_ok || !acc_finite) flags |= kInputNonFinite;
    bool gyro_sat = false, acc_sat = false;
    if (gyro_ok && std::abs(gz) >= gyro_clip_) {
      flags |= kGyroSaturated;
      gyro_sat = true;
      recover_until_s_ = t_s + p_.reconverge_s;
    }
    if (acc_finite && (std::abs(ax) >= accel_clip_ || std::abs(ay) >= accel_clip_)) {
      flags |= kAccelSaturated;
      acc_sat = true;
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
    t_prev_s_ = 0.0;
    have_time_ = have_acc_ = false;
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
    if (recovering(t_prev_s_) || !init_still_) f |= kUncertain;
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
  double t_prev_s_{0.0};
  bool have_time_{false};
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

namespace detail {

/// Kinematic (non-gravitational) specific force of both clusters in their own axes, in g, from the
/// segments' rates (rad/s), angular accelerations (rad/s²) and the knee angle Δ = θs − θt (rad).
/// Own terms of a point at distance d from the joint it turns about (along x) and e along y:
/// x: −dω² − eα, y: dα − eω². A segment turning about its proximal joint has d < 0.
struct ChainKinematics {
  double thigh_x_g{0}, thigh_y_g{0}, shank_x_g{0}, shank_y_g{0};
};

inline ChainKinematics chain_kinematics(ChainModel m, const ChainGeometry& g, double wt, double at, double ws,
                                        double as, double knee_rad) noexcept {
  ChainKinematics k;
  if (m == ChainModel::kNone) return k;
  const double wt2 = wt * wt, ws2 = ws * ws;
  const double sd = std::sin(knee_rad), cd = std::cos(knee_rad);
  double tx = 0, ty = 0, sx = 0, sy = 0;
  if (m == ChainModel::kHipFixed) {
    const double dt = -(g.thigh_length_m - g.thigh_cluster_m);  // thigh turns about the hip
    tx = -dt * wt2 - g.thigh_offset_m * at;
    ty = dt * at - g.thigh_offset_m * wt2;
    const double ds = -(g.shank_length_m - g.shank_cluster_m);  // shank about the knee
    sx = -ds * ws2 - g.shank_offset_m * as;
    sy = ds * as - g.shank_offset_m * ws2;
    {
      // The knee moves with the thigh: a = −L_t(α_t v_t − ω_t² u_t), seen in shank axes.
      sx += -g.thigh_length_m * (at * sd - wt2 * cd);
      sy += -g.thigh_length_m * (at * cd + wt2 * sd);
    }
  } else {  // kAnkleFixed
    const double ds = g.shank_cluster_m;  // shank about the ankle
    sx = -ds * ws2 - g.shank_offset_m * as;
    sy = ds * as - g.shank_offset_m * ws2;
    const double dt = g.thigh_cluster_m;  // thigh about the knee, which moves with the shank
    tx = -dt * wt2 - g.thigh_offset_m * at + g.shank_length_m * (-as * sd - ws2 * cd);
    ty = dt * at - g.thigh_offset_m * wt2 + g.shank_length_m * (as * cd - ws2 * sd);
  }
  constexpr double inv_g = 1.0 / kStandardGravity_mps2;
  k.thigh_x_g = tx * inv_g;
  k.thigh_y_g = ty * inv_g;
  k.shank_x_g = sx * inv_g;
  k.shank_y_g = sy * inv_g;
  return k;
}

/// Rate (rad/s) and low-passed angular acceleration (rad/s²) of one segment for the compensation.
/// A step shorter than 1/20 of the nominal period (no real recording has one; the simulator's
/// jitter stays above 1/10) updates the rate but not the acceleration: a difference quotient over
/// a corrupt, near-zero step would throw the compensation by millions of g (finding 11).
class AngularMotion {
 public:
  AngularMotion() = default;
  AngularMotion(double lowpass_hz, double rate_hz)
      : k_(-std::expm1(-2.0 * std::numbers::pi * lowpass_hz / rate_hz)), min_step_s_(0.05 / rate_hz) {}
  void update(double rate_dps, double dt) noexcept {
    const double w = rate_dps * kRadPerDeg;
    if (have_ && dt >= min_step_s_) acc_ += k_ * ((w - w_) / dt - acc_);
    w_ = w;
    have_ = true;
  }
  void reset() noexcept { have_ = false; w_ = acc_ = 0.0; }
  double rate_rps() const noexcept { return w_; }
  double accel_rps2() const noexcept { return acc_; }

 private:
  double k_{1.0};
  double min_step_s_{0.0};
  bool have_{false};
  double w_{0.0}, acc_{0.0};
};

}  // namespace detail

/// The robust method for the knee: two RobustSegmentEstimator coupled through the chain
/// compensation, with the same update() and KneeOutput as methods A–F.
///
/// From KneeParams it takes each cluster's gyro_range_dps, accel_range_g and max_gap_s, and
/// velocity_lowpass_hz; everything else comes from RobustParams.
template <class Scalar>
class RobustKneeEstimator {
  static_assert(std::is_floating_point_v<Scalar>, "RobustKneeEstimator needs a floating-point Scalar");

 public:
  using scalar_type = Scalar;
  using segment_type = RobustSegmentEstimator<Scalar>;

  RobustKneeEstimator(const KneeParams& kp, double sample_rate_hz, const RobustParams& rp = {})
      : thigh_((kp.validate(sample_rate_hz), rp), sample_rate_hz, RobustLimits::from(kp.thigh), "thigh"),
        shank_(rp, sample_rate_hz, RobustLimits::from(kp.shank), "shank"), rp_(rp), nominal_dt_s_(1.0 / sample_rate_hz),
        velocity_lowpass_hz_(kp.velocity_lowpass_hz),
        velocity_filter_(detail::velocity_filter(kp.velocity_lowpass_hz, sample_rate_hz)),
        wt_(rp.angular_accel_lowpass_hz, sample_rate_hz), ws_(rp.angular_accel_lowpass_hz, sample_rate_hz) {}

  KneeOutput<Scalar> update(double t_s, const ClusterSample<Scalar>& thigh, const ClusterSample<Scalar>& shank) noexcept {
    KneeOutput<Scalar> o;
    o.t_s = t_s;
    detail::ChainKinematics kin;
    const bool time_ok = std::isfinite(t_s) && (!have_time_ || t_s > t_prev_s_);
    if (time_ok) {
      const double dt = have_time_ ? t_s - t_prev_s_ : nominal_dt_s_;
      const double gt = static_cast<double>(thigh.gz_dps), gs = static_cast<double>(shank.gz_dps);
      // The same rule as the segments (sample.hpp): a finite but implausible rate (a flipped
      // exponent) is held like NaN, or its derivative overflows the compensation (finding 10).
      wt_.update(plausible_rate(gt) ? gt - thigh_.null_dps() : wt_.rate_rps() * kDegPerRad, dt);
      ws_.update(plausible_rate(gs) ? gs - shank_.null_dps() : ws_.rate_rps() * kDegPerRad, dt);
      if (rp_.chain != ChainModel::kNone && !thigh_.initialising() && !shank_.initialising()) {
        const double knee_rad = (shank_.raw_tilt_deg() - thigh_.raw_tilt_deg()) * kRadPerDeg;
        kin = detail::chain_kinematics(rp_.chain, rp_.geometry, wt_.rate_rps(), wt_.accel_rps2(), ws_.rate_rps(),
                                       ws_.accel_rps2(), knee_rad);
      }
    }
    const bool was_init = thigh_.initialising() || shank_.initialising();
    o.thigh = thigh_.update(t_s, thigh, kin.thigh_x_g, kin.thigh_y_g);
    o.shank = shank_.update(t_s, shank, kin.shank_x_g, kin.shank_y_g);
    if (time_ok) {
      t_prev_s_ = t_s;
      have_time_ = true;
    }
    if (was_init && !thigh_.initialising() && !shank_.initialising() && rp_.align_at_start) {
      align(rp_.align_knee_deg, rp_.align_shank_tilt_deg);
      o.thigh.tilt_deg = static_cast<Scalar>(thigh_.tilt_deg());
      o.shank.tilt_deg = static_cast<Scalar>(shank_.tilt_deg());
    }
    o.knee_deg = static_cast<Scalar>(
        wrap_deg(static_cast<double>(o.shank.tilt_deg) - static_cast<double>(o.thigh.tilt_deg)));
    double vel = static_cast<double>(o.shank.rate_dps) - static_cast<double>(o.thigh.rate_dps);
    if (velocity_lowpass_hz_ > 0.0) {
      if (!velocity_started_) {
        velocity_filter_.reset(vel);
        velocity_started_ = true;
      }
      vel = velocity_filter_.update(vel);
    }
    o.knee_vel_dps = static_cast<Scalar>(vel);
    o.flags = o.thigh.flags | (o.shank.flags << kShankShift);
    return o;
  }

  /// Static-pose alignment: the leg is held still at knee flexion `knee_deg` with the shank at
  /// `shank_tilt_deg` (standing straight: 0, 0; sitting on a chair: about 90, 0). Each cluster's
  /// mounting offset becomes the difference between its current tilt and the stated one.
  void align(double knee_deg = 0.0, double shank_tilt_deg = 0.0) noexcept {
    shank_.align(shank_tilt_deg);
    thigh_.align(shank_tilt_deg - knee_deg);
  }

  void reset() noexcept {
    thigh_.reset();
    shank_.reset();
    wt_.reset();
    ws_.reset();
    have_time_ = false;
    velocity_started_ = false;
  }

  const segment_type& thigh() const noexcept { return thigh_; }
  const segment_type& shank() const noexcept { return shank_; }
  segment_type& thigh() noexcept { return thigh_; }
  segment_type& shank() noexcept { return shank_; }
  const RobustParams& params() const noexcept { return rp_; }

 private:
  segment_type thigh_;
  segment_type shank_;
  RobustParams rp_;
  double nominal_dt_s_;
  double velocity_lowpass_hz_{0.0};
  SosFilter<double> velocity_filter_{};
  bool velocity_started_{false};
  detail::AngularMotion wt_, ws_;
  bool have_time_{false};
  double t_prev_s_{0.0};
};

using RobustKneeEstimatorf = RobustKneeEstimator<float>;
using RobustKneeEstimatord = RobustKneeEstimator<double>;
using RobustSegmentEstimatorf = RobustSegmentEstimator<float>;
using RobustSegmentEstimatord = RobustSegmentEstimator<double>;

/// One recorded sample for fit_chain_geometry(): the clusters' readings and the tilts (from a first
/// pass of the estimator, or a reference), degrees.
struct ChainFitSample {
  double t_s;
  double thigh_ax_g, thigh_ay_g, thigh_gz_dps;
  double shank_ax_g, shank_ay_g, shank_gz_dps;
  double thigh_tilt_deg, shank_tilt_deg;
  double thigh_null_dps{0.0}, shank_null_dps{0.0};
};

/// What fit_chain() found: the geometry, which of its distances were fitted (the rest are kept
/// from the start geometry) and how many samples, and how many of them with each segment moving.
struct ChainFit {
  ChainGeometry geometry;
  bool thigh_length{false}, thigh_cluster{false}, thigh_offset{false};
  bool shank_length{false}, shank_cluster{false}, shank_offset{false};
  std::size_t samples{0}, thigh_moving{0}, shank_moving{0};
};

/// Least-squares estimate of the cluster distances from a recording with motion: the residual
/// specific force (measured − gravity at the given tilt) is linear in the distances, with the
/// rates, angular accelerations (central differences) and knee angle as regressors. Only the
/// combinations the model can see are fitted (e.g. for kHipFixed the hip-to-cluster distance
/// L_t − d_t, the thigh length and the knee-to-shank-cluster distance L_s − d_s); the rest are
/// kept from `start`. A segment that does not move (fewer than 100 samples above 20 °/s) leaves
/// its own distances at `start` (seated swinging fits the shank's, sit-to-stand the thigh's).
/// Samples with a non-finite value or a rate above `max_rate_dps` are skipped.
/// Throws std::invalid_argument when the model is kNone or the motion excites no term.
inline ChainFit fit_chain(ChainModel model, std::span<const ChainFitSample> x, const ChainGeometry& start = {},
                          double max_rate_dps = std::numeric_limits<double>::infinity()) {
  if (model == ChainModel::kNone) throw std::invalid_argument("fit_chain_geometry: model none has no distances");
  // Unknowns: hip/own model   q = [r_t = L_t − d_t, e_t, L_t, r_s = L_s − d_s, e_s]
  //           ankle model     q = [d_t, e_t, L_s, d_s, e_s]
  Eigen::Matrix<double, 5, 5> ata = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Matrix<double, 5, 1> atb = Eigen::Matrix<double, 5, 1>::Zero();
  std::size_t used = 0, moving_t = 0, moving_s = 0;
  constexpr double kMovingRps = 0.35;  // 20 °/s: well above gyro noise
  constexpr std::size_t kMinMoving = 100;
  for (std::size_t i = 1; i + 1 < x.size(); ++i) {
    const auto& a = x[i - 1];
    const auto& b = x[i];
    const auto& c = x[i + 1];
    const double span = c.t_s - a.t_s;
    const double vals[] = {b.thigh_ax_g, b.thigh_ay_g, b.shank_ax_g, b.shank_ay_g, b.thigh_tilt_deg, b.shank_tilt_deg,
                           a.thigh_gz_dps, b.thigh_gz_dps, c.thigh_gz_dps, a.shank_gz_dps, b.shank_gz_dps,
                           c.shank_gz_dps, span};
    bool ok = span > 0.0;
    for (double v : vals) ok = ok && std::isfinite(v);
    if (!ok) continue;
    if (std::abs(b.thigh_gz_dps) > max_rate_dps || std::abs(b.shank_gz_dps) > max_rate_dps ||
        std::abs(a.thigh_gz_dps) > max_rate_dps || std::abs(c.thigh_gz_dps) > max_rate_dps ||
        std::abs(a.shank_gz_dps) > max_rate_dps || std::abs(c.shank_gz_dps) > max_rate_dps) {
      continue;
    }
    const double wt = (b.thigh_gz_dps - b.thigh_null_dps) * kRadPerDeg, ws = (b.shank_gz_dps - b.shank_null_dps) * kRadPerDeg;
    const double at = (c.thigh_gz_dps - a.thigh_gz_dps) * kRadPerDeg / span;
    const double as = (c.shank_gz_dps - a.shank_gz_dps) * kRadPerDeg / span;
    const double tt = b.thigh_tilt_deg * kRadPerDeg, ts = b.shank_tilt_deg * kRadPerDeg, kd = ts - tt;
    const double sd = std::sin(kd), cd = std::cos(kd);
    // residuals in m/s²
    const double g = kStandardGravity_mps2;
    const double rtx = (b.thigh_ax_g - std::cos(tt)) * g, rty = (b.thigh_ay_g + std::sin(tt)) * g;
    const double rsx = (b.shank_ax_g - std::cos(ts)) * g, rsy = (b.shank_ay_g + std::sin(ts)) * g;
    Eigen::Matrix<double, 4, 5> A = Eigen::Matrix<double, 4, 5>::Zero();
    if (model == ChainModel::kAnkleFixed) {
      A.row(0) << -wt * wt, -at, -as * sd - ws * ws * cd, 0, 0;
      A.row(1) << at, -wt * wt, as * cd - ws * ws * sd, 0, 0;
      A.row(2) << 0, 0, 0, -ws * ws, -as;
      A.row(3) << 0, 0, 0, as, -ws * ws;
    } else {
      const double kt = 1.0;
      A.row(0) << wt * wt, -at, 0, 0, 0;
      A.row(1) << -at, -wt * wt, 0, 0, 0;
      A.row(2) << 0, 0, -kt * (at * sd - wt * wt * cd), ws * ws, -as;
      A.row(3) << 0, 0, -kt * (at * cd + wt * wt * sd), -as, -ws * ws;
    }
    if (std::abs(wt) > kMovingRps) ++moving_t;
    if (std::abs(ws) > kMovingRps) ++moving_s;
    const Eigen::Vector4d r(rtx, rty, rsx, rsy);
    ata.noalias() += A.transpose() * A;
    atb.noalias() += A.transpose() * r;
    ++used;
  }
  // Which unknowns the motion excites: a segment's own distances need it to turn; the distance
  // that carries the other joint's acceleration (hip model: L_t; ankle model: L_s) needs the
  // segment it belongs to. Hip: [r_t e_t L_t | r_s e_s]; ankle: [d_t e_t | L_s d_s e_s].
  const bool mt = moving_t >= kMinMoving, ms = moving_s >= kMinMoving;
  const bool ankle = model == ChainModel::kAnkleFixed;
  const bool on[5] = {mt, mt, ankle ? ms : mt, ms, ms};
  Eigen::Matrix<double, 5, 1> q0;  // the start geometry in the unknowns' terms
  if (ankle) {
    q0 << start.thigh_cluster_m, start.thigh_offset_m, start.shank_length_m, start.shank_cluster_m, start.shank_offset_m;
  } else {
    q0 << start.thigh_length_m - start.thigh_cluster_m, start.thigh_offset_m, start.thigh_length_m,
        start.shank_length_m - start.shank_cluster_m, start.shank_offset_m;
  }
  int idx[5];
  int k = 0;
  for (int i = 0; i < 5; ++i) {
    if (on[i]) idx[k++] = i;
  }
  auto refuse = [&] {
    throw std::invalid_argument("fit_chain_geometry: the recording does not excite the chain (" +
                                std::to_string(used) + " usable samples, " + std::to_string(moving_t) + " with the thigh and " +
                                std::to_string(moving_s) + " with the shank above 20 deg/s; at least " +
                                std::to_string(kMinMoving) + " with one of them are needed)");
  };
  if (used < 10 || k == 0) refuse();
  // Solve for the excited unknowns with the others held at q0: A_ee q_e = b_e − A_ef q0_f.
  Eigen::MatrixXd a(k, k);
  Eigen::VectorXd b(k);
  for (int r = 0; r < k; ++r) {
    b(r) = atb(idx[r]);
    for (int c = 0; c < 5; ++c) {
      if (!on[c]) b(r) -= ata(idx[r], c) * q0(c);
    }
    for (int c = 0; c < k; ++c) a(r, c) = ata(idx[r], idx[c]);
  }
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(a);
  const double trace = a.trace();
  if (!(trace > 0.0) || ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-9 * trace)) refuse();
  const Eigen::VectorXd qe = ldlt.solve(b);
  Eigen::Matrix<double, 5, 1> q = q0;
  for (int r = 0; r < k; ++r) q(idx[r]) = qe(r);
  ChainFit fit;
  fit.samples = used;
  fit.thigh_moving = moving_t;
  fit.shank_moving = moving_s;
  ChainGeometry& out = fit.geometry;
  out = start;
  if (ankle) {
    fit.thigh_cluster = on[0];
    fit.thigh_offset = on[1];
    fit.shank_length = on[2];
    fit.shank_cluster = on[3];
    fit.shank_offset = on[4];
    out.thigh_cluster_m = q(0);
    out.thigh_offset_m = q(1);
    out.shank_length_m = q(2);
    out.shank_cluster_m = q(3);
    out.shank_offset_m = q(4);
  } else {
    fit.thigh_length = on[2];
    fit.thigh_cluster = on[0];  // L_t − r_t: both need the thigh to turn
    fit.thigh_offset = on[1];
    fit.shank_cluster = on[3];
    fit.shank_offset = on[4];
    out.thigh_length_m = q(2);
    out.thigh_cluster_m = out.thigh_length_m - q(0);
    out.thigh_offset_m = q(1);
    out.shank_cluster_m = out.shank_length_m - q(3);
    out.shank_offset_m = q(4);
  }
  return fit;
}

/// fit_chain()'s geometry alone.
inline ChainGeometry fit_chain_geometry(ChainModel model, std::span<const ChainFitSample> x,
                                        const ChainGeometry& start = {},
                                        double max_rate_dps = std::numeric_limits<double>::infinity()) {
  return fit_chain(model, x, start, max_rate_dps).geometry;
}

}  // namespace gyrogonio
