// SPDX-License-Identifier: MIT
#pragma once
/// @file inclination.hpp
/// 3-D inclination of one segment from a 6-axis IMU (3-axis accelerometer, 3-axis gyroscope) at
/// any mounting: the world's up direction in the sensor's own axes, the angle of the sensor's x
/// axis from vertical, and the gyro bias on three axes.
///
/// The method follows the ideas of the 6D part of D. Laidig and T. Seel, "VQF: Highly accurate IMU
/// orientation estimation with bias estimation and magnetic disturbance rejection", Information
/// Fusion 91:187–204, 2023 (doi:10.1016/j.inffus.2022.10.014), written here from the paper:
///
/// - **Strapdown integration.** The bias-corrected gyro is integrated exactly (per sample, the
///   rotation vector ω·dt) into q_gyr, the orientation of the sensor in a frame I that is inertial
///   up to the integration drift.
/// - **Inclination correction in the near-inertial frame.** The specific force is rotated into I and
///   low-passed there (second-order Butterworth, time constant tau_acc_s). In an inertial frame
///   every acceleration of the sensor averages out over an interval that begins and ends at the same
///   velocity, so the low-passed vector tends to gravity even under sustained motion, where a
///   low-passed specific force in sensor axes does not. A heading-free correction q_inc rotates it
///   onto vertical; the estimate is q = q_inc ⊗ q_gyr.
/// - **Rest detection.** The gyro and the accelerometer are each low-passed (rest_filter_tau_s);
///   while every sample stays within rest_gyro_dps and rest_accel_g of its low-pass for
///   rest_min_s, the segment is at rest (kAtRest) and the bias approaches the low-passed gyro.
/// - **Bias in motion.** A bias error δb makes I drift at R·δb; the correction then turns at the
///   low-passed image of that drift, c = −LP(R)·δb (only its horizontal part is seen). The bias
///   follows that relation back, b ← b − (1/τ_b)·(R_inc LP(R))ᵀ·v for each correction v, on every
///   axis that is horizontal at some time; the vertical axis of the moment is unobservable.
///
/// Start-anywhere: no still start is assumed. For the first tau_acc_s the low-pass output is the
/// running mean of the inertial-frame specific force (the first sample snaps the inclination to the
/// accelerometer, later ones average); the output is flagged kInitialising and kUncertain meanwhile.
///
/// update() is noexcept and allocation free; all state is double whatever Scalar is, in a plain,
/// trivially copyable InclinationState (get_state(), set_state(), reset()).
///
/// Kept as one header because everything in it belongs to the one estimator: its sample, parameter,
/// output and state types, the estimator, and the offline form that runs it forwards and backwards.

#include "gyrogonio/detail/lowpass2.hpp"
#include "gyrogonio/detail/quat.hpp"
#include "gyrogonio/params.hpp"
#include "gyrogonio/sample.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <cstddef>
#include <span>
#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace gyrogonio {

/// Parameters of the 3-D inclination estimator. Physical and sample-rate independent.
struct InclinationParams {
  double tau_acc_s{3.0};            ///< time constant of the inertial-frame accelerometer low-pass. Default 3 s (VQF's)
  double rest_filter_tau_s{0.5};    ///< low-pass of the rest test's reference signals. Default 0.5 s
  double rest_gyro_dps{2.0};        ///< rest: |gyro − its low-pass| below this. Default 2 °/s
  double rest_accel_g{0.05};        ///< rest: |acc − its low-pass| below this. Default 0.05 g
  double rest_min_s{1.5};           ///< the rest test must hold this long. Default 1.5 s
  double rest_bias_tau_s{2.0};      ///< at rest the bias approaches the low-passed gyro with this. Default 2 s
  double bias_motion_tau_s{10.0};   ///< bias from the correction in motion, time constant; 0 = off. Default 10 s
  double bias_max_dps{5.0};         ///< every bias component stays within ± this (and a rest needs |LP gyro| below it). Default 5 °/s
  double reconverge_s{1.5};         ///< kUncertain is held this long after a saturated gyro sample or a gap. Default 1.5 s
  double max_gap_s{0.25};           ///< a dt above this is a gap (kTimeGap). Default 0.25 s
  double gyro_range_dps{std::numeric_limits<double>::infinity()};  ///< gyro full scale. Default: none
  double accel_range_g{std::numeric_limits<double>::infinity()};   ///< accelerometer full scale. Default: none
  double saturation_margin{0.005};  ///< |x| >= (1 − margin)·range counts as clipped. Default 0.005
  /// The output is the orientation carried this far ahead by the current rate (negative: back),
  /// for a sensor whose samples are late on their time stamps (a MEMS filter's group delay; the
  /// clock skew to a reference system). The state is not changed. Default 0 s (a sensor property:
  /// docs/six-axis.md measures it for the BROAD IMU).
  double output_lead_s{0.0};

