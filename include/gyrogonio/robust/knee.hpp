// SPDX-License-Identifier: MIT
#pragma once
/// @file robust/knee.hpp
/// The robust method for the knee (robust.hpp): two RobustSegmentEstimator coupled through the chain
/// compensation, combined like methods A–F (detail::KneeCombiner).

#include "gyrogonio/detail/prologue.hpp"
#include "gyrogonio/knee.hpp"
#include "gyrogonio/robust/chain.hpp"
#include "gyrogonio/robust/params.hpp"
#include "gyrogonio/robust/segment.hpp"
#include "gyrogonio/sample.hpp"
#include "gyrogonio/tilt.hpp"
#include <cmath>
#include <type_traits>

namespace gyrogonio {

/// Everything of a RobustKneeEstimator that changes: both segments, the two angular-motion filters, the clock and the
/// velocity filter (see RobustSegmentEstimator::State).
struct RobustKneeState {
  RobustSegmentState thigh{};
  RobustSegmentState shank{};
  detail::AngularMotion::State thigh_motion{}, shank_motion{};
  double t_prev_s{0.0};
  bool started{false};
  detail::KneeCombiner::State combiner{};
};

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
        combiner_(kp.velocity_lowpass_hz, sample_rate_hz), wt_(rp.angular_accel_lowpass_hz, sample_rate_hz), ws_(rp.angular_accel_lowpass_hz, sample_rate_hz) {}

  KneeOutput<Scalar> update(double t_s, const ClusterSample<Scalar>& thigh, const ClusterSample<Scalar>& shank) noexcept {
    detail::ChainKinematics kin;
    const bool time_ok = clock_.accepts(t_s);
    if (time_ok) {
      const double dt = clock_.started() ? t_s - clock_.last_t_s() : nominal_dt_s_;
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
    SegmentOutput<Scalar> a = thigh_.update(t_s, thigh, kin.thigh_x_g, kin.thigh_y_g);
    SegmentOutput<Scalar> b = shank_.update(t_s, shank, kin.shank_x_g, kin.shank_y_g);
    if (time_ok) clock_.commit(t_s);
    if (was_init && !thigh_.initialising() && !shank_.initialising() && rp_.align_at_start) {
      align(rp_.align_knee_deg, rp_.align_shank_tilt_deg);
      a.tilt_deg = static_cast<Scalar>(thigh_.tilt_deg());
      b.tilt_deg = static_cast<Scalar>(shank_.tilt_deg());
    }
    return combiner_.combine(t_s, a, b);
  }
  /// The same, on one KneeSample (sample.hpp): a CSV row, a paired LCM message.
  KneeOutput<Scalar> update(const KneeSample<Scalar>& s) noexcept { return update(s.t_s, s.thigh, s.shank); }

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
    clock_.reset();
    combiner_.reset();
  }

  using State = RobustKneeState;
  State get_state() const {
    return {thigh_.get_state(), shank_.get_state(), wt_.get_state(), ws_.get_state(), clock_.last_t_s(),
            clock_.started(), combiner_.get_state()};
  }
  void set_state(const State& s) {
    thigh_.set_state(s.thigh);
    shank_.set_state(s.shank);
    wt_.set_state(s.thigh_motion);
    ws_.set_state(s.shank_motion);
    clock_.restore(s.t_prev_s, s.started);
    combiner_.set_state(s.combiner);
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
  detail::KneeCombiner combiner_;
  detail::AngularMotion wt_, ws_;
  detail::SampleClock clock_{};
};

using RobustKneeEstimatorf = RobustKneeEstimator<float>;
using RobustKneeEstimatord = RobustKneeEstimator<double>;

}  // namespace gyrogonio
