// SPDX-License-Identifier: MIT
#pragma once
// A small, independent two-segment generator for the robust method's tests: analytic kinematics of
// a planar thigh–shank chain with a pin knee, one end fixed (hip or ankle). The accelerometer reads
// the specific force at its mounting point, computed in the world frame from the positions' exact
// second derivatives (tangential and centripetal terms of every segment between the fixed joint and
// the cluster), then projected on the cluster axes; gyro noise, bias, drift, scale error and
// clipping are layered on top. Conventions: docs/conventions.md.
#include "gyrogonio/sample.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

namespace gyrogonio::robust_test {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kG = 9.80665;
inline double rad(double d) { return d * kPi / 180.0; }
inline double deg(double r) { return r * 180.0 / kPi; }

struct Pva {
  double p{0}, v{0}, a{0};
};

/// A C2 angle profile (radians): constant + minimum-jerk steps + sines under smooth windows.
class Profile {
 public:
  Profile& constant(double deg_) { c_ += rad(deg_); return *this; }
  Profile& step(double t0, double dur, double delta_deg) { steps_.push_back({t0, dur, rad(delta_deg)}); return *this; }
  Profile& sine(double amp_deg, double hz, double phase, double t_on, double t_off, double ramp) {
    sines_.push_back({rad(amp_deg), 2 * kPi * hz, phase, t_on, t_off, ramp});
    return *this;
  }
  Pva at(double t) const {
    Pva r{c_, 0, 0};
    for (const auto& s : steps_) {
      const Pva q = quintic((t - s.t0) / s.dur);
      r.p += s.d * q.p;
      r.v += s.d * q.v / s.dur;
      r.a += s.d * q.a / (s.dur * s.dur);
    }
    for (const auto& s : sines_) {
      if (t <= s.on || t >= s.off) continue;
      const Pva up = quintic((t - s.on) / s.ramp), dn = quintic((t - (s.off - s.ramp)) / s.ramp);
      const Pva w{up.p - dn.p, (up.v - dn.v) / s.ramp, (up.a - dn.a) / (s.ramp * s.ramp)};
      const double ph = s.w * t + s.ph, x = s.amp * std::sin(ph), xd = s.amp * s.w * std::cos(ph), xdd = -s.w * s.w * x;
      r.p += w.p * x;
      r.v += w.v * x + w.p * xd;
      r.a += w.a * x + 2 * w.v * xd + w.p * xdd;
    }
    return r;
  }