  /// Throws std::invalid_argument naming the parameter, its value and the allowed range.
  void validate(double sample_rate_hz) const {
    using detail::require;
    const char* seg = "inclination";
    detail::require_sample_rate(seg, sample_rate_hz);
    const double dt = 1.0 / sample_rate_hz;
    // A second-order low-pass of time constant τ has fc = √2/(2πτ); it must lie below Nyquist.
    const double min_tau = 2.0 * std::numbers::sqrt2 / (2.0 * std::numbers::pi) * dt * 1.01;
    auto tau = [&](const char* name, double v) {
      if (std::isfinite(v) && v >= min_tau && v <= 3600.0) return;  // the message only when it is needed
      std::ostringstream r;
      r << min_tau << " s (cut-off below Nyquist at " << sample_rate_hz << " Hz) <= " << name << " <= 3600 s";
      require(false, seg, name, v, r.str().c_str());
    };
    tau("tau_acc_s", tau_acc_s);
    tau("rest_filter_tau_s", rest_filter_tau_s);
    require(std::isfinite(rest_gyro_dps) && rest_gyro_dps > 0.0, seg, "rest_gyro_dps", rest_gyro_dps,
            "0 < rest_gyro_dps (finite)");
    require(std::isfinite(rest_accel_g) && rest_accel_g > 0.0, seg, "rest_accel_g", rest_accel_g,
            "0 < rest_accel_g (finite)");
    require(std::isfinite(rest_min_s) && rest_min_s >= 0.0 && rest_min_s <= 3600.0, seg, "rest_min_s", rest_min_s,
            "0 <= rest_min_s <= 3600 s");
    require(std::isfinite(rest_bias_tau_s) && rest_bias_tau_s >= dt && rest_bias_tau_s <= 3600.0, seg,
            "rest_bias_tau_s", rest_bias_tau_s, "one sample period <= rest_bias_tau_s <= 3600 s");
    require(std::isfinite(bias_motion_tau_s) && (bias_motion_tau_s == 0.0 || bias_motion_tau_s >= dt) &&
                bias_motion_tau_s <= 1e6,
            seg, "bias_motion_tau_s", bias_motion_tau_s, "0 (off) or one sample period <= bias_motion_tau_s <= 1e6 s");
    require(std::isfinite(bias_max_dps) && bias_max_dps >= 0.0 && bias_max_dps <= 1000.0, seg, "bias_max_dps",
            bias_max_dps, "0 <= bias_max_dps <= 1000 °/s");
    require(std::isfinite(reconverge_s) && reconverge_s >= 0.0 && reconverge_s <= 3600.0, seg, "reconverge_s",
            reconverge_s, "0 <= reconverge_s <= 3600 s");
    require(max_gap_s > dt && !std::isnan(max_gap_s), seg, "max_gap_s", max_gap_s, "max_gap_s > one sample period");
    require(gyro_range_dps > 0.0 && !std::isnan(gyro_range_dps), seg, "gyro_range_dps", gyro_range_dps,
            "> 0 (inf: none)");
    require(accel_range_g > 0.0 && !std::isnan(accel_range_g), seg, "accel_range_g", accel_range_g,
            "> 0 (inf: none)");
    require(std::isfinite(saturation_margin) && saturation_margin >= 0.0 && saturation_margin < 0.5, seg,
            "saturation_margin", saturation_margin, "0 <= saturation_margin < 0.5");
    require(std::isfinite(output_lead_s) && std::abs(output_lead_s) <= 1.0, seg, "output_lead_s", output_lead_s,
            "-1 s <= output_lead_s <= 1 s");
  }
};

/// What the inclination estimator reports for one sample.
template <class Scalar>
struct InclinationOutput {
  std::array<Scalar, 3> up{Scalar(0), Scalar(0), Scalar(1)};  ///< world up in sensor axes (unit vector)
  Scalar tilt_deg{};           ///< angle of the sensor's x axis (the segment, conventions.md) from vertical, 0–180°
  Scalar sagittal_tilt_deg{};  ///< atan2(−up_y, up_x): the planar tilt of conventions.md when the motion is planar
  std::array<Scalar, 3> rate_dps{};  ///< bias-corrected angular rate used for this sample, °/s
  std::array<Scalar, 3> bias_dps{};  ///< gyro bias estimate after this sample, °/s
  std::uint32_t flags{};             ///< Flag bits (sample.hpp)
};

