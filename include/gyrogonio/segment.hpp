// SPDX-License-Identifier: MIT
#pragma once
/// @file segment.hpp
/// One segment's tilt from its accelerometer and rate gyroscope: Williamson & Andrews 2001,
/// section 2, with a nulling and a resetting policy.

#include "gyrogonio/concepts.hpp"
#include "gyrogonio/detail/prologue.hpp"
#include "gyrogonio/detail/stillness.hpp"
#include "gyrogonio/fast_math.hpp"
#include "gyrogonio/nuller.hpp"
#include "gyrogonio/params.hpp"
#include "gyrogonio/resetter.hpp"
#include "gyrogonio/sample.hpp"
#include "gyrogonio/tilt.hpp"

#include <cmath>
#include <cstdint>
#include <type_traits>

namespace gyrogonio {

/// Everything of a SegmentEstimator that changes, as plain data, with its policies' states.
template <class NullerState, class ResetterState>
struct SegmentState {
  double t_prev_s{0.0};  ///< the clock: last accepted time ...
  bool started{false};   ///< ... and whether there is one
  bool have_acc{false};
  double acc_prev_deg{0.0};
  double acc_sum_deg{0.0};
  double gyro_sum_dps{0.0};
  long init_count{0};
  long since_init{0};
  double tilt_deg{0.0};
  double null_dps{0.0};
  double last_rate_dps{0.0};
  bool null_preset{false};
  bool init_in_motion{false};
  detail::StillnessSums still{};
  NullerState nuller{};
  ResetterState resetter{};
};

/// Tilt of one segment: initial tilt and null from the initialisation window (eqs. 2–3), then the
/// integral of the nulled gyro with each sample's own dt (eq. 4), nulled by `Nuller` and reset by
/// `Resetter` (nuller.hpp, resetter.hpp; the contracts are the concepts of concepts.hpp).
///
/// Semantics where the paper is ambiguous (the `paper` behaviour, fixed so results reproduce):
/// - During the initialisation window (init_window_s, counted in samples with finite accelerometer
///   and gyro values) the tilt output is the running mean of the accelerometer tilt and the null the
///   running mean of the gyro; integration starts at the first sample after it.
/// - Checks run when the number of samples since the end of initialisation is a multiple of the
///   check period (the first post-initialisation sample is checked); windows end at and include the
///   current sample. Null first, then reset.
/// - The accelerometer tilt is unwrapped sample to sample before it is averaged or filtered.
/// - Time: dt = t − t_prev. A sample whose t is not finite or does not increase is dropped and flagged
///   kTimeNonIncreasing (the output repeats the last state). A dt above max_gap_s is flagged kTimeGap,
///   integrated over one nominal period (the motion in the gap is unknown), and restarts the windows.
/// - A gyro value that is non-finite or beyond kMaxPlausibleRateDps is replaced by the null (the tilt is
///   held for that sample); an accelerometer value that is non-finite or beyond kMaxPlausibleAccelG is
///   left out of every window; both are flagged kInputNonFinite.
/// - Before the first valid sample the tilt is 0 and flagged kInitialising: outputs are always finite.
/// - At the end of the initialisation window its gyro and specific-force SDs are compared with
///   init_still_gyro_sd_dps and init_still_accel_sd_g; a window above either was not still and every
///   output from then on carries kInitInMotion (the paper's semantics are otherwise unchanged).
/// - A null set with set_null_dps() before the window ends is kept (not replaced by the window's mean).
template <class Scalar, Nuller N, Resetter R>
class SegmentEstimator {
  static_assert(std::is_floating_point_v<Scalar>, "SegmentEstimator needs a floating-point Scalar");

 public:
  using scalar_type = Scalar;
  using nuller_type = N;
  using resetter_type = R;

  /// Validates `params` (std::invalid_argument names the parameter and its range).
  SegmentEstimator(const SegmentParams& params, double sample_rate_hz, const char* name = "segment")
      : params_(params), coeffs_(params, sample_rate_hz, name), nuller_(params_, coeffs_),
        resetter_(params_, coeffs_) {
    null_ = nuller_.initial_null(0.0);
  }

