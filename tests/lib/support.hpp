// SPDX-License-Identifier: MIT
#pragma once
// Test support: exact sensor readings of a segment rotating about its cluster (no translation),
// so the accelerometer reads gravity only: ax = cos θ, ay = −sin θ, gz = dθ/dt.
#include "gyrogonio/sample.hpp"

#include <cmath>
#include <numbers>

namespace gyrogonio::test {

inline constexpr double kDeg = std::numbers::pi / 180.0;

template <class S>
ClusterSample<S> reading(double tilt_deg, double rate_dps, double gyro_offset_dps = 0.0) {
  return {static_cast<S>(std::cos(tilt_deg * kDeg)), static_cast<S>(-std::sin(tilt_deg * kDeg)),
          static_cast<S>(rate_dps + gyro_offset_dps)};
}

/// The paper's single-segment sweep: still for `still_s`, a smooth (raised-cosine velocity)
/// sweep of `range_deg` in `sweep_s`, then still again.
struct Sweep {
  double start_deg{0.0}, range_deg{95.0}, still_s{2.0}, sweep_s{2.0};
  double tilt(double t) const {
    const double u = (t - still_s) / sweep_s;
    if (u <= 0) return start_deg;
    if (u >= 1) return start_deg + range_deg;
    return start_deg + range_deg * (u - std::sin(2 * std::numbers::pi * u) / (2 * std::numbers::pi));
  }
  double rate(double t) const {
    const double u = (t - still_s) / sweep_s;
    if (u <= 0 || u >= 1) return 0.0;
    return range_deg / sweep_s * (1 - std::cos(2 * std::numbers::pi * u));
  }
  double duration() const { return 2 * still_s + sweep_s; }
};

}  // namespace gyrogonio::test
