// SPDX-License-Identifier: MIT
#pragma once
/// @file calibration.hpp
/// Accelerometer calibration: one axis at ±1 g (the paper's bench calibration, section 3.1) and a
/// general linear 2-axis form. Kept out of the estimators' headers (it brings <Eigen/Core>).

#include <Eigen/Core>

#include <cmath>
#include <stdexcept>
#include <string>

namespace gyrogonio {

/// One accelerometer axis calibrated at ±1 g: calibrated = (raw − offset) / scale.
struct AxisCalibration {
  double offset{0.0};  ///< reading at 0 g, in the raw unit
  double scale{1.0};   ///< raw units per g

  /// From the readings with the axis pointing up (+1 g) and down (−1 g), in any raw unit
  /// (the paper's bench calibration, section 3.1).
  static AxisCalibration from_plus_minus_1g(double reading_at_plus_1g, double reading_at_minus_1g) {
    if (!std::isfinite(reading_at_plus_1g) || !std::isfinite(reading_at_minus_1g)) {
      throw std::invalid_argument("AxisCalibration: the ±1 g readings must be finite");
    }
    const double scale = 0.5 * (reading_at_plus_1g - reading_at_minus_1g);
    if (!(std::abs(scale) > 0.0)) {
      throw std::invalid_argument("AxisCalibration: the +1 g and −1 g readings are equal (" +
                                  std::to_string(reading_at_plus_1g) + "); the axis cannot be calibrated");
    }
    return {0.5 * (reading_at_plus_1g + reading_at_minus_1g), scale};
  }

  double apply(double raw) const noexcept { return (raw - offset) / scale; }
};

/// General linear calibration of a cluster's accelerometer, a = M (raw − offset), so that
/// cross-axis sensitivity and misalignment can be expressed; from_axes() gives the diagonal case.
struct AccelCalibration {
  Eigen::Matrix2d matrix{Eigen::Matrix2d::Identity()};
  Eigen::Vector2d offset{Eigen::Vector2d::Zero()};

  static AccelCalibration from_axes(const AxisCalibration& x, const AxisCalibration& y) {
    AccelCalibration c;
    c.matrix << 1.0 / x.scale, 0.0, 0.0, 1.0 / y.scale;
    c.offset << x.offset, y.offset;
    return c;
  }

  template <class Scalar>
  void apply(Scalar& ax, Scalar& ay) const noexcept {
    const Eigen::Vector2d a =
        matrix * (Eigen::Vector2d(static_cast<double>(ax), static_cast<double>(ay)) - offset);
    ax = static_cast<Scalar>(a.x());
    ay = static_cast<Scalar>(a.y());
  }
};

}  // namespace gyrogonio