/// Everything the estimator remembers: plain data, copyable, for get_state()/set_state().
struct InclinationState {
  detail::Quat q_gyr{detail::kQuatIdentity};  ///< sensor → near-inertial frame I
  detail::Quat q_inc{detail::kQuatIdentity};  ///< I → world (heading-free correction)
  detail::Vec3 bias_dps{};                    ///< gyro bias
  detail::Lowpass2State<3> acc_lp{};          ///< specific force in I
  detail::Lowpass2State<9> rot_lp{};          ///< rotation matrix of q_gyr (the bias model's regressor)
  detail::Vec3 acc_lp_out{0.0, 0.0, 1.0};     ///< last low-passed specific force in I, g
  detail::Mat3 rot_lp_out{1, 0, 0, 0, 1, 0, 0, 0, 1};
  detail::Vec3 init_sum{};                    ///< running sum of the specific force in I (start)
  double init_n{0.0};
  double init_elapsed_s{0.0};
  detail::Lowpass2State<3> rest_gyro_lp{};
  detail::Lowpass2State<3> rest_acc_lp{};
  detail::Vec3 rest_gyro_out{};                ///< last low-passed gyro, °/s
  double rest_time_s{0.0};
  bool at_rest{false};
  bool started{false};
  bool have_time{false};
  double t_prev_s{0.0};
  double recover_until_s{-std::numeric_limits<double>::infinity()};
  detail::Vec3 last_rate_dps{};
  detail::Vec3 prev_gyro_dps{};  ///< the last valid gyro sample (the trapezoidal rule's left end)
  bool have_prev_gyro{false};
};

/// Sets `o.up` to the unit vector along `up` and the two tilts from it.
template <class Scalar>
void set_tilts(InclinationOutput<Scalar>& o, const detail::Vec3& up) noexcept {
  const double len = detail::norm3(up);
  const detail::Vec3 u = len > 0.0 ? detail::Vec3{up[0] / len, up[1] / len, up[2] / len} : detail::Vec3{0, 0, 1};
  for (int i = 0; i < 3; ++i) o.up[i] = static_cast<Scalar>(u[i]);
  o.tilt_deg = static_cast<Scalar>(std::acos(std::clamp(u[0], -1.0, 1.0)) * 180.0 / std::numbers::pi);
  o.sagittal_tilt_deg = static_cast<Scalar>(std::atan2(-u[1], u[0]) * 180.0 / std::numbers::pi);
}

/// 3-D inclination of one segment (see the file comment). Scalar is the type of the samples and of
/// the outputs; the state is double.
template <class Scalar>
class InclinationEstimator {
  static_assert(std::is_floating_point_v<Scalar>, "InclinationEstimator needs a floating-point Scalar");

 public:
  using scalar_type = Scalar;

  /// Validates `p` (std::invalid_argument names the parameter and its range).
  InclinationEstimator(const InclinationParams& p, double sample_rate_hz)
      : p_((p.validate(sample_rate_hz), p)), dt_nominal_s_(1.0 / sample_rate_hz),
        acc_c_(detail::Lowpass2Coeffs::from_tau(p.tau_acc_s, sample_rate_hz)),
        rest_c_(detail::Lowpass2Coeffs::from_tau(p.rest_filter_tau_s, sample_rate_hz)) {
    gyro_clip_ = p_.gyro_range_dps * (1.0 - p_.saturation_margin);
    accel_clip_ = p_.accel_range_g * (1.0 - p_.saturation_margin);
  }

  [[nodiscard]] const InclinationParams& params() const noexcept { return p_; }
  [[nodiscard]] const InclinationState& get_state() const noexcept { return s_; }
  void set_state(const InclinationState& s) noexcept { s_ = s; }
  void reset() noexcept { s_ = InclinationState{}; }

