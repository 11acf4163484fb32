// SPDX-License-Identifier: MIT
#pragma once
/// @file input_map.hpp
/// The input options of `gyrogonio estimate` (units, calibration, axis maps, tilt offsets;
/// options::InputOptions → io::TrialOptions) applied to raw LCM messages, the same way by the live
/// bridge and by the `.lcmlog` trial loader, so that both see the same samples.
///
/// With a calibration (`--calibration`), the message's raw ADC counts (`raw_counts`, `has_raw`) are
/// the source and the calibration turns them into g and deg/s; a message without raw counts cannot
/// be calibrated and counts as malformed. Otherwise the g and deg/s fields are the source, in the
/// units of --accel-unit / --gyro-unit.
///
/// 6-axis messages (raw_imu_t, raw_imu_pair_t) take the 6-axis form of each option, as a 6-axis CSV
/// does (io::TrialStream::convert6): the calibration's az, gx, gy beside ax, ay, gz, the 3-axis maps
/// (`x=ay,y=-az,z=-ax`) and the tilt offset as a turn of the board about its z, specific force and
/// rate alike.
#include "bridge/bridge_core.hpp"
#include "io/trial.hpp"

#include <gyrogonio/tilt.hpp>

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

namespace gyrogonio::bridge {

class InputMap {
 public:
  InputMap() = default;
  explicit InputMap(const io::TrialOptions& o) : o_(o) {
    const double offs[2] = {o.thigh_tilt_offset_deg, o.shank_tilt_offset_deg};
    for (int k = 0; k < 2; ++k) {
      c_[k] = std::cos(offs[k] * kRadPerDeg);
      s_[k] = std::sin(offs[k] * kRadPerDeg);
    }
  }
  /// True when raw counts, not the g and deg/s fields, are the source.
  bool calibrated() const noexcept { return o_.calibration.has_value(); }

  /// The sample a message carries: its raw counts (calibrated) or its fields. nullopt when it must be
  /// calibrated and has no raw counts.
  static std::optional<ClusterSample<double>> source(bool calibrated, bool has_raw, const std::int32_t* counts,
                                                     double ax, double ay, double gz) noexcept {
    if (!calibrated) return ClusterSample<double>{ax, ay, gz};
    if (!has_raw) return std::nullopt;
    return ClusterSample<double>{static_cast<double>(counts[0]), static_cast<double>(counts[1]),
                                 static_cast<double>(counts[2])};
  }

  /// A 6-axis message's sample: its six raw counts (ax, ay, az, gx, gy, gz) when calibrated, else its fields.
  static std::optional<ImuSample<double>> source6(bool calibrated, bool has_raw, const std::int32_t* counts,
                                                  const ImuSample<double>& fields) noexcept {
    if (!calibrated) return fields;
    if (!has_raw) return std::nullopt;
    return ImuSample<double>{static_cast<double>(counts[0]), static_cast<double>(counts[1]),
                             static_cast<double>(counts[2]), static_cast<double>(counts[3]),
                             static_cast<double>(counts[4]), static_cast<double>(counts[5])};
  }

  /// Why the axis maps cannot be read for this kind of input ("" when they can): `--thigh-axes
  /// x=ay,y=-az,z=-ax` is a 6-axis map only, `x=-ay,y=ax,z=-gz` a planar one (io::TrialOptions).
  std::string map_error(bool six_axis) const {
    if (six_axis) return !o_.thigh_axes3_error.empty() ? o_.thigh_axes3_error : o_.shank_axes3_error;
    return !o_.thigh_axes_error.empty() ? o_.thigh_axes_error : o_.shank_axes_error;
  }

  /// Units or calibration, then the axis map, then the tilt offset (as io::TrialStream does for a CSV).
  ClusterSample<double> apply(Cluster c, const ClusterSample<double>& raw) const noexcept {
    const int k = c == Cluster::kThigh ? 0 : 1;
    ClusterSample<double> s = raw;
    if (o_.calibration) {
      s = o_.calibration->apply(static_cast<Cluster>(k), s);
    } else {
      if (o_.accel_unit == io::AccelUnit::kMps2) {
        s.ax_g /= io::kStandardGravity;
        s.ay_g /= io::kStandardGravity;
      }
      if (o_.gyro_unit == io::GyroUnit::kRads) s.gz_dps *= kDegPerRad;
    }
    s = (k == 0 ? o_.thigh_axes : o_.shank_axes).apply(s);
    if (s_[k] != 0.0) {  // the cluster reads the segment tilt plus the offset: rotate back
      const double ax = s.ax_g, ay = s.ay_g;
      s.ax_g = ax * c_[k] - ay * s_[k];
      s.ay_g = ay * c_[k] + ax * s_[k];
    }
    return s;
  }

  /// The 6-axis form of apply(), step for step io::TrialStream::convert6.
  ImuSample<double> apply6(Cluster c, const ImuSample<double>& raw) const noexcept {
    const int k = c == Cluster::kThigh ? 0 : 1;
    double v[6] = {raw.ax_g, raw.ay_g, raw.az_g, raw.gx_dps, raw.gy_dps, raw.gz_dps};
    if (o_.calibration) {
      o_.calibration->apply6(static_cast<Cluster>(k), v);
    } else {
      if (o_.accel_unit == io::AccelUnit::kMps2)
        for (int i = 0; i < 3; ++i) v[i] /= io::kStandardGravity;
      if (o_.gyro_unit == io::GyroUnit::kRads)
        for (int i = 3; i < 6; ++i) v[i] *= kDegPerRad;
    }
    const AxisMap3& m = k == 0 ? o_.thigh_axes3 : o_.shank_axes3;
    m.apply(v[0], v[1], v[2]);
    m.apply(v[3], v[4], v[5]);
    if (s_[k] != 0.0) {  // the board turned by -offset about its z, specific force and rate alike
      for (int i : {0, 3}) {
        const double x = v[i], y = v[i + 1];
        v[i] = x * c_[k] - y * s_[k];
        v[i + 1] = y * c_[k] + x * s_[k];
      }
    }
    return {v[0], v[1], v[2], v[3], v[4], v[5]};
  }

 private:
  io::TrialOptions o_{};
  double c_[2]{1.0, 1.0}, s_[2]{0.0, 0.0};
};

}  // namespace gyrogonio::bridge
