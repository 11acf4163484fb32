// SPDX-License-Identifier: MIT
#pragma once
/// @file hinge.hpp
/// The knee's hinge axis in each cluster's own axes, found from the two gyros alone: the
/// kinematic constraint of a hinge joint as used by T. Seel, J. Raisch and T. Schauer,
/// "IMU-based joint angle measurement for gait analysis", Sensors 14:6891–6909, 2014
/// (doi:10.3390/s140406891), written here from the paper.
///
/// For a hinge with axis j (j1 in the thigh cluster's axes, j2 in the shank's), the shank's angular
/// velocity differs from the thigh's only along j, so the parts of the two rates perpendicular to
/// the axis have equal length at every instant:
///
///     e(t) = |ω1(t) × j1| − |ω2(t) × j2| = 0.
///
/// j1 and j2 are unit vectors in spherical coordinates, j = (cos φ cos θ, cos φ sin θ, sin φ);
/// the sum of e² over the samples is minimised by Gauss–Newton over (φ1, θ1, φ2, θ2), with a small
/// Levenberg damping so that the coordinates' pole (j along z) stays solvable, from several starting
/// directions. The constraint fixes each axis up to its sign; the sign returned makes the axis
/// point the way of its board's +z within 90° (j_z >= 0; for j_z == 0, +y, then +x).
///
/// - identify_hinge_axes(): offline, over a whole recording (allocation free; it reads the spans).
/// - HingeAxisEstimator<Capacity>: online. Informative samples (rates above min_rate_dps, every
///   sample_every-th) go into a fixed ring buffer of Capacity pairs; once min_samples are in, a
///   multi-start solve gives the first estimate ("within the first movements"), and every
///   refine_every new samples a few Gauss–Newton steps from the current estimate refine it over
///   the buffer. update() is noexcept and allocation free.

#include "gyrogonio/detail/quat.hpp"
#include "gyrogonio/params.hpp"
#include "gyrogonio/sample.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <stdexcept>
#include <utility>

namespace gyrogonio {

/// Parameters of the hinge-axis identification.
struct HingeAxisParams {
  double min_rate_dps{5.0};       ///< samples with |ω1| + |ω2| below this carry no information and are skipped. Default 5 °/s
  int max_iterations{30};         ///< Gauss–Newton iterations per start (offline, and the online first solve). Default 30
  double step_tolerance_rad{1e-9};///< stop when the step is below this. Default 1e-9 rad
  double damping{1e-6};           ///< Levenberg damping, relative to the normal matrix's trace. Default 1e-6
  // Online only:
  std::size_t sample_every{4};    ///< keep every n-th informative sample (the buffer then spans more time). Default 4
  std::size_t min_samples{200};   ///< informative samples before the first estimate. Default 200
  std::size_t refine_every{50};   ///< new samples between refinements. Default 50
  int refine_iterations{2};       ///< Gauss–Newton steps per refinement. Default 2

