// SPDX-License-Identifier: MIT
#pragma once
/// @file robust/params.hpp
/// Parameters of the robust method (robust.hpp): its time constants, rest detection, bias bound,
/// chain model and geometry, alignment; and the limits it shares with the paper's SegmentParams.

#include "gyrogonio/params.hpp"
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace gyrogonio {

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
  double start_bias_tau_s{3.0};   ///< started in motion: the null follows the correction's drift with this time constant until converged. Default 3 s
  double start_bias_max_dps{5.0}; ///< ... within this of the prior null. Default 5 °/s
  double converged_drift_dps{0.2};///< converged once the correction's low-passed drift is below this (after 3 start_bias_tau_s). Default 0.2 °/s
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
    detail::require_sample_rate(seg, sample_rate_hz);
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
    positive_time("start_bias_tau_s", start_bias_tau_s, 1);
    require(std::isfinite(start_bias_max_dps) && start_bias_max_dps >= 0.0, seg, "start_bias_max_dps",
            start_bias_max_dps, "0 <= start_bias_max_dps (finite)");
    require(std::isfinite(converged_drift_dps) && converged_drift_dps > 0.0, seg, "converged_drift_dps",
            converged_drift_dps, "0 < converged_drift_dps (finite)");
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
  /// The limits of any parameters that carry the three (SegmentParams, InclinationParams).
  template <class P>
    requires requires(const P& p) {
      { p.gyro_range_dps } -> std::convertible_to<double>;
      { p.accel_range_g } -> std::convertible_to<double>;
      { p.max_gap_s } -> std::convertible_to<double>;
    }
  static RobustLimits from(const P& p) noexcept {
    return {p.gyro_range_dps, p.accel_range_g, p.max_gap_s};
  }
};

}  // namespace gyrogonio
