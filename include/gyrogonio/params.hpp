// SPDX-License-Identifier: MIT
#pragma once
/// @file params.hpp
/// Physical, sample-rate-independent parameters of one segment's estimator (the paper's values
/// as defaults at any rate), and the coefficients derived from them once per sample rate.

#include "gyrogonio/butterworth.hpp"
#include "gyrogonio/sample.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace gyrogonio {

/// How an auto-reset (eq. 9) treats the stored gyro-tilt history that eq. (8) averages.
enum class ResetRule : std::uint8_t {
  /// The correction is subtracted from the current tilt and from the stored history (one
  /// cumulative offset), so the next checks compare corrected values. The `paper` behaviour.
  kCumulative,
  /// Eq. (9) read literally: only the current tilt changes. The next checks (every 0.1 s, over a
  /// history delayed by gd) still see the uncorrected history and subtract again: UNSTABLE, the
  /// estimate diverges (tens of degrees RMS on a pendulum). Kept only to reproduce that reading.
  kLiteral,
};

/// How the auto-nuller (eqs. 6–7) and the auto-resetter (eq. 8) evaluate their windows at a check.
/// Both give the same decisions, nulls and corrections (tests/lib/test_window_sums.cpp).
enum class WindowSums : std::uint8_t {
  /// Running sums updated at each sample screen each check in O(1); only a check the screen cannot
  /// decide with a rounding-error bound (still, near the threshold, a reset) runs the two-pass sums
  /// below, which then give the null, the correction and the SD. AutoNuller's default.
  kRunning,
  /// A pass over the window at every check, as the paper describes it: the reference, and
  /// AutoResetter's default (a running sum of its differences costs more than it saves).
  kTwoPass,
};

/// Parameters of one segment (thigh or shank). Defaults are Williamson & Andrews 2001 at any rate:
/// their 50, 45, 30 and 10 samples at 100 Hz become seconds here.
struct SegmentParams {
  double init_window_s{0.5};          ///< initial tilt and null averaged over this (eqs. 2–3). Default 0.5 s
  double check_period_s{0.1};         ///< auto-null and auto-reset are checked this often. Default 0.1 s
  double null_window_s{0.45};         ///< stillness window of eq. (6) and null average of eq. (7). Default 0.45 s
  double still_sigma_deg{0.1};        ///< σ of eq. (6): accelerometer-tilt SD below this is "still". Default 0.1°
  /// The initialisation window was still when its gyro SD is at most this (else kInitInMotion; the
  /// robust method's own start test, rest_gyro_max_dps / rest_noise_factor). Default 2.5 °/s
  double init_still_gyro_sd_dps{2.5};
  /// ... and its specific-force SD, sqrt(var ax + var ay), at most this. Default 0.025 g
  double init_still_accel_sd_g{0.025};
  double previous_null_dps{0.0};      ///< methods A/D: the null measured on a previous day. Default 0 °/s
  double reset_window_s{0.3};         ///< averaging window of eqs. (8)–(9). Default 0.3 s
  double reset_threshold_deg{1.0};    ///< λ of eq. (8). Default 1°
  int accel_filter_order{4};          ///< Butterworth order of the accelerometer-tilt low-pass. Default 4
  double accel_filter_hz{2.5};        ///< its cut-off. Default 2.5 Hz (gd = 16 samples at 100 Hz)
  ResetRule reset_rule{ResetRule::kCumulative};  ///< see ResetRule. Default cumulative
  double max_gap_s{0.25};             ///< a dt above this is a gap (kTimeGap). Default 0.25 s
  double gyro_range_dps{std::numeric_limits<double>::infinity()};  ///< full scale (paper: 100 °/s). Default: none
  double accel_range_g{std::numeric_limits<double>::infinity()};   ///< full scale (paper: 2 g). Default: none
  /// Accelerometer tilt by the polynomial fast_atan2 (fast_math.hpp, |error| <= 3.4e-7°) instead of
  /// std::atan2. Default false: std::atan2, the paper-faithful mode.
  bool fast_atan2{false};

  /// Throws std::invalid_argument naming the parameter, its value and the allowed range.
  void validate(double sample_rate_hz, const char* segment = "segment") const;
};

namespace detail {

inline void require(bool ok, const char* segment, const char* name, double value, const char* range) {
  if (ok) return;
  std::ostringstream os;
  os << segment << '.' << name << " = " << value << " is out of range: " << range;
  throw std::invalid_argument(os.str());
}

/// The sample rate every estimator's parameters are validated at: finite, 0 < hz <= 1e6.
inline void require_sample_rate(const char* segment, double sample_rate_hz) {
  require(std::isfinite(sample_rate_hz) && sample_rate_hz > 0.0 && sample_rate_hz <= 1e6, segment, "sample_rate_hz",
          sample_rate_hz, "0 < sample_rate_hz <= 1e6");
}

inline long samples_in(double seconds, double sample_rate_hz) noexcept {
  return std::lround(seconds * sample_rate_hz);
}

inline constexpr long kMaxWindowSamples = 10'000'000;

}  // namespace detail