  /// One sample at time t_s (seconds; need not be uniform).
  InclinationOutput<Scalar> update(double t_s, const ImuSample<Scalar>& in) noexcept {
    std::uint32_t flags = 0;
    if (!std::isfinite(t_s) || (s_.have_time && !(t_s > s_.t_prev_s))) {
      return output(flags | kTimeNonIncreasing | status_flags(t_s), s_.last_rate_dps);
    }
    double dt = dt_nominal_s_;
    if (s_.have_time) {
      dt = t_s - s_.t_prev_s;
      if (dt > p_.max_gap_s) {
        flags |= kTimeGap;
        dt = dt_nominal_s_;
        s_.recover_until_s = t_s + p_.reconverge_s;
        s_.rest_time_s = 0.0;
        s_.at_rest = false;
      }
    }
    s_.t_prev_s = t_s;
    s_.have_time = true;

    const detail::Vec3 g{static_cast<double>(in.gx_dps), static_cast<double>(in.gy_dps),
                         static_cast<double>(in.gz_dps)};
    const detail::Vec3 a{static_cast<double>(in.ax_g), static_cast<double>(in.ay_g), static_cast<double>(in.az_g)};
    const bool gyro_ok = plausible_rate(g[0]) && plausible_rate(g[1]) && plausible_rate(g[2]);
    const bool acc_finite = std::abs(a[0]) <= kMaxPlausibleAccelG && std::abs(a[1]) <= kMaxPlausibleAccelG &&
                            std::abs(a[2]) <= kMaxPlausibleAccelG && detail::norm3(a) > 1e-6;
    if (!gyro_ok || !acc_finite) flags |= kInputNonFinite;
    if (gyro_ok && std::max({std::abs(g[0]), std::abs(g[1]), std::abs(g[2])}) >= gyro_clip_) {
      flags |= kGyroSaturated;
      s_.recover_until_s = t_s + p_.reconverge_s;
    }
    bool acc_ok = acc_finite;
    if (acc_finite && std::max({std::abs(a[0]), std::abs(a[1]), std::abs(a[2])}) >= accel_clip_) {
      flags |= kAccelSaturated;
      acc_ok = false;
    }

    if (!s_.started) {
      if (!(gyro_ok && acc_ok)) return output(flags | kInitialising | kUncertain, {});
      start(a, g);
    }

    // Strapdown integration of the bias-corrected rate.
    detail::Vec3 rate{};
    if (gyro_ok) {
      // Trapezoidal rule: the mean of the interval's two samples (the same in reversed time, which
      // the offline smoother relies on). After a gap or an invalid sample the current one alone.
      const bool pair = s_.have_prev_gyro && !(flags & kTimeGap);
      detail::Vec3 w{};
      for (int i = 0; i < 3; ++i) {
        rate[i] = g[i] - s_.bias_dps[i];
        w[i] = (pair ? 0.5 * (g[i] + s_.prev_gyro_dps[i]) : g[i]) - s_.bias_dps[i];
      }
      const double k = dt * std::numbers::pi / 180.0;
      s_.q_gyr = detail::quat_normalised(
          detail::quat_mul(s_.q_gyr, detail::quat_from_rotvec({w[0] * k, w[1] * k, w[2] * k})));
      s_.prev_gyro_dps = g;
    }
    s_.have_prev_gyro = gyro_ok;
    s_.last_rate_dps = rate;
    const detail::Mat3 r_gyr = detail::quat_matrix(s_.q_gyr);
    s_.rot_lp_out = s_.rot_lp.step(acc_c_, r_gyr);

    // The specific force in I, low-passed (a running mean while starting).
    const bool init = s_.init_elapsed_s < p_.tau_acc_s;
    if (acc_ok) {
      const detail::Vec3 a_i = detail::mat_vec(r_gyr, a);
      if (init) {
        for (int i = 0; i < 3; ++i) s_.init_sum[i] += a_i[i];
        s_.init_n += 1.0;
        for (int i = 0; i < 3; ++i) s_.acc_lp_out[i] = s_.init_sum[i] / s_.init_n;
        s_.acc_lp.settle(acc_c_, s_.acc_lp_out);
      } else {
        s_.acc_lp_out = s_.acc_lp.step(acc_c_, a_i);
      }
    }
    s_.init_elapsed_s += dt;

    // Correction: rotate the low-passed vector, seen in the world frame, onto vertical.
    const detail::Vec3 v_corr = correct();

    // Rest detection on the raw signals.
    update_rest(g, a, gyro_ok && acc_ok && !(flags & kGyroSaturated), dt, flags);

    if (s_.at_rest) {
      const double k = -std::expm1(-dt / p_.rest_bias_tau_s);
      const detail::Vec3 lp = s_.rest_gyro_out;
      for (int i = 0; i < 3; ++i) s_.bias_dps[i] = clamp_bias(s_.bias_dps[i] + k * (lp[i] - s_.bias_dps[i]));
    } else if (p_.bias_motion_tau_s > 0.0 && !init && acc_ok && gyro_ok && !recovering(t_s)) {
      // c = −LP(R)·δb in I; in the world frame the regressor is R_inc·LP(R).
      const detail::Mat3 r_inc = detail::quat_matrix(s_.q_inc);
      const detail::Vec3 w = detail::mat_t_vec(r_inc, v_corr);             // correction in I
      const detail::Vec3 db = detail::mat_t_vec(s_.rot_lp_out, w);          // LP(R)ᵀ · c
      const double k = -180.0 / std::numbers::pi / p_.bias_motion_tau_s;
      for (int i = 0; i < 3; ++i) s_.bias_dps[i] = clamp_bias(s_.bias_dps[i] + k * db[i]);
    }
    if (init) flags |= kInitialising;
    return output(flags | status_flags(t_s), rate);
  }