  /// Throws std::invalid_argument naming the parameter, its value and the allowed range.
  void validate(std::size_t capacity = std::numeric_limits<std::size_t>::max()) const {
    using detail::require;
    const char* seg = "hinge";
    require(std::isfinite(min_rate_dps) && min_rate_dps >= 0.0, seg, "min_rate_dps", min_rate_dps,
            "0 <= min_rate_dps (finite)");
    require(max_iterations >= 1 && max_iterations <= 1000, seg, "max_iterations", max_iterations,
            "1 <= max_iterations <= 1000");
    require(std::isfinite(step_tolerance_rad) && step_tolerance_rad > 0.0, seg, "step_tolerance_rad",
            step_tolerance_rad, "0 < step_tolerance_rad (finite)");
    require(std::isfinite(damping) && damping >= 0.0 && damping <= 1.0, seg, "damping", damping,
            "0 <= damping <= 1");
    require(sample_every >= 1 && sample_every <= 100000, seg, "sample_every", static_cast<double>(sample_every),
            "1 <= sample_every <= 100000");
    require(min_samples >= 10 && min_samples <= capacity, seg, "min_samples", static_cast<double>(min_samples),
            "10 <= min_samples <= the buffer's capacity");
    require(refine_every >= 1, seg, "refine_every", static_cast<double>(refine_every), "1 <= refine_every");
    require(refine_iterations >= 1 && refine_iterations <= 100, seg, "refine_iterations", refine_iterations,
            "1 <= refine_iterations <= 100");
  }
};

/// The identified axes.
struct HingeAxes {
  std::array<double, 3> thigh{0.0, 0.0, 1.0};  ///< unit hinge axis in the thigh cluster's axes
  std::array<double, 3> shank{0.0, 0.0, 1.0};  ///< unit hinge axis in the shank cluster's axes
  double residual_rms_dps{std::numeric_limits<double>::quiet_NaN()};  ///< RMS of e over the samples used
  std::size_t samples{0};                      ///< informative samples used
  bool valid{false};                           ///< false: too few informative samples (axes are the default +z)
};

namespace detail {

/// (φ, θ) of the spherical coordinates above, and back.
inline std::array<double, 2> to_sph(const Vec3& j) noexcept {
  const double n = norm3(j);
  return {std::asin(std::clamp(j[2] / n, -1.0, 1.0)), std::atan2(j[1], j[0])};
}
inline Vec3 from_sph(double phi, double theta) noexcept {
  return {std::cos(phi) * std::cos(theta), std::cos(phi) * std::sin(theta), std::sin(phi)};
}

inline Vec3 cross3(const Vec3& a, const Vec3& b) noexcept {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double dot3(const Vec3& a, const Vec3& b) noexcept { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/// The sign rule: +z within 90° (then +y, then +x on the boundary).
inline Vec3 hinge_sign(Vec3 j) noexcept {
  const bool flip = j[2] < 0.0 || (j[2] == 0.0 && (j[1] < 0.0 || (j[1] == 0.0 && j[0] < 0.0)));
  if (flip) j = {-j[0], -j[1], -j[2]};
  return j;
}

/// Gauss–Newton over the samples that `visit(f)` passes to f(ω1, ω2) (°/s), from `x`
/// (φ1, θ1, φ2, θ2). Returns the cost (sum of e²) at the last linearisation point.
template <class Visit>
double hinge_gauss_newton(std::array<double, 4>& x, const Visit& visit, int iterations, double tol,
                          double damping) noexcept {
  double cost = std::numeric_limits<double>::infinity();
  for (int it = 0; it < iterations; ++it) {
    const Vec3 j1 = from_sph(x[0], x[1]), j2 = from_sph(x[2], x[3]);
    const Vec3 d1p{-std::sin(x[0]) * std::cos(x[1]), -std::sin(x[0]) * std::sin(x[1]), std::cos(x[0])};
    const Vec3 d1t{-std::cos(x[0]) * std::sin(x[1]), std::cos(x[0]) * std::cos(x[1]), 0.0};
    const Vec3 d2p{-std::sin(x[2]) * std::cos(x[3]), -std::sin(x[2]) * std::sin(x[3]), std::cos(x[2])};
    const Vec3 d2t{-std::cos(x[2]) * std::sin(x[3]), std::cos(x[2]) * std::cos(x[3]), 0.0};
    Eigen::Matrix4d jtj = Eigen::Matrix4d::Zero();
    Eigen::Vector4d jte = Eigen::Vector4d::Zero();
    double c = 0.0;
    visit([&](const Vec3& w1, const Vec3& w2) {
      const Vec3 u1 = cross3(w1, j1), u2 = cross3(w2, j2);
      const double n1 = norm3(u1), n2 = norm3(u2);
      const double e = n1 - n2;
      c += e * e;
      // d|ω × j|/dj = ((ω × j) × ω) / |ω × j|
      Vec3 g1{}, g2{};
      if (n1 > 1e-12) {
        g1 = cross3(u1, w1);
        for (auto& v : g1) v /= n1;
      }
      if (n2 > 1e-12) {
        g2 = cross3(u2, w2);
        for (auto& v : g2) v /= -n2;
      }
      const Eigen::Vector4d row(dot3(g1, d1p), dot3(g1, d1t), dot3(g2, d2p), dot3(g2, d2t));
      jtj.noalias() += row * row.transpose();
      jte.noalias() += row * e;
    });
    cost = c;
    const double lambda = damping * jtj.trace() + 1e-300;
    jtj.diagonal().array() += lambda;
    const Eigen::Vector4d step = -jtj.ldlt().solve(jte);
    if (!step.allFinite()) break;
    for (int k = 0; k < 4; ++k) x[static_cast<std::size_t>(k)] += step[k];
    if (step.norm() < tol) break;
  }
  return cost;
}

/// Multi-start solve: a few starting directions per cluster (one per hemisphere pair; the sign
/// does not matter), the lowest final cost wins.
template <class Visit>
std::array<double, 4> hinge_multistart(const Visit& visit, const HingeAxisParams& p, double& best_cost) noexcept {
  constexpr double s = 0.57735026918962576;
  const std::array<Vec3, 4> starts{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {s, s, s}}};
  std::array<double, 4> best{};
  best_cost = std::numeric_limits<double>::infinity();
  for (const auto& a : starts) {
    for (const auto& b : starts) {
      // a little off the axes, so that no start sits exactly on the coordinates' pole
      const auto sa = to_sph({a[0] + 0.05, a[1] + 0.03, a[2]}), sb = to_sph({b[0] + 0.03, b[1] + 0.05, b[2]});
      std::array<double, 4> x{sa[0], sa[1], sb[0], sb[1]};
      const double c = hinge_gauss_newton(x, visit, p.max_iterations, p.step_tolerance_rad, p.damping);
      if (c < best_cost) {
        best_cost = c;
        best = x;
      }
    }
  }
  return best;
}

inline HingeAxes hinge_result(const std::array<double, 4>& x, double cost, std::size_t n) noexcept {
  HingeAxes h;
  h.thigh = hinge_sign(from_sph(x[0], x[1]));
  h.shank = hinge_sign(from_sph(x[2], x[3]));
  h.residual_rms_dps = n > 0 ? std::sqrt(cost / static_cast<double>(n)) : std::numeric_limits<double>::quiet_NaN();
  h.samples = n;
  h.valid = true;
  return h;
}

inline bool informative(const Vec3& w1, const Vec3& w2, double min_rate_dps) noexcept {
  const bool finite = std::isfinite(w1[0]) && std::isfinite(w1[1]) && std::isfinite(w1[2]) &&
                      std::isfinite(w2[0]) && std::isfinite(w2[1]) && std::isfinite(w2[2]);
  return finite && norm3(w1) + norm3(w2) >= min_rate_dps && norm3(w1) <= kMaxPlausibleRateDps &&
         norm3(w2) <= kMaxPlausibleRateDps;
}

}  // namespace detail

/// Offline: the hinge axes from a whole recording's gyro rates (°/s, each cluster in its own axes;
/// bias-corrected rates are better, raw ones work while the bias is small against the motion).
/// Non-finite and slow samples are skipped. Throws std::invalid_argument for bad parameters or spans
/// of different lengths; `valid` is false when fewer than min_samples informative samples remain.
inline HingeAxes identify_hinge_axes(std::span<const std::array<double, 3>> thigh_dps,
                                     std::span<const std::array<double, 3>> shank_dps,
                                     const HingeAxisParams& p = {}) {
  p.validate();
  if (thigh_dps.size() != shank_dps.size())
    throw std::invalid_argument("identify_hinge_axes: the thigh and shank rates must have the same length");
  std::size_t n = 0;
  for (std::size_t i = 0; i < thigh_dps.size(); ++i) n += detail::informative(thigh_dps[i], shank_dps[i], p.min_rate_dps);
  if (n < p.min_samples) return HingeAxes{};
  auto visit = [&](auto&& f) {
    for (std::size_t i = 0; i < thigh_dps.size(); ++i) {
      if (detail::informative(thigh_dps[i], shank_dps[i], p.min_rate_dps)) f(thigh_dps[i], shank_dps[i]);
    }
  };
  double cost = 0.0;
  const auto x = detail::hinge_multistart(visit, p, cost);
  return detail::hinge_result(x, cost, n);
}

/// One cluster's hinge plane: its hinge axis j (unit), and in the plane perpendicular to it the
/// cluster's x axis projected (a; y's when x is within 1° of j) and b = j × a. Knee flexion about
/// the hinge is then the planar rule of conventions.md on each cluster's projection onto its plane:
///
///     tilt_k = atan2(−up·b_k, up·a_k),   knee = tilt_shank − tilt_thigh   (+ the mounting offset),
///
/// where up is the world up in the cluster's axes (InclinationEstimator). The shank's rotation
/// relative to the thigh about the hinge turns the in-plane part of up by the same angle in
/// either cluster, and keeps its part along the axis; the heading, unobservable without a
/// magnetometer, is not needed. For boards mounted in the sagittal plane (j = z) this is exactly
/// the planar tilt. Singular when the hinge is vertical (up along j): flagged by up_in_plane().
struct HingePlane {
  std::array<double, 3> j{0.0, 0.0, 1.0};
  std::array<double, 3> a{1.0, 0.0, 0.0};
  std::array<double, 3> b{0.0, 1.0, 0.0};

