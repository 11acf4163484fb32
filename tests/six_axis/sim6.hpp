// SPDX-License-Identifier: MIT
#pragma once
// A rigid body with a known orientation history, for the 6-axis tests: the body rate is a given
// function of time, the true orientation its exact integral (fine sub-steps of the exact
// exponential), the accelerometer the specific force R^T (up + a_lin) in g, the gyro the body rate
// plus a constant bias. Independent of the estimator: it never calls it.
#include "gyrogonio/detail/quat.hpp"

#include <array>
#include <cmath>
#include <functional>
#include <vector>

namespace six_axis_test {

namespace dq = gyrogonio::detail;

struct SimTrial {
  std::vector<double> t;
  std::vector<std::array<double, 6>> imu;   // ax ay az (g), gx gy gz (dps)
  std::vector<std::array<double, 3>> up;    // true world up in sensor axes
};

struct SimSpec {
  double rate_hz{200.0};
  double duration_s{60.0};
  dq::Quat q0{dq::kQuatIdentity};                              // initial sensor → world
  std::function<dq::Vec3(double)> omega_dps;                   // body rate, sensor axes
  std::function<dq::Vec3(double)> accel_world_g = [](double) { return dq::Vec3{}; };  // linear acceleration
  dq::Vec3 bias_dps{};
};

inline SimTrial simulate6(const SimSpec& s) {
  SimTrial tr;
  const long n = std::lround(s.duration_s * s.rate_hz);
  const double dt = 1.0 / s.rate_hz;
  dq::Quat q = s.q0;
  constexpr int kSub = 20;
  constexpr double kRad = 3.14159265358979323846 / 180.0;
  for (long i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt;
    if (i > 0) {
      for (int k = 0; k < kSub; ++k) {
        const double tm = t - dt + (k + 0.5) * dt / kSub;
        const dq::Vec3 w = s.omega_dps(tm);
        const double h = dt / kSub * kRad;
        q = dq::quat_normalised(dq::quat_mul(q, dq::quat_from_rotvec({w[0] * h, w[1] * h, w[2] * h})));
      }
    }
    const dq::Mat3 r = dq::quat_matrix(q);
    const dq::Vec3 up{r[6], r[7], r[8]};
    const dq::Vec3 al = s.accel_world_g(t);
    const dq::Vec3 f = dq::mat_t_vec(r, {al[0], al[1], al[2] + 1.0});
    const dq::Vec3 w = s.omega_dps(t);
    tr.t.push_back(t);
    tr.up.push_back(up);
    tr.imu.push_back({f[0], f[1], f[2], w[0] + s.bias_dps[0], w[1] + s.bias_dps[1], w[2] + s.bias_dps[2]});
  }
  return tr;
}

inline double angle_deg(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  const double na = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  const double nb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
  double c = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (na * nb);
  c = c > 1 ? 1 : (c < -1 ? -1 : c);
  return std::acos(c) / 3.14159265358979323846 * 180.0;
}

}  // namespace six_axis_test