 private:
  void start(const detail::Vec3& a, const detail::Vec3& g) noexcept {
    s_.started = true;
    s_.q_gyr = detail::kQuatIdentity;
    s_.q_inc = detail::kQuatIdentity;
    s_.rot_lp.settle(acc_c_, detail::quat_matrix(s_.q_gyr));
    s_.rest_gyro_lp.settle(rest_c_, g);
    s_.rest_acc_lp.settle(rest_c_, a);
    s_.rest_gyro_out = g;
    s_.init_sum = {};
    s_.init_n = 0.0;
    s_.init_elapsed_s = 0.0;
  }

  /// Applies the inclination correction; returns its rotation vector in the world frame (radians).
  detail::Vec3 correct() noexcept {
    detail::Vec3 n = detail::rotate(s_.q_inc, s_.acc_lp_out);
    const double len = detail::norm3(n);
    if (!(len > 1e-9)) return {};
    for (auto& x : n) x /= len;
    detail::Quat qc;
    if (n[2] > -1.0 + 1e-9) {
      const double w = std::sqrt((1.0 + n[2]) / 2.0);
      qc = {w, n[1] / (2.0 * w), -n[0] / (2.0 * w), 0.0};
    } else {
      qc = {0.0, 1.0, 0.0, 0.0};  // upside down: half a turn about x
    }
    s_.q_inc = detail::quat_normalised(detail::quat_mul(qc, s_.q_inc));
    const double sv = std::sqrt(qc[1] * qc[1] + qc[2] * qc[2]);
    if (sv < 1e-15) return {};
    const double angle = 2.0 * std::atan2(sv, qc[0]);
    return {qc[1] / sv * angle, qc[2] / sv * angle, 0.0};
  }

  void update_rest(const detail::Vec3& g, const detail::Vec3& a, bool clean, double dt,
                   std::uint32_t& flags) noexcept {
    (void)flags;
    if (!clean) {
      s_.rest_time_s = 0.0;
      s_.at_rest = false;
      return;
    }
    s_.rest_gyro_out = s_.rest_gyro_lp.step(rest_c_, g);
    const detail::Vec3 alp = s_.rest_acc_lp.step(rest_c_, a);
    double dg = 0.0, da = 0.0, lpg = 0.0;
    for (int i = 0; i < 3; ++i) {
      dg += (g[i] - s_.rest_gyro_out[i]) * (g[i] - s_.rest_gyro_out[i]);
      da += (a[i] - alp[i]) * (a[i] - alp[i]);
      lpg = std::max(lpg, std::abs(s_.rest_gyro_out[i]));
    }
    const bool still = dg < p_.rest_gyro_dps * p_.rest_gyro_dps && da < p_.rest_accel_g * p_.rest_accel_g &&
                       lpg <= p_.bias_max_dps;
    s_.rest_time_s = still ? s_.rest_time_s + dt : 0.0;
    s_.at_rest = still && s_.rest_time_s >= p_.rest_min_s;
  }

  double clamp_bias(double b) const noexcept { return std::clamp(b, -p_.bias_max_dps, p_.bias_max_dps); }
  bool recovering(double t_s) const noexcept { return t_s < s_.recover_until_s; }

  std::uint32_t status_flags(double t_s) const noexcept {
    std::uint32_t f = 0;
    if (s_.at_rest) f |= kAtRest;
    if (!s_.started || s_.init_elapsed_s < p_.tau_acc_s || recovering(t_s)) f |= kUncertain;
    if (!s_.started) f |= kInitialising;
    return f;
  }

