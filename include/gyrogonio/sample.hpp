// SPDX-License-Identifier: MIT
#pragma once
/// @file sample.hpp
/// Input samples (one cluster's, and the knee's pair of them at one time), what a segment estimator
/// reports for one, and the status flags.

#include <cmath>
#include <cstdint>
#include <type_traits>

namespace gyrogonio {

/// Which cluster of the pair, thigh or shank: the index of its calibration (tools/io) and of its stream
/// (tools/bridge).
enum class Cluster : std::uint8_t { kThigh = 0, kShank = 1 };

/// One sample of one sensor cluster, in the cluster axes of docs/conventions.md: x along the segment
/// pointing proximally, y in the plane of motion, z = x × y. Units are in the names.
template <class Scalar>
struct ClusterSample {
  static_assert(std::is_floating_point_v<Scalar>, "ClusterSample needs a floating-point Scalar");
  Scalar ax_g{};    ///< specific force along x, in g
  Scalar ay_g{};    ///< specific force along y, in g
  Scalar gz_dps{};  ///< angular rate about z, in degrees per second
};

using ClusterSamplef = ClusterSample<float>;
using ClusterSampled = ClusterSample<double>;

/// One sample of a 6-axis sensor cluster in its own axes (inclination.hpp, six_axis_knee.hpp). Units
/// are in the names.
template <class Scalar>
struct ImuSample {
  static_assert(std::is_floating_point_v<Scalar>, "ImuSample needs a floating-point Scalar");
  Scalar ax_g{}, ay_g{}, az_g{};        ///< specific force, g (+1 g on the axis pointing up at rest)
  Scalar gx_dps{}, gy_dps{}, gz_dps{};  ///< angular rate, degrees per second
};

using ImuSamplef = ImuSample<float>;
using ImuSampled = ImuSample<double>;

/// What a knee estimator takes at one time: the thigh's and the shank's sample of one kind
/// (ClusterSample: KneeSample; ImuSample: KneeImuSample). Every knee estimator's
/// `update(const KneeSample&)` is its `update(t_s, thigh, shank)`; a CSV row (tools/io TrialRow) and
/// the bridge's pair of messages are one.
template <class Sample>
struct BasicKneeSample {
  double t_s{};    ///< seconds; strictly increasing from sample to sample
  Sample thigh{};
  Sample shank{};
};

/// The planar pair: methods A–F, acc and robust (AnyKneeEstimator and the estimators it holds).
template <class Scalar>
using KneeSample = BasicKneeSample<ClusterSample<Scalar>>;
/// The 6-axis pair (SixAxisKnee).
template <class Scalar>
using KneeImuSample = BasicKneeSample<ImuSample<Scalar>>;

using KneeSamplef = KneeSample<float>;
using KneeSampled = KneeSample<double>;
using KneeImuSamplef = KneeImuSample<float>;
using KneeImuSampled = KneeImuSample<double>;

/// What a segment estimator reports for one sample.
template <class Scalar>
struct SegmentOutput {
  Scalar tilt_deg{};    ///< tilt of the segment from vertical (docs/conventions.md), degrees
  Scalar rate_dps{};    ///< nulled gyro rate used for this sample (gz − null), °/s
  Scalar null_dps{};    ///< gyro null after this sample (its new value when kNullUpdated), °/s
  Scalar reset_deg{};   ///< correction subtracted at this sample when kResetApplied, else 0, degrees
  std::uint32_t flags{};  ///< Flag bits
};

/// Status flags of one segment's sample. A knee output packs the thigh's flags in bits 0–15 and
/// the shank's in bits 16–31 (see kShankShift).
enum Flag : std::uint32_t {
  kInitialising = 1u << 0,        ///< inside the initialisation window: tilt is the running initial estimate
  kNullUpdated = 1u << 1,         ///< the gyro null was re-estimated at this sample (auto-nulling)
  kResetApplied = 1u << 2,        ///< the integral was snapped back at this sample (auto-resetting)
  kInputNonFinite = 1u << 3,      ///< a sensor value was NaN/Inf or implausible (kMaxPlausible*, a dead accelerometer): not used, tilt held
  kTimeGap = 1u << 4,             ///< dt exceeded max_gap_s: integrated over one nominal period only
  kTimeNonIncreasing = 1u << 5,   ///< t did not increase (or was not finite): sample dropped
  kGyroSaturated = 1u << 6,       ///< |gz| at or beyond gyro_range_dps
  kAccelSaturated = 1u << 7,      ///< |ax| or |ay| at or beyond accel_range_g
  kUncertain = 1u << 8,           ///< the tilt is not trusted (robust method: after saturation, until re-converged)
  kAtRest = 1u << 9,              ///< the segment is detected at rest (robust method)
  /// Methods A–F: the initialisation window was not still (its gyro or accelerometer SD above
  /// SegmentParams::init_still_gyro_sd_dps / init_still_accel_sd_g): the start-of-trial tilt, and
  /// the start-of-trial null of B, C, E, F, are unreliable. Set from the window's last sample on.
  /// Robust: its window was not still and the null has not converged yet (with kUncertain).
  kInitInMotion = 1u << 10,
};

/// Values beyond these are no sensor's reading (a corrupted word, a bit flip in an exponent): they are
/// treated like NaN, flagged kInputNonFinite and not used. Far above any real full scale.
inline constexpr double kMaxPlausibleRateDps = 1e5;
inline constexpr double kMaxPlausibleAccelG = 1e4;

/// The shortest interval a derivative is taken over (seconds). A time step that is positive but
/// shorter (no sensor samples at 1 MHz; a denormal step from a corrupt time stamp) is divided by
/// this instead, so a difference quotient stays finite (finding 11 in docs/reliability.md). The
/// step itself is accepted and integrated as it is.
inline constexpr double kMinDerivativeStepS = 1e-6;

/// The step a difference quotient divides by: dt, or kMinDerivativeStepS when dt is shorter.
inline double derivative_step(double dt_s) noexcept { return dt_s < kMinDerivativeStepS ? kMinDerivativeStepS : dt_s; }

/// True when a sample's gyro value can be used.
inline bool plausible_rate(double gz_dps) noexcept { return std::abs(gz_dps) <= kMaxPlausibleRateDps; }
/// Below this norm the two accelerometer axes give no direction: a dead or disconnected sensor
/// reading 0, 0 would otherwise be a tilt of atan2(0, 0) = 0°, unflagged. A body segment reads
/// about 1 g at rest (and never below 0.68 g in the shipped trials, walking included).
inline constexpr double kMinPlausibleAccelNormG = 0.05;

/// True when a sample's accelerometer values can be used.
inline bool plausible_accel(double ax_g, double ay_g) noexcept {
  return std::abs(ax_g) <= kMaxPlausibleAccelG && std::abs(ay_g) <= kMaxPlausibleAccelG &&
         ax_g * ax_g + ay_g * ay_g >= kMinPlausibleAccelNormG * kMinPlausibleAccelNormG;
}

/// Standard gravity, m/s² per g: the one definition (accelerations are in g throughout).
inline constexpr double kStandardGravity_mps2 = 9.80665;

/// Bit position of the shank's flags inside a knee output's flags.
inline constexpr unsigned kShankShift = 16;

}  // namespace gyrogonio
