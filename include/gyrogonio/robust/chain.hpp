// SPDX-License-Identifier: MIT
#pragma once
/// @file robust/chain.hpp
/// Chain kinematics of the robust method (robust.hpp): the clusters' non-gravitational specific
/// force for a hip- or ankle-fixed leg, and each segment's rate and angular acceleration.

#include "gyrogonio/robust/params.hpp"
#include "gyrogonio/sample.hpp"
#include "gyrogonio/tilt.hpp"
#include <cmath>
#include <numbers>

namespace gyrogonio {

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
  struct State {
    bool have{false};
    double w_rps{0.0}, acc_rps2{0.0};
  };
  State get_state() const noexcept { return {have_, w_, acc_}; }
  void set_state(const State& s) noexcept {
    have_ = s.have;
    w_ = s.w_rps;
    acc_ = s.acc_rps2;
  }

 private:
  double k_{1.0};
  double min_step_s_{0.0};
  bool have_{false};
  double w_{0.0}, acc_{0.0};
};

}  // namespace detail

}  // namespace gyrogonio
