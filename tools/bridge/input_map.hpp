// SPDX-License-Identifier: MIT
#pragma once
/// @file input_map.hpp
/// The input options of `gyrogonio estimate` (units, calibration, axis maps, tilt offsets;
/// cli::InputOptions → io::TrialOptions) applied to raw LCM messages, the same way by the live
/// bridge and by the `.lcmlog` trial loader, so that both see the same samples.
///
/// With a calibration (`--calibration`), the message's raw ADC counts (`raw_counts`, `has_raw`) are
/// the source and the calibration turns them into g and deg/s; a message without raw counts cannot
/// be calibrated and counts as malformed. Otherwise the g and deg/s fields are the source, in the
/// units of --accel-unit / --gyro-unit.
#include "bridge/bridge_core.hpp"
#include "io/trial.hpp"

#include <gyrogonio/tilt.hpp>

#include <cmath>
#include <cstdint>
#include <optional>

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

  /// Units or calibration, then the axis map, then the tilt offset (as io::TrialStream does for a CSV).
  ClusterSample<double> apply(Cluster c, const ClusterSample<double>& raw) const noexcept {
    const int k = c == Cluster::kThigh ? 0 : 1;
    ClusterSample<double> s = raw;
    if (o_.calibration) {
      s = o_.calibration->apply(static_cast<io::Cluster>(k), s);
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

 private:
  io::TrialOptions o_{};
  double c_[2]{1.0, 1.0}, s_[2]{0.0, 0.0};
};

}  // namespace gyrogonio::bridge
