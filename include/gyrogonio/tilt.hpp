// SPDX-License-Identifier: MIT
#pragma once
/// @file tilt.hpp
/// Accelerometer tilt, angle wrapping and per-cluster axis mapping (calibration: calibration.hpp).

#include "gyrogonio/sample.hpp"

#include <cmath>
#include <initializer_list>
#include <numbers>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

namespace gyrogonio {

namespace detail {
/// `s` without its leading and trailing spaces and tabs (the axis-map parsers' terms).
constexpr std::string_view trim_blanks(std::string_view s) noexcept {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

/// The axis-map parsers' failure: a callable that throws std::invalid_argument "axis map '<text>'<kind>:
/// <why...> (expected e.g. <example>)". Messages are built by append(): GCC 12 at -O3 warns falsely
/// (-Wrestrict, PR 105329) on `"literal" + std::string`.
inline auto axis_map_failure(std::string_view text, std::string_view kind, std::string_view example) {
  return [text, kind, example](std::initializer_list<std::string_view> why) {
    std::string msg = "axis map '";
    msg.append(text).append("'").append(kind).append(": ");
    for (std::string_view w : why) msg.append(w);
    msg.append(" (expected e.g. ").append(example).append(")");
    throw std::invalid_argument(msg);
  };
}

/// One term "lhs=±rhs" of an axis map: both sides trimmed, the sign taken off rhs.
struct AxisTerm {
  std::string_view lhs, rhs;
  double sign{1.0};
};

/// Calls on_term(AxisTerm) for each comma-separated term of `text` in order; a term without '='
/// goes to fail (axis_map_failure).
template <class Fail, class OnTerm>
void for_each_axis_term(std::string_view text, const Fail& fail, OnTerm&& on_term) {
  std::string_view rest = text;
  while (!rest.empty()) {
    const auto comma = rest.find(',');
    const std::string_view term = trim_blanks(rest.substr(0, comma));
    rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
    const auto eq = term.find('=');
    if (eq == std::string_view::npos) fail({"term '", term, "' has no '='"});
    AxisTerm t{trim_blanks(term.substr(0, eq)), trim_blanks(term.substr(eq + 1))};
    if (!t.rhs.empty() && (t.rhs.front() == '-' || t.rhs.front() == '+')) {
      t.sign = t.rhs.front() == '-' ? -1.0 : 1.0;
      t.rhs.remove_prefix(1);
    }
    on_term(t);
  }
}
}  // namespace detail

inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;
inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;

/// Tilt of a segment from its accelerometer, in degrees: θ = atan2(−ay, ax).
/// A still segment at tilt θ reads ax = cos θ, ay = −sin θ (docs/conventions.md). atan2 rather than
/// asin: defined for any input and less sensitive to noise, eq. (1) of Williamson & Andrews 2001.
template <class Scalar>
Scalar accel_tilt_deg(Scalar ax_g, Scalar ay_g) noexcept {
  static_assert(std::is_floating_point_v<Scalar>, "accel_tilt_deg needs a floating-point Scalar");
  return static_cast<Scalar>(std::atan2(-static_cast<double>(ay_g), static_cast<double>(ax_g)) * kDegPerRad);
}

namespace detail {
/// wrap_deg's rare case, out of line so that the common case inlines wherever it is called.
[[gnu::cold, gnu::noinline]] inline double wrap_deg_outside(double a) noexcept {
  double w = std::fmod(a + 180.0, 360.0);
  if (w < 0.0) w += 360.0;
  return w - 180.0;
}
}  // namespace detail

/// Wraps an angle to [−180, 180).
inline double wrap_deg(double a) noexcept {
  if (a >= -180.0 && a < 180.0) [[likely]] return a;  // the common case costs one compare
  return detail::wrap_deg_outside(a);
}

/// Continues `a` (any branch) to the branch nearest `reference`: unwrapping one step.
inline double unwrap_near_deg(double a, double reference) noexcept {
  return reference + wrap_deg(a - reference);
}

/// Maps a mounted cluster's sensor axes onto the segment axes of docs/conventions.md:
/// each of x and y is ±ax or ±ay of the sensor, z is ±gz. Mounting is configuration, not code.
struct AxisMap {
  enum class Source : unsigned char { kAx, kAy };
  Source x_from{Source::kAx};
  Source y_from{Source::kAy};
  double x_sign{1.0};
  double y_sign{1.0};
  double z_sign{1.0};