  /// One sample. Always inlined (into the knee's update, with it into the caller's loop or
  /// AnyKneeEstimator's dispatch): out of line, as GCC 12 left it once it had grown, methods A and B
  /// took 1.25-1.30x their time before issue 11's redesign (bench/time_trees.sh, docs/speed.md).
  [[gnu::always_inline]] SegmentOutput<Scalar> update(double t_s, const ClusterSample<Scalar>& s) noexcept {
    double dt = coeffs_.nominal_dt_s;
    const auto step = clock_.advance(t_s, params_.max_gap_s, coeffs_.nominal_dt_s, dt);
    if (step == detail::SampleClock::Step::kDrop) {
      return output(kTimeNonIncreasing | (initialising() ? kInitialising : 0u), last_rate_, 0.0);
    }
    std::uint32_t flags = 0;
    if (step == detail::SampleClock::Step::kGap) {
      flags |= kTimeGap;
      nuller_.invalidate();
      resetter_.invalidate();
    }

    const double ax = static_cast<double>(s.ax_g), ay = static_cast<double>(s.ay_g);
    const double gz = static_cast<double>(s.gz_dps);
    // NaN fails both comparisons, so these also reject non-finite values.
    const bool gyro_ok = plausible_rate(gz);
    const bool acc_ok = plausible_accel(ax, ay);
    flags |= detail::sample_flags(ax, ay, gz, gyro_ok, acc_ok, params_.gyro_range_dps, params_.accel_range_g);

    double acc_tilt = 0.0;
    if (acc_ok) {
      acc_tilt = (params_.fast_atan2 ? fast_atan2(-ay, ax) : std::atan2(-ay, ax)) * kDegPerRad;
      if (have_acc_) acc_tilt = unwrap_near_deg(acc_tilt, acc_prev_deg_);
      acc_prev_deg_ = acc_tilt;
      have_acc_ = true;
    }

    double rate = 0.0;
    bool check_now = false;
    if (initialising()) {
      flags |= kInitialising;
      if (acc_ok && gyro_ok) {
        acc_sum_ += acc_tilt;
        gyro_sum_ += gz;
        still_.add(ax, ay, gz);
        ++init_count_;
        tilt_ = acc_sum_ / static_cast<double>(init_count_);
        if (!null_preset_) null_ = nuller_.initial_null(gyro_sum_ / static_cast<double>(init_count_));
        rate = gz - null_;
        if (!initialising()) init_in_motion_ = !still_.still(params_);
      }
    } else {
      rate = gyro_ok ? gz - null_ : 0.0;
      tilt_ += rate * dt;  // eq. (4)
      check_now = since_init_ % coeffs_.check_samples == 0;
      ++since_init_;
    }

    nuller_.push(acc_tilt, gz, acc_ok, gyro_ok);
    resetter_.push(acc_tilt, acc_ok, tilt_);

    double correction = 0.0;
    if (check_now) {
      double new_null = 0.0;
      if (nuller_.check(new_null)) {
        null_ = new_null;
        flags |= kNullUpdated;
      }
      if (resetter_.check(correction)) {
        tilt_ -= correction;  // eq. (9)
        resetter_.apply(correction);
        flags |= kResetApplied;
      } else {
        correction = 0.0;
      }
    }
    last_rate_ = rate;
    return output(flags, rate, correction);
  }

  /// Back to the start: the next sample begins a new initialisation window.
  void reset() noexcept {
    nuller_.reset();
    resetter_.reset();
    clock_.reset();
    have_acc_ = false;
    acc_sum_ = gyro_sum_ = tilt_ = last_rate_ = 0.0;
    init_count_ = since_init_ = 0;
    still_ = {};
    init_in_motion_ = null_preset_ = false;
    null_ = nuller_.initial_null(0.0);
  }

  bool initialising() const noexcept { return init_count_ < coeffs_.init_samples; }
  /// True once the initialisation window has ended and was not still (kInitInMotion).
  bool init_in_motion() const noexcept { return init_in_motion_; }
  double tilt_deg() const noexcept { return tilt_; }
  double null_dps() const noexcept { return null_; }
  /// Overrides the current null (e.g. a value stored from an earlier session). Set before the end
  /// of initialisation, it is kept: the window's mean does not overwrite it.
  void set_null_dps(double v) noexcept {
    null_ = v;
    if (initialising()) null_preset_ = true;
  }

  /// Everything that changes (SegmentState): an estimator given it by set_state() continues
  /// exactly as this one would (same parameters and rate; the serialiser in tools/io checks them).
  using State = SegmentState<typename N::State, typename R::State>;
  State get_state() const {
    return {clock_.last_t_s(), clock_.started(), have_acc_, acc_prev_deg_, acc_sum_, gyro_sum_, init_count_,
            since_init_, tilt_, null_, last_rate_, null_preset_, init_in_motion_, still_,
            nuller_.get_state(), resetter_.get_state()};
  }
  /// Throws std::invalid_argument when the policies' windows differ from this estimator's.
  void set_state(const State& s) {
    nuller_.set_state(s.nuller);
    resetter_.set_state(s.resetter);
    clock_.restore(s.t_prev_s, s.started);
    have_acc_ = s.have_acc;
    acc_prev_deg_ = s.acc_prev_deg;
    acc_sum_ = s.acc_sum_deg;
    gyro_sum_ = s.gyro_sum_dps;
    init_count_ = s.init_count;
    since_init_ = s.since_init;
    tilt_ = s.tilt_deg;
    null_ = s.null_dps;
    last_rate_ = s.last_rate_dps;
    null_preset_ = s.null_preset;
    init_in_motion_ = s.init_in_motion;
    still_ = s.still;
  }
  const SegmentParams& params() const noexcept { return params_; }
  const SegmentCoefficients& coefficients() const noexcept { return coeffs_; }
  const N& nuller() const noexcept { return nuller_; }
  N& nuller() noexcept { return nuller_; }
  const R& resetter() const noexcept { return resetter_; }

 private:
  SegmentOutput<Scalar> output(std::uint32_t flags, double rate, double correction) const noexcept {
    return {static_cast<Scalar>(tilt_), static_cast<Scalar>(rate), static_cast<Scalar>(null_),
            static_cast<Scalar>(correction), flags | (init_in_motion_ ? kInitInMotion : 0u)};
  }

  SegmentParams params_;
  SegmentCoefficients coeffs_;
  N nuller_;
  R resetter_;
  // State. The integral, the null and the time stay double in the float build: a day at 100 Hz
  // adds 8.6 M increments, which float would round away.
  detail::SampleClock clock_{};
  bool have_acc_{false};
  double acc_prev_deg_{0.0};
  double acc_sum_{0.0};
  double gyro_sum_{0.0};
  long init_count_{0};
  long since_init_{0};
  double tilt_{0.0};
  double null_{0.0};
  double last_rate_{0.0};
  bool null_preset_{false};     // set_null_dps() before the end of initialisation
  bool init_in_motion_{false};  // kInitInMotion
  detail::StillnessSums still_{};
};

}  // namespace gyrogonio
