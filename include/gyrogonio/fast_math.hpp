// SPDX-License-Identifier: MIT
#pragma once
/// @file fast_math.hpp
/// A branch-free polynomial atan2 for the accelerometer tilt of eq. (1) of Williamson & Andrews
/// 2001, written once for `double` and for GCC/Clang vectors of `double` (the lock-step batch
/// path, batch.hpp), so both compute bit-identical values.
///
/// Selected per estimator by `SegmentParams::fast_atan2` / `AccelOnlyParams::fast_atan2`
/// (default false: std::atan2, the paper-faithful mode).
///
/// Derivation (bench/fit_atan.py): with a = min(|x|, |y|) / max(|x|, |y|) in [0, 1], atan(a) is
/// an odd polynomial a·q(a²) of degree 17 whose 9 coefficients are the minimax (Remez exchange)
/// fit of the absolute error on [0, 1]; the octant is restored with π/2 − r, π − r and −r.
///
/// Maximum error, checked against std::atan2 on a dense grid in tests/lib/test_fast_math.cpp:
/// kFastAtan2MaxErrorRad = 6e-9 rad (3.4e-7°) for finite inputs. That is 3.4e-6 of the paper's
/// stillness threshold σ = 0.1°, and the SD of eq. (6) moves by at most the error's own spread,
/// so a still/moving decision changes only for a window whose SD lies within 3.4e-7° of σ.
/// Differences from std::atan2: (±0, −0) gives ±0 (std: ±π), a negative zero y gives +0; infinite
/// or NaN inputs give unspecified values (the estimators never pass them: they are flagged first).

#include <numbers>

namespace gyrogonio {

/// Bound on |fast_atan2(y, x) − atan2(y, x)| for finite (x, y), in radians (tested).
inline constexpr double kFastAtan2MaxErrorRad = 6e-9;

namespace detail {

/// Minimax coefficients of atan(a) ≈ a·Σ c_j a^(2j) on [0, 1] (bench/fit_atan.py, 9 terms).
inline constexpr double kAtanPoly[9] = {
    0.99999988638307347,  -0.33332597028804217, 0.19985906778195031,
    -0.14161229277959386, 0.1049894637608632,   -0.072348579547355546,
    0.039781230031943622, -0.014401361662948989, 0.0024567254738004952};

}  // namespace detail

/// r = atan2(y, x) in radians, lane-wise, for `double` or a GCC vector of `double`; see the file
/// comment for the error bound. No branches, so a vector of lanes costs one evaluation. Takes and
/// gives references so that wide vectors never cross a call by value (their ABI depends on -m flags).
template <class V>
[[gnu::always_inline]] inline void fast_atan2_lanes(const V& y, const V& x, V& out) noexcept {
  const V ax = x < 0.0 ? -x : x;
  const V ay = y < 0.0 ? -y : y;
  const V mn = ay < ax ? ay : ax;
  const V mx = ay < ax ? ax : ay;
  const V den = mx > 0.0 ? mx : mx + 1.0;  // (0, 0): 0 / 1 instead of 0 / 0
  const V a = mn / den;
  const V s = a * a;
  using detail::kAtanPoly;
  V p = s * kAtanPoly[8] + kAtanPoly[7];
  p = p * s + kAtanPoly[6];
  p = p * s + kAtanPoly[5];
  p = p * s + kAtanPoly[4];
  p = p * s + kAtanPoly[3];
  p = p * s + kAtanPoly[2];
  p = p * s + kAtanPoly[1];
  p = p * s + kAtanPoly[0];
  V r = p * a;
  r = ay > ax ? std::numbers::pi / 2 - r : r;
  r = x < 0.0 ? std::numbers::pi - r : r;
  out = y < 0.0 ? -r : r;
}

/// atan2(y, x) in radians; |error| <= kFastAtan2MaxErrorRad for finite inputs.
inline double fast_atan2(double y, double x) noexcept {
  double r;
  fast_atan2_lanes(y, x, r);
  return r;
}

}  // namespace gyrogonio
