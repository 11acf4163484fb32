// SPDX-License-Identifier: MIT
#pragma once
/// @file detail/quat.hpp
/// The few unit-quaternion and 3-vector operations the 6-axis estimators need, on plain
/// std::array<double, N> so that their state stays trivially copyable. Hamilton convention,
/// q = (w, x, y, z); rotate(q, v) maps a vector from the quaternion's body frame to its reference.

#include <array>
#include <cmath>

namespace gyrogonio::detail {

using Quat = std::array<double, 4>;
using Vec3 = std::array<double, 3>;
using Mat3 = std::array<double, 9>;  ///< row major

inline constexpr Quat kQuatIdentity{1.0, 0.0, 0.0, 0.0};

inline Quat quat_mul(const Quat& a, const Quat& b) noexcept {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
          a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
          a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}

inline Quat quat_conj(const Quat& q) noexcept { return {q[0], -q[1], -q[2], -q[3]}; }

inline Quat quat_normalised(const Quat& q) noexcept {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(n > 0.0) || !std::isfinite(n)) return kQuatIdentity;
  return {q[0] / n, q[1] / n, q[2] / n, q[3] / n};
}

/// Rotation matrix of a unit quaternion (body → reference), row major.
inline Mat3 quat_matrix(const Quat& q) noexcept {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  return {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
          2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
          2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
}

inline Vec3 mat_vec(const Mat3& m, const Vec3& v) noexcept {
  return {m[0] * v[0] + m[1] * v[1] + m[2] * v[2], m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
          m[6] * v[0] + m[7] * v[1] + m[8] * v[2]};
}

inline Vec3 mat_t_vec(const Mat3& m, const Vec3& v) noexcept {
  return {m[0] * v[0] + m[3] * v[1] + m[6] * v[2], m[1] * v[0] + m[4] * v[1] + m[7] * v[2],
          m[2] * v[0] + m[5] * v[1] + m[8] * v[2]};
}

inline Vec3 rotate(const Quat& q, const Vec3& v) noexcept { return mat_vec(quat_matrix(q), v); }

/// The quaternion of the rotation vector `r` (axis × angle, radians).
inline Quat quat_from_rotvec(const Vec3& r) noexcept {
  const double a = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  if (a < 1e-12) return quat_normalised({1.0, r[0] / 2, r[1] / 2, r[2] / 2});
  const double s = std::sin(a / 2) / a;
  return {std::cos(a / 2), r[0] * s, r[1] * s, r[2] * s};
}

inline double norm3(const Vec3& v) noexcept { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

}  // namespace gyrogonio::detail