  InclinationOutput<Scalar> output(std::uint32_t flags, const detail::Vec3& rate) const noexcept {
    InclinationOutput<Scalar> o;
    detail::Quat q = detail::quat_mul(s_.q_inc, s_.q_gyr);
    if (p_.output_lead_s != 0.0) {
      const double k = p_.output_lead_s * std::numbers::pi / 180.0;
      q = detail::quat_mul(q, detail::quat_from_rotvec({rate[0] * k, rate[1] * k, rate[2] * k}));
    }
    const detail::Mat3 m = detail::quat_matrix(q);
    // Up in sensor axes: the third row of the sensor → world matrix.
    const detail::Vec3 up{m[6], m[7], m[8]};
    for (int i = 0; i < 3; ++i) {
      o.rate_dps[i] = static_cast<Scalar>(rate[i]);
      o.bias_dps[i] = static_cast<Scalar>(s_.bias_dps[i]);
    }
    set_tilts(o, up);
    o.flags = flags;
    return o;
  }

  InclinationParams p_;
  double dt_nominal_s_;
  detail::Lowpass2Coeffs acc_c_;
  detail::Lowpass2Coeffs rest_c_;
  double gyro_clip_{};
  double accel_clip_{};
  InclinationState s_{};
};

/// **Offline** (batch) inclination of a whole recording: the online estimator run forwards and, on
/// the time-reversed recording (negated rates, reversed output lead), backwards; the output's up is
/// the normalised sum of the two — or the one pass that is not kUncertain where the other is (its
/// start, after a gap or saturation). Each pass's error comes mostly from its own past (the low-pass
/// lag of the correction, drift since the last rest), so the two are nearly independent and the sum
/// roughly halves their variance. Not causal: for recordings, never for a live stream.
///
/// `out[i]` gets the forward pass's rate, bias and time/input flags; kUncertain and kInitialising
/// only where both passes have them, kAtRest where either has it. The samples need increasing times
/// for the backward pass to see the same intervals; a non-increasing sample is flagged in both.
/// Allocation free; throws std::invalid_argument when the spans differ in length or a parameter is
/// out of range.
template <class Scalar>
void smooth_inclination(const InclinationParams& p, double sample_rate_hz, std::span<const double> t_s,
                        std::span<const ImuSample<Scalar>> in, std::span<InclinationOutput<Scalar>> out) {
  if (t_s.size() != in.size() || out.size() != in.size())
    throw std::invalid_argument("smooth_inclination: t_s, in and out must have the same length");
  const std::size_t n = in.size();
  if (n == 0) return;
  InclinationEstimator<Scalar> fwd(p, sample_rate_hz);
  for (std::size_t i = 0; i < n; ++i) out[i] = fwd.update(t_s[i], in[i]);
  InclinationParams pb = p;
  pb.output_lead_s = -p.output_lead_s;
  InclinationEstimator<Scalar> bwd(pb, sample_rate_hz);
  double t_end = -std::numeric_limits<double>::infinity();  // the latest finite time
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isfinite(t_s[i])) t_end = std::max(t_end, t_s[i]);
  }
  constexpr std::uint32_t kBoth = kUncertain | kInitialising;
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t i = n - 1 - j;
    ImuSample<Scalar> r = in[i];
    r.gx_dps = -r.gx_dps;
    r.gy_dps = -r.gy_dps;
    r.gz_dps = -r.gz_dps;
    const auto b = bwd.update(std::isfinite(t_s[i]) ? t_end - t_s[i] : t_s[i], r);
    auto& o = out[i];
    // Where one pass is uncertain (starting, after a gap or saturation) and the other is not, the
    // certain one alone; otherwise the sum.
    const bool fu = (o.flags & kUncertain) != 0, bu = (b.flags & kUncertain) != 0;
    const double wf = (fu && !bu) ? 0.0 : 1.0, wb = (bu && !fu) ? 0.0 : 1.0;
    const detail::Vec3 up{wf * double(o.up[0]) + wb * double(b.up[0]), wf * double(o.up[1]) + wb * double(b.up[1]),
                          wf * double(o.up[2]) + wb * double(b.up[2])};
    set_tilts(o, up);
    o.flags = (o.flags & ~kBoth) | (o.flags & b.flags & kBoth) | (b.flags & kAtRest);
  }
}

using InclinationEstimatorf = InclinationEstimator<float>;
using InclinationEstimatord = InclinationEstimator<double>;

}  // namespace gyrogonio
