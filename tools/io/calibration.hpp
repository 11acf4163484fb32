// SPDX-License-Identifier: MIT
#pragma once
/// @file calibration.hpp
/// Calibration file for trials recorded in raw units (e.g. ADC counts): per cluster and axis,
/// calibrated = (raw − offset) / scale, giving g for ax/ay and deg/s for gz.
///
///     cluster,axis,offset,scale
///     thigh,ax,2047.5,612.25
///     ...
/// Axes absent from the file keep offset 0, scale 1. A 6-axis trial's extra columns have the axes
/// az (g), gx and gy (deg/s), read by apply6().
#include <gyrogonio/calibration.hpp>
#include <gyrogonio/sample.hpp>
#include <gyrogonio/tilt.hpp>

#include <array>
#include <string>

namespace gyrogonio::io {

enum class Axis : int { kAx = 0, kAy = 1, kGz = 2, kAz = 3, kGx = 4, kGy = 5 };
inline constexpr int kAxisCount = 6;

struct Calibration {
  /// [cluster][axis]; AxisCalibration's "scale" is raw units per g (or per deg/s for gz).
  std::array<std::array<AxisCalibration, kAxisCount>, 2> axes{};

  AxisCalibration& at(Cluster c, Axis a) { return axes[static_cast<std::size_t>(c)][static_cast<std::size_t>(a)]; }
  const AxisCalibration& at(Cluster c, Axis a) const {
    return axes[static_cast<std::size_t>(c)][static_cast<std::size_t>(a)];
  }
  ClusterSample<double> apply(Cluster c, const ClusterSample<double>& raw) const noexcept {
    return {at(c, Axis::kAx).apply(raw.ax_g), at(c, Axis::kAy).apply(raw.ay_g), at(c, Axis::kGz).apply(raw.gz_dps)};
  }
  /// A 6-axis sample in place: v = {ax, ay, az, gx, gy, gz}.
  void apply6(Cluster c, double (&v)[6]) const noexcept {
    constexpr Axis order[6] = {Axis::kAx, Axis::kAy, Axis::kAz, Axis::kGx, Axis::kGy, Axis::kGz};
    for (int k = 0; k < 6; ++k) v[k] = at(c, order[k]).apply(v[k]);
  }
};

/// Reads a calibration file; InputError (file:line:column) on malformed content, IoError if unreadable.
Calibration read_calibration(const std::string& path);
/// The file's text (written atomically by the caller).
std::string format_calibration(const Calibration& c);

}  // namespace gyrogonio::io
