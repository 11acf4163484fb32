// SPDX-License-Identifier: MIT
#pragma once
/// @file detail/stillness.hpp
/// The sums over an initialisation window that say whether it was still, written once for the
/// paper's methods (segment.hpp; lane-wise in batch.hpp) and the robust method (robust/segment.hpp).
/// Not part of the public API.

#include "gyrogonio/params.hpp"

#include <cstddef>
#include <type_traits>

namespace gyrogonio::detail {

/// Sums over the initialisation window of the specific force (ax, ay in g) and the gyro rate (gz
/// in °/s) as deviations from the window's first sample, so that the variances do not cancel.
/// `V` is double, or a lane vector (batch.hpp: one trial a lane, the same operations in the same
/// order, so that every lane's sums are the scalar ones bit for bit).
template <class V>
struct BasicStillnessSums {
  V ref_ax{}, ref_ay{}, ref_gz{};
  V dx{}, dy{}, dg{}, dx2{}, dy2{}, dg2{};
  long n{0};

  // Always inlined: an out-of-line call in SegmentEstimator::update's initialisation branch cost
  // method C 3 % more instructions per sample in its steady state (bench/compare_trees.sh).
  [[gnu::always_inline]] void add(const V& ax, const V& ay, const V& gz) noexcept {
    if (n == 0) {
      ref_ax = ax;
      ref_ay = ay;
      ref_gz = gz;
    }
    const V x = ax - ref_ax, y = ay - ref_ay, g = gz - ref_gz;
    dx += x;
    dy += y;
    dg += g;
    dx2 += x * x;
    dy2 += y * y;
    dg2 += g * g;
    ++n;
  }

  /// Lane l's sums (a lane vector's only).
  BasicStillnessSums<double> lane(std::size_t l) const noexcept
    requires(!std::is_same_v<V, double>)
  {
    return {ref_ax[l], ref_ay[l], ref_gz[l], dx[l], dy[l], dg[l], dx2[l], dy2[l], dg2[l], n};
  }

  /// The population variances (divide by n, n > 0) over the window: the gyro rate's, (°/s)², and
  /// the specific force's, x plus y, g².
  double gyro_var() const noexcept
    requires std::is_same_v<V, double>
  {
    const double k = static_cast<double>(n);
    const double mg = dg / k;
    return dg2 / k - mg * mg;
  }
  double accel_var() const noexcept
    requires std::is_same_v<V, double>
  {
    const double k = static_cast<double>(n);
    const double mx = dx / k, my = dy / k;
    return dx2 / k - mx * mx + dy2 / k - my * my;
  }

  /// Gyro SD and specific-force SD over the window within SegmentParams' init_still_* limits (an
  /// empty window is still).
  bool still(const SegmentParams& p) const noexcept
    requires std::is_same_v<V, double>
  {
    if (n <= 0) return true;
    return gyro_var() <= p.init_still_gyro_sd_dps * p.init_still_gyro_sd_dps &&
           accel_var() <= p.init_still_accel_sd_g * p.init_still_accel_sd_g;
  }
};

/// The scalar path's sums (SegmentState::still).
using StillnessSums = BasicStillnessSums<double>;

}  // namespace gyrogonio::detail
