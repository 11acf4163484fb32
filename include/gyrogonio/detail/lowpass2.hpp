// SPDX-License-Identifier: MIT
#pragma once
/// @file detail/lowpass2.hpp
/// A second-order Butterworth low-pass over N channels at a fixed sample rate (bilinear transform
/// with pre-warping), direct form II transposed, state in double. Plain data: coefficients and
/// state are public arrays so that an estimator's State can hold them.

#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>

namespace gyrogonio::detail {

struct Lowpass2Coeffs {
  double b0{1.0}, b1{0.0}, b2{0.0}, a1{0.0}, a2{0.0};

  /// Cut-off for a time constant: fc = √2 / (2π τ), the choice that makes a second-order
  /// Butterworth's step response settle like a first-order filter of time constant τ.
  static Lowpass2Coeffs from_tau(double tau_s, double sample_rate_hz) noexcept {
    const double fc = std::numbers::sqrt2 / (2.0 * std::numbers::pi * tau_s);
    return from_cutoff(fc, sample_rate_hz);
  }
  /// Precondition: 0 < fc < sample_rate_hz / 2.
  static Lowpass2Coeffs from_cutoff(double fc_hz, double sample_rate_hz) noexcept {
    const double k = std::tan(std::numbers::pi * fc_hz / sample_rate_hz);
    const double norm = 1.0 / (1.0 + std::numbers::sqrt2 * k + k * k);
    Lowpass2Coeffs c;
    c.b0 = k * k * norm;
    c.b1 = 2.0 * c.b0;
    c.b2 = c.b0;
    c.a1 = 2.0 * (k * k - 1.0) * norm;
    c.a2 = (1.0 - std::numbers::sqrt2 * k + k * k) * norm;
    return c;
  }
};

template <std::size_t N>
struct Lowpass2State {
  std::array<double, N> s0{};
  std::array<double, N> s1{};

  /// The state of a filter that has seen `x` forever (its output is `x`).
  void settle(const Lowpass2Coeffs& c, const std::array<double, N>& x) noexcept {
    for (std::size_t i = 0; i < N; ++i) {
      s1[i] = (c.b2 - c.a2) * x[i];
      s0[i] = (c.b1 - c.a1) * x[i] + s1[i];
    }
  }
  std::array<double, N> step(const Lowpass2Coeffs& c, const std::array<double, N>& x) noexcept {
    std::array<double, N> y{};
    for (std::size_t i = 0; i < N; ++i) {
      y[i] = c.b0 * x[i] + s0[i];
      s0[i] = c.b1 * x[i] - c.a1 * y[i] + s1[i];
      s1[i] = c.b2 * x[i] - c.a2 * y[i];
    }
    return y;
  }
};

}  // namespace gyrogonio::detail