inline void SegmentParams::validate(double sample_rate_hz, const char* segment) const {
  using detail::require;
  detail::require_sample_rate(segment, sample_rate_hz);
  const double min_s = 1.0 / sample_rate_hz;
  auto window = [&](const char* name, double v, double at_least_samples) {
    std::ostringstream range;
    range << at_least_samples << " sample(s) (" << at_least_samples * min_s << " s at " << sample_rate_hz
          << " Hz) <= " << name << " <= 3600 s";
    const long n = detail::samples_in(v, sample_rate_hz);
    require(std::isfinite(v) && v <= 3600.0 && static_cast<double>(n) >= at_least_samples &&
                n <= detail::kMaxWindowSamples,
            segment, name, v, range.str().c_str());
  };
  window("init_window_s", init_window_s, 1);
  window("check_period_s", check_period_s, 1);
  window("null_window_s", null_window_s, 2);
  window("reset_window_s", reset_window_s, 1);
  require(std::isfinite(still_sigma_deg) && still_sigma_deg > 0.0, segment, "still_sigma_deg", still_sigma_deg,
          "0 < still_sigma_deg (finite)");
  require(std::isfinite(init_still_gyro_sd_dps) && init_still_gyro_sd_dps > 0.0, segment, "init_still_gyro_sd_dps",
          init_still_gyro_sd_dps, "0 < init_still_gyro_sd_dps (finite)");
  require(std::isfinite(init_still_accel_sd_g) && init_still_accel_sd_g > 0.0, segment, "init_still_accel_sd_g",
          init_still_accel_sd_g, "0 < init_still_accel_sd_g (finite)");
  require(std::isfinite(previous_null_dps) && std::abs(previous_null_dps) <= kMaxPlausibleRateDps, segment,
          "previous_null_dps", previous_null_dps, "|previous_null_dps| <= 1e5 (a plausible gyro reading, sample.hpp)");
  require(std::isfinite(reset_threshold_deg) && reset_threshold_deg >= 0.0 && reset_threshold_deg < 180.0,
          segment, "reset_threshold_deg", reset_threshold_deg, "0 <= reset_threshold_deg < 180");
  require(accel_filter_order >= 1 && accel_filter_order <= 8, segment, "accel_filter_order",
          accel_filter_order, "1 <= accel_filter_order <= 8");
  std::ostringstream fr;
  fr << "0 < accel_filter_hz < sample_rate_hz / 2 = " << sample_rate_hz / 2;
  require(std::isfinite(accel_filter_hz) && accel_filter_hz > 0.0 && accel_filter_hz < sample_rate_hz / 2,
          segment, "accel_filter_hz", accel_filter_hz, fr.str().c_str());
  require(reset_rule == ResetRule::kCumulative || reset_rule == ResetRule::kLiteral, segment, "reset_rule",
          static_cast<double>(reset_rule), "cumulative (0) or literal (1)");
  require(max_gap_s > min_s && !std::isnan(max_gap_s), segment, "max_gap_s", max_gap_s,
          "max_gap_s > one sample period");
  require(gyro_range_dps > 0.0, segment, "gyro_range_dps", gyro_range_dps, "gyro_range_dps > 0 (inf: none)");
  require(accel_range_g > 0.0, segment, "accel_range_g", accel_range_g, "accel_range_g > 0 (inf: none)");
}

/// Quantities derived once from SegmentParams and the sample rate.
struct SegmentCoefficients {
  double sample_rate_hz{100.0};
  double nominal_dt_s{0.01};
  long init_samples{50};
  long check_samples{10};
  long null_samples{45};
  long reset_samples{30};
  long group_delay_samples{16};  ///< gd of eq. (8): the accelerometer filter's low-frequency group delay, truncated
  Sos accel_filter{};

  SegmentCoefficients() = default;
  SegmentCoefficients(const SegmentParams& p, double rate_hz, const char* segment = "segment") {
    p.validate(rate_hz, segment);
    sample_rate_hz = rate_hz;
    nominal_dt_s = 1.0 / rate_hz;
    init_samples = detail::samples_in(p.init_window_s, rate_hz);
    check_samples = detail::samples_in(p.check_period_s, rate_hz);
    null_samples = detail::samples_in(p.null_window_s, rate_hz);
    reset_samples = detail::samples_in(p.reset_window_s, rate_hz);
    accel_filter = butterworth_lowpass(p.accel_filter_order, p.accel_filter_hz, rate_hz);
    // The paper truncates 16.6 to gd = 16 at 100 Hz; truncation keeps that at every rate.
    group_delay_samples = static_cast<long>(group_delay_samples_of(accel_filter));
  }

 private:
  static double group_delay_samples_of(const Sos& sos) { return gyrogonio::group_delay_samples(sos); }
};

}  // namespace gyrogonio
