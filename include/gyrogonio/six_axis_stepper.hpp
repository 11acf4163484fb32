// SPDX-License-Identifier: MIT
#pragma once
/// @file six_axis_stepper.hpp
/// Any method on two 6-axis boards, one sample at a time: `robust` as the 6-axis knee (SixAxisKnee),
/// A-F and acc on each board's projection onto its hinge plane. What `gyrogonio estimate` runs on a
/// 6-axis file, so that the LCM bridge (raw_imu_t) runs it number for number; the tools build it from
/// their options (tools/cli/six_axis.hpp, tools/bridge/estimator_options.hpp).
#include "gyrogonio/hinge.hpp"
#include "gyrogonio/inclination.hpp"
#include "gyrogonio/knee.hpp"
#include "gyrogonio/methods.hpp"
#include "gyrogonio/six_axis_knee.hpp"

#include <array>
#include <memory>
#include <optional>
#include <utility>

namespace gyrogonio {

/// One board's sample projected onto its hinge plane: ax = f·a, ay = f·b, gz = ω·j (HingePlane: a, b,
/// j right-handed as x, y, z), the planar sample that methods A-F and acc run on.
inline ClusterSample<double> project_to_plane(const HingePlane& p, const ImuSample<double>& s) noexcept {
  const std::array<double, 3> f{s.ax_g, s.ay_g, s.az_g}, w{s.gx_dps, s.gy_dps, s.gz_dps};
  return {detail::dot3(f, p.a), detail::dot3(f, p.b), detail::dot3(w, p.j)};
}

/// -m robust: the 6-axis knee (SixAxisKnee; hinge axes stated in its parameters, or identified online),
/// its output as `estimate`'s row: tilts in each hinge plane, rates about the axes, null = the
/// inclination's gyro bias along the axis. Any other method: the planar estimator on each board's
/// projection onto its hinge plane (axes given). update() is noexcept and allocates nothing; reset()
/// starts again as built (the bridge's REINIT, an .lcmlog's restart), hinge identification included.
class SixAxisStepper {
 public:
  /// -m robust. Throws std::invalid_argument (SixAxisKneeParams::validate) naming a parameter out of range.
  SixAxisStepper(const SixAxisKneeParams& kp, double rate_hz)
      : kp_(kp), knee_(std::make_unique<SixAxisKnee<double>>(kp, rate_hz)) {}
  /// Another method, on the projections onto the planes of `thigh_axis` and `shank_axis` (board axes).
  SixAxisStepper(AnyKneeEstimator<double> planar, const std::array<double, 3>& thigh_axis,
                 const std::array<double, 3>& shank_axis)
      : planar_(std::move(planar)), pt_(HingePlane::from_axis(thigh_axis)), ps_(HingePlane::from_axis(shank_axis)) {}

  KneeOutput<double> update(double t_s, const ImuSample<double>& thigh, const ImuSample<double>& shank) noexcept {
    if (planar_) return planar_->update(t_s, project_to_plane(pt_, thigh), project_to_plane(ps_, shank));
    const SixAxisKneeOutput<double> o = knee_->update(t_s, thigh, shank);
    if (o.thigh_axis != last_t_ || o.shank_axis != last_s_) {
      pt_ = HingePlane::from_axis(o.thigh_axis);
      ps_ = HingePlane::from_axis(o.shank_axis);
      last_t_ = o.thigh_axis;
      last_s_ = o.shank_axis;
    }
    KneeOutput<double> r;
    r.t_s = t_s;
    r.knee_deg = o.knee_deg;
    r.knee_vel_dps = o.knee_vel_dps;
    r.thigh.tilt_deg = pt_.tilt_deg(o.thigh.up);
    r.shank.tilt_deg = ps_.tilt_deg(o.shank.up);
    r.thigh.rate_dps = pt_.rate_dps(o.thigh.rate_dps);
    r.shank.rate_dps = ps_.rate_dps(o.shank.rate_dps);
    r.thigh.null_dps = pt_.rate_dps(o.thigh.bias_dps);
    r.shank.null_dps = ps_.rate_dps(o.shank.bias_dps);
    r.thigh.flags = o.flags & 0xFFFFu;
    r.shank.flags = o.flags >> kShankShift;
    r.flags = o.flags;
    return r;
  }
  /// The same, on one KneeImuSample: a 6-axis row, a paired raw_imu_t message (the bridge's call).
  KneeOutput<double> update(const KneeImuSample<double>& s) noexcept { return update(s.t_s, s.thigh, s.shank); }

  void reset() noexcept {
    if (planar_) {
      planar_->reset();
      return;
    }
    knee_->reset();  // as built: noexcept, nothing allocated
  }

  Method method() const noexcept { return planar_ ? planar_->method() : Method::Robust; }
  /// -m robust: the axes in use (identified online: valid once found; stated: always). Others: the given
  /// axes.
  HingeAxes axes() const noexcept {
    if (knee_ && !kp_.thigh_hinge_axis) return knee_->hinge().axes();
    HingeAxes a;
    a.thigh = knee_ ? *kp_.thigh_hinge_axis : pt_.j;
    a.shank = knee_ ? *kp_.shank_hinge_axis : ps_.j;
    a.valid = true;
    return a;
  }

 private:
  SixAxisKneeParams kp_{};
  std::unique_ptr<SixAxisKnee<double>> knee_;       ///< -m robust
  std::optional<AnyKneeEstimator<double>> planar_;  ///< the other methods
  HingePlane pt_{}, ps_{};
  std::array<double, 3> last_t_{0.0, 0.0, 1.0}, last_s_{0.0, 0.0, 1.0};
};

}  // namespace gyrogonio