  /// Parses "x=-ay,y=ax,z=-gz" (any order, spaces allowed; missing terms keep the identity).
  static AxisMap parse(std::string_view text) {
    AxisMap m;
    bool seen_x = false, seen_y = false;
    const auto fail = detail::axis_map_failure(text, "", "x=-ay,y=ax,z=-gz");
    detail::for_each_axis_term(text, fail, [&](const detail::AxisTerm& t) {
      const std::string_view lhs = t.lhs, rhs = t.rhs;
      if (lhs == "x" || lhs == "y") {
        Source src{};
        if (rhs == "ax") src = Source::kAx;
        else if (rhs == "ay") src = Source::kAy;
        else fail({"'", lhs, "' must come from ax or ay, not '", rhs, "'"});
        if (lhs == "x") { m.x_from = src; m.x_sign = t.sign; seen_x = true; }
        else { m.y_from = src; m.y_sign = t.sign; seen_y = true; }
      } else if (lhs == "z") {
        if (rhs != "gz") fail({"'z' must come from gz, not '", rhs, "'"});
        m.z_sign = t.sign;
      } else {
        fail({"unknown axis '", lhs, "'"});
      }
    });
    if (seen_x && seen_y && m.x_from == m.y_from) fail({"x and y come from the same sensor axis"});
    if (seen_x != seen_y && (seen_x ? m.x_from == Source::kAy : m.y_from == Source::kAx)) {
      fail({"x and y come from the same sensor axis"});
    }
    return m;
  }

  template <class Scalar>
  ClusterSample<Scalar> apply(const ClusterSample<Scalar>& s) const noexcept {
    auto pick = [&](Source src) { return src == Source::kAx ? s.ax_g : s.ay_g; };
    return {static_cast<Scalar>(x_sign * pick(x_from)), static_cast<Scalar>(y_sign * pick(y_from)),
            static_cast<Scalar>(z_sign * s.gz_dps)};
  }
};

/// The 6-axis form of AxisMap: each segment axis x, y, z is one of the sensor's axes with a sign,
/// the same for the accelerometer and the gyro (a 6-axis board has one set of axes), so "x=-ay"
/// and "x=-gy" say the same. A planar map such as "x=-ay,y=ax,z=-gz" reads the same way; terms left
/// out keep their own axis. The map must be a rotation (a signed permutation of determinant +1):
/// a reflection would turn the gyro's sense against the accelerometer's.
struct AxisMap3 {
  int src[3]{0, 1, 2};         ///< sensor axis (0 x, 1 y, 2 z) of segment axis x, y, z
  double sign[3]{1.0, 1.0, 1.0};

  /// Parses "x=ay,y=-az,z=-ax" (any order; ax/gx, ay/gy, az/gz name the same sensor axis).
  static AxisMap3 parse(std::string_view text) {
    AxisMap3 m;
    const auto fail = detail::axis_map_failure(
        text, " (6-axis)", "x=ay,y=-az,z=-ax: each of x, y, z from one of ax, ay, az or gx, gy, gz");
    detail::for_each_axis_term(text, fail, [&](const detail::AxisTerm& t) {
      const std::string_view lhs = t.lhs, rhs = t.rhs;
      int out = -1;
      if (lhs == "x") out = 0;
      else if (lhs == "y") out = 1;
      else if (lhs == "z") out = 2;
      else fail({"unknown axis '", lhs, "'"});
      if (rhs.size() != 2 || (rhs[0] != 'a' && rhs[0] != 'g') || rhs[1] < 'x' || rhs[1] > 'z') {
        fail({"'", lhs, "' must come from ax, ay, az, gx, gy or gz, not '", rhs, "'"});
      }
      m.src[out] = rhs[1] - 'x';
      m.sign[out] = t.sign;
    });
    if (m.src[0] == m.src[1] || m.src[0] == m.src[2] || m.src[1] == m.src[2]) {
      fail({"two segment axes come from the same sensor axis"});
    }
    // The determinant of a signed permutation: the signs' product times the permutation's parity.
    const bool even = (m.src[0] == 0 && m.src[1] == 1) || (m.src[0] == 1 && m.src[1] == 2) ||
                      (m.src[0] == 2 && m.src[1] == 0);
    if (m.sign[0] * m.sign[1] * m.sign[2] * (even ? 1.0 : -1.0) < 0.0) {
      fail({"a reflection, not a rotation: flip the sign of one axis"});
    }
    return m;
  }

  /// v in the sensor's axes → the segment's.
  template <class Scalar>
  void apply(Scalar& x, Scalar& y, Scalar& z) const noexcept {
    const Scalar in[3] = {x, y, z};
    x = static_cast<Scalar>(sign[0] * in[src[0]]);
    y = static_cast<Scalar>(sign[1] * in[src[1]]);
    z = static_cast<Scalar>(sign[2] * in[src[2]]);
  }
};

}  // namespace gyrogonio