 private:
  static Pva quintic(double u) {
    if (u <= 0) return {0, 0, 0};
    if (u >= 1) return {1, 0, 0};
    return {u * u * u * (10 - 15 * u + 6 * u * u), 30 * u * u * (1 - u) * (1 - u), 60 * u * (1 - u) * (1 - 2 * u)};
  }
  struct Step { double t0, dur, d; };
  struct Sine { double amp, w, ph, on, off, ramp; };
  double c_{0};
  std::vector<Step> steps_;
  std::vector<Sine> sines_;
};

enum class Fixed { kHip, kAnkle };

struct Body {
  double thigh_m{0.45}, shank_m{0.43};
  double thigh_cluster_m{0.20}, thigh_offset_m{0.04};  // from the knee; offset along cluster y
  double shank_cluster_m{0.20}, shank_offset_m{0.03};  // from the ankle
};

struct Motion {
  Profile thigh, shank;
  Fixed fixed{Fixed::kAnkle};
  double duration_s{10};
};

struct Errors {
  double gyro_noise_dps{0.5};
  double thigh_bias_dps{1.3}, shank_bias_dps{-0.9};
  double drift_dps_per_min{0.0};   // linear bias ramp, both gyros (opposite signs)
  double gyro_scale_error{0.0};    // thigh +, shank −
  double gyro_range_dps{1e9};
  double gyro_lsb_dps{0.0};
  double accel_noise_g{0.003};
  double accel_range_g{1e9};
  double thigh_misalign_deg{0.0}, shank_misalign_deg{0.0};  // accelerometer axes turned about z
};

struct Trial {
  std::vector<double> t;
  std::vector<ClusterSample<double>> thigh, shank;
  std::vector<double> knee_deg, knee_vel_dps, thigh_deg, shank_deg;
};

namespace detail {
struct V { double x, y; };
inline V u_of(double th) { return {-std::sin(th), std::cos(th)}; }   // proximal along the segment
inline V v_of(double th) { return {-std::cos(th), -std::sin(th)}; }  // cluster y
// Second derivative of L·u(θ(t)): L(θ''v − θ'²u).
inline V acc_of(const Pva& th, double L) {
  const V u = u_of(th.p), v = v_of(th.p);
  return {L * (th.a * v.x - th.v * th.v * u.x), L * (th.a * v.y - th.v * th.v * u.y)};
}
// Second derivative of e·v(θ(t)): −e(θ''u + θ'²v).
inline V acc_off(const Pva& th, double e) {
  const V u = u_of(th.p), v = v_of(th.p);
  return {-e * (th.a * u.x + th.v * th.v * v.x), -e * (th.a * u.y + th.v * th.v * v.y)};
}
inline ClusterSample<double> reading(const Pva& th, V acc, double misalign_rad) {
  const V u = u_of(th.p), v = v_of(th.p);
  const double fx = (acc.x * u.x + (acc.y + kG) * u.y) / kG, fy = (acc.x * v.x + (acc.y + kG) * v.y) / kG;
  const double c = std::cos(misalign_rad), s = std::sin(misalign_rad);
  return {c * fx + s * fy, -s * fx + c * fy, deg(th.v)};
}
}  // namespace detail

inline Trial simulate(const Motion& m, const Body& b, const Errors& e, double rate_hz, std::uint64_t seed) {
  using detail::V;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  Trial tr;
  const auto n = static_cast<std::size_t>(m.duration_s * rate_hz) + 1;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / rate_hz;
    const Pva th = m.thigh.at(t), sh = m.shank.at(t);
    V knee_acc{0, 0};
    V thigh_acc{0, 0}, shank_acc{0, 0};  // cluster accelerations, world frame
    if (m.fixed == Fixed::kHip) {
      const V a = detail::acc_of(th, b.thigh_m);
      knee_acc = {-a.x, -a.y};
      const V at = detail::acc_of(th, b.thigh_cluster_m - b.thigh_m), ot = detail::acc_off(th, b.thigh_offset_m);
      thigh_acc = {at.x + ot.x, at.y + ot.y};
      const V as = detail::acc_of(sh, b.shank_cluster_m - b.shank_m), os = detail::acc_off(sh, b.shank_offset_m);
      shank_acc = {knee_acc.x + as.x + os.x, knee_acc.y + as.y + os.y};
    } else {
      knee_acc = detail::acc_of(sh, b.shank_m);
      const V as = detail::acc_of(sh, b.shank_cluster_m), os = detail::acc_off(sh, b.shank_offset_m);
      shank_acc = {as.x + os.x, as.y + os.y};
      const V at = detail::acc_of(th, b.thigh_cluster_m), ot = detail::acc_off(th, b.thigh_offset_m);
      thigh_acc = {knee_acc.x + at.x + ot.x, knee_acc.y + at.y + ot.y};
    }
    auto sense = [&](const Pva& a, V acc, double misalign_deg, double bias, double scale) {
      ClusterSample<double> s = detail::reading(a, acc, rad(misalign_deg));
      s.ax_g = std::clamp(s.ax_g + e.accel_noise_g * n01(rng), -e.accel_range_g, e.accel_range_g);
      s.ay_g = std::clamp(s.ay_g + e.accel_noise_g * n01(rng), -e.accel_range_g, e.accel_range_g);
      double g = s.gz_dps * (1.0 + scale) + bias + e.gyro_noise_dps * n01(rng);
      if (e.gyro_lsb_dps > 0) g = std::round(g / e.gyro_lsb_dps) * e.gyro_lsb_dps;
      s.gz_dps = std::clamp(g, -e.gyro_range_dps, e.gyro_range_dps);
      return s;
    };
    const double drift = e.drift_dps_per_min * t / 60.0;
    tr.t.push_back(t);
    tr.thigh.push_back(sense(th, thigh_acc, e.thigh_misalign_deg, e.thigh_bias_dps + drift, e.gyro_scale_error));
    tr.shank.push_back(sense(sh, shank_acc, e.shank_misalign_deg, e.shank_bias_dps - drift, -e.gyro_scale_error));
    tr.thigh_deg.push_back(deg(th.p));
    tr.shank_deg.push_back(deg(sh.p));
    tr.knee_deg.push_back(deg(sh.p - th.p));
    tr.knee_vel_dps.push_back(deg(sh.v - th.v));
  }
  return tr;
}