  static HingePlane from_axis(const std::array<double, 3>& axis) noexcept {
    HingePlane h;
    const double n = detail::norm3(axis);
    if (!(n > 0.0) || !std::isfinite(n)) return h;
    h.j = {axis[0] / n, axis[1] / n, axis[2] / n};
    detail::Vec3 x{1.0, 0.0, 0.0};
    if (std::abs(h.j[0]) > std::cos(3.14159265358979323846 / 180.0)) x = {0.0, 1.0, 0.0};
    const double d = detail::dot3(x, h.j);
    detail::Vec3 a{x[0] - d * h.j[0], x[1] - d * h.j[1], x[2] - d * h.j[2]};
    const double na = detail::norm3(a);
    h.a = {a[0] / na, a[1] / na, a[2] / na};
    h.b = detail::cross3(h.j, h.a);
    return h;
  }
  /// The cluster's tilt in its hinge plane, degrees.
  double tilt_deg(const std::array<double, 3>& up) const noexcept {
    return std::atan2(-detail::dot3(up, b), detail::dot3(up, a)) * 180.0 / 3.14159265358979323846;
  }
  /// Length of up's projection onto the plane (1 = hinge horizontal; near 0 the tilt is undefined).
  double up_in_plane(const std::array<double, 3>& up) const noexcept {
    const double p = detail::dot3(up, a), q = detail::dot3(up, b);
    return std::sqrt(p * p + q * q);
  }
  /// The cluster's rate about its hinge axis, °/s.
  double rate_dps(const std::array<double, 3>& gyro_dps) const noexcept { return detail::dot3(gyro_dps, j); }
};

/// Knee flexion about the hinge (degrees, wrapped to ±180°), before any mounting offset is removed.
inline double hinge_knee_deg(const HingePlane& thigh, const std::array<double, 3>& thigh_up, const HingePlane& shank,
                             const std::array<double, 3>& shank_up) noexcept {
  return std::remainder(shank.tilt_deg(shank_up) - thigh.tilt_deg(thigh_up), 360.0);
}

/// Online hinge-axis estimator with a fixed buffer of Capacity informative sample pairs.
template <std::size_t Capacity = 1024>
class HingeAxisEstimator {
  static_assert(Capacity >= 16, "HingeAxisEstimator needs a buffer of at least 16 samples");

