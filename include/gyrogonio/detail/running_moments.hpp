// SPDX-License-Identifier: MIT
#pragma once
/// @file detail/running_moments.hpp
/// Running first and second moments of a sliding window about an anchor, and the rounding-error
/// bound that lets a check decide "certainly above (or below) a threshold" in O(1) with the same
/// answer as two passes over the window (the auto-nuller's and the robust rest test's screens).

#include <cmath>

namespace gyrogonio::detail {

/// A bound on |running variance − two-pass variance| of a window of n values. With u = 2^-53, k
/// updates since the sums were exact, n = window and Y² the largest (x − a)² entered since: each
/// update rounds twice within (n + 1)·Y², the re-sum n times within n·Y², giving
/// ((2k + n)(n + 1)·3/n + n + 8)·u·Y² for both sums and the formula, and the two-pass mean of values
/// up to X = |a| + Y in size errs by at most n·u·X (its square enters the two-pass variance).
/// Doubled for safety.
inline double running_variance_error_bound(double n, double k, double anchor, double y2max) noexcept {
  constexpr double u = 0x1p-53;
  const double x = std::abs(anchor) + std::sqrt(y2max);
  return 2.0 * (((2.0 * k + n) * (n + 1.0) * 3.0 / n + n + 8.0) * u * y2max + 3.0 * (n * u * x) * (n * u * x));
}

/// Σ(x − a) and Σ(x − a)² over a window, about an anchor a set at the window's first value or at
/// its mean by reanchor(); the caller adds each entering value and removes each leaving one.
struct RunningMoments {
  double anchor{0.0}, s1{0.0}, s2{0.0}, y2max{0.0};

  void start(double x) noexcept {
    anchor = x;
    s1 = s2 = y2max = 0.0;
  }
  void add(double x) noexcept { add_deviation(x - anchor); }
  /// add() of a value whose deviation y = x − anchor the caller has already computed.
  void add_deviation(double y) noexcept {
    s1 += y;
    s2 += y * y;
    y2max = y * y > y2max ? y * y : y2max;
  }
  void remove(double x) noexcept {
    const double y = x - anchor;
    s1 -= y;
    s2 -= y * y;
  }
  /// The population variance (divisor n).
  double variance(double n) const noexcept { return (s2 - s1 * (s1 / n)) / n; }
  double error_bound(double n, double updates) const noexcept {
    return running_variance_error_bound(n, updates, anchor, y2max);
  }
};

}  // namespace gyrogonio::detail