// --- motions ------------------------------------------------------------------------------------

/// Seated, thigh horizontal and still, the shank swinging about the knee for most of the trial.
inline Motion pendulum(double amp_deg = 20, double hz = 0.75, double duration_s = 30) {
  Motion m;
  m.fixed = Fixed::kHip;
  m.duration_s = duration_s;
  m.thigh.constant(-88);
  m.shank.constant(1.0);
  const double on = 3, off = duration_s - 3, ramp = 1.5;
  m.shank.step(on, ramp, -amp_deg).step(off - ramp, ramp, amp_deg);
  m.shank.sine(amp_deg, hz, 0.3, on, off, ramp).sine(0.15 * amp_deg, hz * 1.05, 1.1, on, off, ramp);
  return m;
}

/// Gait-like cycles about a fixed hip.
inline Motion walking(double stride_hz = 0.9, double duration_s = 30) {
  Motion m;
  m.fixed = Fixed::kHip;
  m.duration_s = duration_s;
  const double on = 3, off = duration_s - 3, ramp = 1.5;
  for (Profile* p : {&m.thigh, &m.shank}) {
    p->step(on, ramp, -10).step(off - ramp, ramp, 10).sine(-20, stride_hz, 0.4, on, off, ramp);
  }
  m.shank.constant(2).step(on, ramp, 26).step(off - ramp, ramp, -26);
  m.shank.sine(22, stride_hz, 1.6, on, off, ramp).sine(6, 2 * stride_hz, 1.3, on, off, ramp);
  return m;
}

/// Ankle on the floor: sitting, standing up, standing, sitting down, `reps` times.
inline Motion sit_stand(int reps = 2, double rest_s = 4, double rise_s = 2.2) {
  Motion m;
  m.fixed = Fixed::kAnkle;
  double shank = 6, thigh = -84, t = rest_s;
  m.shank.constant(shank);
  m.thigh.constant(thigh);
  for (int i = 0; i < reps; ++i) {
    m.shank.step(t, 0.45 * rise_s, 10).step(t + 0.45 * rise_s, 0.55 * rise_s, 1 - shank - 10);
    m.thigh.step(t + 0.25 * rise_s, 0.75 * rise_s, -2 - thigh);
    t += rise_s + rest_s;
    m.shank.step(t, 0.5 * rise_s, 8).step(t + 0.5 * rise_s, 0.5 * rise_s, shank - 1 - 8);
    m.thigh.step(t, 0.85 * rise_s, thigh + 2);
    t += rise_s + rest_s;
  }
  m.duration_s = t;
  return m;
}

/// Knee-angle RMS error from `from_s` on.
inline double rms(const std::vector<double>& est, const std::vector<double>& truth, const std::vector<double>& t,
                  double from_s = 0) {
  double s = 0;
  int n = 0;
  for (std::size_t i = 0; i < est.size(); ++i) {
    if (t[i] < from_s || !std::isfinite(est[i])) continue;
    double d = est[i] - truth[i];
    d = std::remainder(d, 360.0);
    s += d * d;
    ++n;
  }
  return n ? std::sqrt(s / n) : NAN;
}

}  // namespace gyrogonio::robust_test
