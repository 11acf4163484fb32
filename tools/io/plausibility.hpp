// SPDX-License-Identifier: MIT
#pragma once
/// @file plausibility.hpp
/// Does a trial's start look like what its units and axes say (issue 16)? Fed the converted samples
/// (g, deg/s, segment axes: after units, calibration, axis maps and tilt offsets), it reports at most one
/// warning per kind, and never changes a sample:
///
/// - the accelerometer magnitude over the first kStartWindowS is far from 1 g: m/s² read as g (9.8 "g")
///   or the reverse → `--accel-unit`;
/// - the gyro does not agree with the accelerometer in size or sign: the nulled gyro integral over the
///   first kHorizonS, against the accelerometer tilt change from a still start to the still moment of its
///   largest change (both through the same low-pass, so their lags match; still: the accelerometer tilt
///   within kStillTiltDeg RMS of its low-pass and its magnitude within 0.1 g of 1 g, so that the
///   accelerations of gait do not count), is 1/57 or 57 times it (rad/s read as deg/s or the
///   reverse → `--gyro-unit`) or about −1 times it (a flipped z axis → `--thigh-axes`/`--shank-axes`); or
///   it reads tens of deg/s while the accelerometer is still;
/// - a segment's tilt over the first kStartWindowS, still, is outside what a thigh or a shank does
///   standing or sitting (kThighTiltDeg, kShankTiltDeg) → `--thigh-axes`/`--shank-axes` or a tilt offset;
/// - the sample rate is below kLowRateHz: the time column in milliseconds → `--time-unit`.
///
/// Memory is fixed and add() is cheap, so a streaming reader and the LCM bridge can feed every sample.
#include <gyrogonio/sample.hpp>

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace gyrogonio::io {

class PlausibilityCheck {
 public:
  static constexpr double kStartWindowS = 0.5;   ///< the paper's initialisation window
  static constexpr double kHorizonS = 30.0;      ///< motion looked at for the gyro/accelerometer agreement
  static constexpr double kSmoothS = 0.2;        ///< low-pass time constant of both, s
  static constexpr double kMinTiltChangeDeg = 20.0;  ///< less motion than this decides nothing
  static constexpr double kAccelNormLowG = 0.75, kAccelNormHighG = 1.3;
  static constexpr double kStillAccelSdG = 0.05;
  static constexpr double kStillTiltDeg = 2.0;
  static constexpr double kRestRateDps = 40.0;   ///< a gyro null beyond this while still: not deg/s
  static constexpr std::array<double, 2> kThighTiltDeg{-125.0, 45.0};  ///< standing about 0, sitting about -90
  static constexpr std::array<double, 2> kShankTiltDeg{-60.0, 75.0};   ///< standing and sitting about 0
  static constexpr double kLowRateHz = 20.0;

  /// Feeds one sample (time in seconds as read). Non-finite values are skipped.
  void add(double t_s, const ClusterSample<double>& thigh, const ClusterSample<double>& shank) noexcept;
  void add(const KneeSample<double>& s) noexcept { add(s.t_s, s.thigh, s.shank); }
  /// What a finding is about: one per kind at most.
  enum class Kind { kSampleRate, kAccelMagnitude, kGyro, kRestTilt };
  struct Finding {
    Kind kind;
    std::string text;  ///< "WHAT: ..." with the option to check
  };
  /// The implausible findings (empty when all is plausible or too little was seen to tell), one per
  /// kind. `what` names the input in the messages ("trial.csv").
  std::vector<Finding> findings_by_kind(const std::string& what) const;
  /// The same, the texts only.
  std::vector<std::string> findings(const std::string& what) const;

 private:
  struct Segment {
    // The start window.
    std::size_t n{0};
    double sum_norm{0}, sum_ax{0}, sum_ay{0}, sum_ax2{0}, sum_ay2{0}, sum_gz{0};
    // Until kHorizonS: raw gyro integral and elapsed time, both low-passed, and the low-passed
    // unwrapped accelerometer tilt; the values at its largest change from the start.
    bool started{false};
    double integral{0}, elapsed{0};
    double lp_integral{0}, lp_elapsed{0}, lp_tilt{0}, first_tilt{0}, last_tilt{0}, lp_dev2{0}, lp_norm{1};
    double best_change{0}, best_lp_integral{0}, best_lp_elapsed{0}, best_lp_tilt{0}, best_t{0};
  };
  void add_segment(Segment& s, const ClusterSample<double>& c, double dt, double alpha, bool in_window) noexcept;

  std::array<Segment, 2> seg_{};
  bool any_{false};
  double t0_{0}, last_t_{0};
  std::size_t steps_{0};
  double sum_dt_{0};
};

}  // namespace gyrogonio::io