 public:
  /// Everything update() changes, plain and copyable (the buffer of informative pairs, the counters,
  /// the solver's point, the estimate): set_state(get_state()) into an estimator of the same
  /// parameters continues bit for bit.
  struct State {
    std::array<std::array<detail::Vec3, 2>, Capacity> buf{};
    std::size_t size{0}, head{0}, since{0}, skip{0};
    std::array<double, 4> x{};
    HingeAxes axes{};
  };

  explicit HingeAxisEstimator(const HingeAxisParams& p = {}) : p_((p.validate(Capacity), p)) {}

  /// One pair of gyro samples (°/s, each in its own cluster's axes). Returns true when the estimate
  /// changed at this sample.
  bool update(const std::array<double, 3>& thigh_dps, const std::array<double, 3>& shank_dps) noexcept {
    if (!detail::informative(thigh_dps, shank_dps, p_.min_rate_dps)) return false;
    if (++s_.skip < p_.sample_every) return false;
    s_.skip = 0;
    s_.buf[s_.head] = {thigh_dps, shank_dps};
    s_.head = (s_.head + 1) % Capacity;
    if (s_.size < Capacity) ++s_.size;
    ++s_.since;
    if (!s_.axes.valid) {
      if (s_.size < p_.min_samples) return false;
      double cost = 0.0;
      s_.x = detail::hinge_multistart(visitor(), p_, cost);
      s_.axes = detail::hinge_result(s_.x, cost, s_.size);
      s_.since = 0;
      return true;
    }
    if (s_.since < p_.refine_every) return false;
    s_.since = 0;
    const double cost =
        detail::hinge_gauss_newton(s_.x, visitor(), p_.refine_iterations, p_.step_tolerance_rad, p_.damping);
    s_.axes = detail::hinge_result(s_.x, cost, s_.size);
    return true;
  }

  [[nodiscard]] const HingeAxes& axes() const noexcept { return s_.axes; }

  [[nodiscard]] const State& get_state() const noexcept { return s_; }
  void set_state(const State& s) noexcept { s_ = s; }
  /// As constructed.
  void reset() noexcept { s_ = State{}; }

 private:
  auto visitor() const noexcept {
    return [this](auto&& f) {
      for (std::size_t i = 0; i < s_.size; ++i) f(s_.buf[i][0], s_.buf[i][1]);
    };
  }

  HingeAxisParams p_;
  State s_{};
};

}  // namespace gyrogonio
