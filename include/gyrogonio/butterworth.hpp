// SPDX-License-Identifier: MIT
/// @file butterworth.hpp
/// Butterworth low/high-pass design as second-order sections, a streaming
/// section cascade, and scipy-compatible offline sosfilt / sosfiltfilt.
///
/// Williamson & Andrews 2001 use Butterworth filters in three places: a
/// 4th-order 2.5 Hz low-pass on the accelerometers whose group delay (gd = 16
/// samples at 100 Hz) aligns the gyro integral in eqs. (8)-(9); a 2nd-order
/// 2.5 Hz low-pass run forwards and backwards on the goniometer before eq. (10);
/// and 2nd-order causal low-passes (2.5, 5, 10 Hz) in the residual analysis of
/// Table 5. Everything here exists to reproduce those three uses.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <iomanip>
#include <limits>
#include <numbers>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace gyrogonio {

/// One second-order section, a0 == 1, run in direct form II transposed, the
/// form scipy's sosfilt uses, so a state vector (sosfilt_zi) means the same in
/// both and golden vectors can be compared state for state. First-order
/// sections have b2 == a2 == 0.
struct Biquad {
  double b0{0.0}, b1{0.0}, b2{0.0}, a1{0.0}, a2{0.0};
};

/// A cascade of up to four sections (filter orders 1..8). Fixed capacity so
/// that a filter can live inside a real-time estimator without allocation.
struct Sos {
  std::array<Biquad, 4> sections{};
  int n_sections{0};

  /// Gain at 0 Hz (z = 1): 1 for a Butterworth low-pass, 0 for a high-pass.
  /// (An n_sections outside 0..4 counts only the sections that exist.)
  [[nodiscard]] double dc_gain() const {
    double g = 1.0;
    const int n = n_sections < 0 ? 0 : (n_sections > 4 ? 4 : n_sections);
    for (int i = 0; i < n; ++i) {
      const Biquad& s = sections[static_cast<std::size_t>(i)];
      g *= (s.b0 + s.b1 + s.b2) / (1.0 + s.a1 + s.a2);
    }
    return g;
  }
};

namespace detail {

template <class T>
std::string format_value(T v) {
  std::ostringstream os;
  os << std::setprecision(10) << v;
  return os.str();
}

[[noreturn]] inline void throw_param(std::string_view where, std::string_view name, const std::string& value,
                                     std::string_view range) {
  std::string msg;
  msg.append(where).append(": ").append(name).append(" = ").append(value);
  msg.append(" is outside the allowed range ").append(range);
  throw std::invalid_argument(msg);
}

inline void validate_butterworth(std::string_view where, int order, double cutoff_hz, double sample_rate_hz) {
  if (order < 1 || order > 8) throw_param(where, "order", std::to_string(order), "1..8");
  if (!(std::isfinite(sample_rate_hz) && sample_rate_hz > 0.0))
    throw_param(where, "sample_rate_hz", format_value(sample_rate_hz), "(0, inf) Hz, finite");
  const double nyquist = 0.5 * sample_rate_hz;
  if (!(std::isfinite(cutoff_hz) && cutoff_hz > 0.0 && cutoff_hz < nyquist))
    throw_param(where, "cutoff_hz", format_value(cutoff_hz),
                "0 < cutoff_hz < sample_rate_hz/2 = " + format_value(nyquist) + " Hz");
}

// Sos is a plain aggregate anyone can fill in; an n_sections outside 0..4 would
// index past the fixed array, so every entry point that loops over sections checks it.
inline void validate_sos(std::string_view where, const Sos& sos) {
  if (sos.n_sections < 0 || sos.n_sections > static_cast<int>(sos.sections.size()))
    throw_param(where, "n_sections", std::to_string(sos.n_sections), "0..4");
}

enum class Band { kLow, kHigh };

// Bilinear transform s = K (1 - z^-1) / (1 + z^-1) of the analog sections of a
// Butterworth prototype, with the cutoff pre-warped (Wa = K tan(pi fc / fs)) so
// the -3 dB point lands exactly on cutoff_hz rather than drifting towards
// Nyquist. Working with w = Wa / K = tan(pi fc / fs) keeps every coefficient a
// short rational expression in w; no complex pole arithmetic is needed.
//
// Each section gets unit gain at its own passband centre (DC for low-pass,
// Nyquist for high-pass) instead of scipy's "all gain in the first section":
// the intermediate signals then stay at the input's scale, which matters for
// the float build and for very low cutoffs. The product of responses, and so
// every output, is the same as scipy's.
//
// Sections are ordered as scipy's zpk2sos orders them: the first-order
// (real-pole) section first, then pole pairs of decreasing damping, so the
// pair closest to the unit circle comes last.
inline Sos design(Band band, int order, double cutoff_hz, double sample_rate_hz) {
  const double w = std::tan(std::numbers::pi * cutoff_hz / sample_rate_hz);
  Sos sos;
  int idx = 0;
  if (order % 2 == 1) {
    // Analog Wa / (s + Wa) or s / (s + Wa).
    const double a0 = 1.0 + w;
    Biquad s;
    s.a1 = (w - 1.0) / a0;
    // Gain from the rounded a1 (see below): w / (1 + w) == (1 + a1) / 2 exactly in reals.
    const double g = band == Band::kLow ? 0.5 * (1.0 + s.a1) : 0.5 * (1.0 - s.a1);
    s.b0 = g;
    s.b1 = band == Band::kLow ? g : -g;
    sos.sections[static_cast<std::size_t>(idx++)] = s;
  }
  // Pole pairs of the prototype: s^2 + 2 c s + 1 with c = sin((2k-1) pi / 2N),
  // k = 1 .. N/2. Larger k means larger c (more damping), so walk k downwards.
  // (The idx bound is already implied by the validated order; it lets the
  // compiler see that the fixed-size array cannot overflow.)
  for (int k = order / 2; k >= 1 && idx < static_cast<int>(sos.sections.size()); --k) {
    const double c = std::sin(static_cast<double>(2 * k - 1) * std::numbers::pi / (2.0 * order));
    const double w2 = w * w;
    const double a0 = 1.0 + 2.0 * c * w + w2;
    Biquad s;
    s.a1 = 2.0 * (w2 - 1.0) / a0;
    s.a2 = (1.0 - 2.0 * c * w + w2) / a0;
    // In reals the gain is w^2 / a0 (low-pass) or 1 / a0 (high-pass). Taking it
    // from the rounded a1, a2 instead makes the *realised* passband gain 1 to
    // within an ulp: with w^2 ~ 1e-4 (3 Hz at 1 kHz) 1 + a1 + a2 is a small
    // difference of O(1) numbers, and the textbook form leaves a DC gain error
    // of order 1e-12, i.e. a tilt bias on a still segment.
    const double g = band == Band::kLow ? 0.25 * (1.0 + s.a1 + s.a2) : 0.25 * (1.0 - s.a1 + s.a2);
    s.b0 = g;
    s.b1 = band == Band::kLow ? 2.0 * g : -2.0 * g;
    s.b2 = g;
    sos.sections[static_cast<std::size_t>(idx++)] = s;
  }
  sos.n_sections = idx;
  return sos;
}

}  // namespace detail

/// Butterworth low-pass of order 1..8 as second-order sections, gain 1 at DC.
/// The paper's accelerometer filter is butterworth_lowpass(4, 2.5, 100).
/// @throws std::invalid_argument naming the parameter, its value and the
///         allowed range (order 1..8, sample_rate_hz > 0 finite,
///         0 < cutoff_hz < sample_rate_hz / 2).
inline Sos butterworth_lowpass(int order, double cutoff_hz, double sample_rate_hz) {
  detail::validate_butterworth("butterworth_lowpass", order, cutoff_hz, sample_rate_hz);
  return detail::design(detail::Band::kLow, order, cutoff_hz, sample_rate_hz);
}

/// Butterworth high-pass of order 1..8 as second-order sections, gain 1 at
/// Nyquist. Same validation as butterworth_lowpass().
inline Sos butterworth_highpass(int order, double cutoff_hz, double sample_rate_hz) {
  detail::validate_butterworth("butterworth_highpass", order, cutoff_hz, sample_rate_hz);
  return detail::design(detail::Band::kHigh, order, cutoff_hz, sample_rate_hz);
}

namespace detail {

// Low-frequency group delay, in samples, of one polynomial c0 + c1 z^-1 + c2 z^-2:
// tau(0) = sum(k c_k) / sum(c_k). A high-pass numerator vanishes at z = 1, so
// each root there is divided out first; a factor (1 - z^-1) has a constant
// delay of half a sample, which is its contribution.
inline double poly_dc_delay(double c0, double c1, double c2) {
  double extra = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    const double scale = std::abs(c0) + std::abs(c1) + std::abs(c2);
    const double sum = c0 + c1 + c2;
    if (scale == 0.0 || std::abs(sum) > 1e-12 * scale) break;
    // Synthetic division by (1 - z^-1): q0 = c0, q1 = c1 + q0; remainder c2 + q1 ~ 0.
    const double q0 = c0;
    const double q1 = c1 + q0;
    c0 = q0;
    c1 = q1;
    c2 = 0.0;
    extra += 0.5;
  }
  return extra + (c1 + 2.0 * c2) / (c0 + c1 + c2);
}

}  // namespace detail

/// Group delay in samples as omega -> 0. For a low-pass this is the lag of
/// slow movements behind the filtered accelerometer tilt, which is what the
/// paper's gd compensates in eqs. (8)-(9): butterworth_lowpass(4, 2.5, 100)
/// gives about 16.6 samples, which the paper truncates to gd = 16.
/// For a section with a zero at DC (high-pass) the zero's constant half-sample
/// delay is used in place of the undefined 0/0 ratio.
inline double group_delay_samples(const Sos& sos) {
  detail::validate_sos("group_delay_samples", sos);
  double gd = 0.0;
  for (int i = 0; i < sos.n_sections; ++i) {
    const Biquad& s = sos.sections[static_cast<std::size_t>(i)];
    // A stable denominator never vanishes at z = 1, so its ratio needs no deflation.
    gd += detail::poly_dc_delay(s.b0, s.b1, s.b2) - (s.a1 + 2.0 * s.a2) / (1.0 + s.a1 + s.a2);
  }
  return gd;
}

/// Per-section DF2T state that makes the cascade's output constant from the
/// first sample for a unit step input (scipy.signal.sosfilt_zi). Multiply by
/// x0 for a constant input x0. Starting from this state rather than zero avoids
/// a start-up transient that would otherwise look like a real movement to the
/// auto-resetting rule.
inline std::array<std::array<double, 2>, 4> sosfilt_zi(const Sos& sos) {
  detail::validate_sos("sosfilt_zi", sos);
  std::array<std::array<double, 2>, 4> zi{};
  double in = 1.0;  // steady input level reaching this section
  for (int i = 0; i < sos.n_sections; ++i) {
    const Biquad& s = sos.sections[static_cast<std::size_t>(i)];
    const double g = (s.b0 + s.b1 + s.b2) / (1.0 + s.a1 + s.a2);
    // Steady state of y = b0 x + z1, z1 = b1 x - a1 y + z2, z2 = b2 x - a2 y, x = 1, y = g.
    zi[static_cast<std::size_t>(i)] = {(g - s.b0) * in, (s.b2 - s.a2 * g) * in};
    in *= g;
  }
  return zi;
}

namespace detail {
/// One sample `v` through the cascade `sos`, direct form II transposed, in place: for a double
/// (SosFilter) or a lane of doubles (the batch path), the same operations in the same order.
template <class V>
inline void sos_df2t_step(const Sos& sos, std::array<std::array<V, 2>, 4>& state, V& v) noexcept {
  for (int i = 0; i < sos.n_sections; ++i) {
    const auto si = static_cast<std::size_t>(i);
    const Biquad& s = sos.sections[si];
    auto& z = state[si];
    const V y = s.b0 * v + z[0];
    z[0] = s.b1 * v - s.a1 * y + z[1];
    z[1] = s.b2 * v - s.a2 * y;
    v = y;
  }
}
}  // namespace detail

/// Streaming cascade of second-order sections for the real-time estimators.
/// State and arithmetic are double whatever Scalar is: rounding in the
/// recursion is amplified roughly by 1 / (1 - |p|)^2, which grows fast as the
/// poles approach z = 1 (2.5 Hz at 100 Hz puts |p| near 0.9, at 1 kHz near
/// 0.99), so a float recursion would lose digits the float *output* can still
/// hold. With double state the float build stays within float rounding of the
/// double one.
template <class Scalar>
class SosFilter {
  static_assert(std::is_floating_point_v<Scalar>, "SosFilter<Scalar>: Scalar must be float or double");

 public:
  /// Pass-through (no sections).
  SosFilter() = default;
  /// Starts in the zero state; call reset(x0) to start in steady state.
  /// @throws std::invalid_argument if sos.n_sections is outside 0..4.
  explicit SosFilter(const Sos& sos) : sos_(sos), zi_(sosfilt_zi(sos)) {}

  /// Steady state for a constant input x0: update(x0) then returns x0 times
  /// the DC gain from the first call. reset(0) is the zero state.
  void reset(Scalar x0) noexcept {
    const double x = static_cast<double>(x0);
    for (std::size_t i = 0; i < state_.size(); ++i) {
      state_[i][0] = zi_[i][0] * x;
      state_[i][1] = zi_[i][1] * x;
    }
  }

  /// One sample in, one out. A non-finite input returns NaN and leaves the
  /// state untouched, so one bad sample cannot poison the filter for good;
  /// the caller flags the sample (kInputNonFinite) and decides whether to reset.
  Scalar update(Scalar x) noexcept {
    if (!std::isfinite(x)) return std::numeric_limits<Scalar>::quiet_NaN();
    double v = static_cast<double>(x);
    detail::sos_df2t_step(sos_, state_, v);
    return static_cast<Scalar>(v);
  }

  [[nodiscard]] const Sos& sos() const noexcept { return sos_; }

  /// DF2T state per section, for inspection or hand-over (plain data).
  [[nodiscard]] const std::array<std::array<double, 2>, 4>& state() const noexcept { return state_; }
  void set_state(const std::array<std::array<double, 2>, 4>& s) noexcept { state_ = s; }

 private:
  Sos sos_{};
  std::array<std::array<double, 2>, 4> zi_{};
  std::array<std::array<double, 2>, 4> state_{};
};

using SosFilterf = SosFilter<float>;
using SosFilterd = SosFilter<double>;

namespace detail {

inline void sosfilt_inplace(const Sos& sos, std::vector<double>& x, double x0_steady) {
  auto z = sosfilt_zi(sos);  // also rejects a bad n_sections
  for (auto& zi : z) {
    zi[0] *= x0_steady;
    zi[1] *= x0_steady;
  }
  for (double& xn : x) {
    double v = xn;
    for (int i = 0; i < sos.n_sections; ++i) {
      const auto si = static_cast<std::size_t>(i);
      const Biquad& s = sos.sections[si];
      const double out = s.b0 * v + z[si][0];
      z[si][0] = s.b1 * v - s.a1 * out + z[si][1];
      z[si][1] = s.b2 * v - s.a2 * out;
      v = out;
    }
    xn = v;
  }
}

}  // namespace detail

/// Offline causal filtering from the zero state (scipy.signal.sosfilt).
/// Unlike SosFilter::update() this runs the plain recursion on every sample,
/// NaN included, so it matches scipy sample for sample.
inline std::vector<double> sosfilt(const Sos& sos, std::span<const double> x) {
  std::vector<double> y(x.begin(), x.end());
  detail::sosfilt_inplace(sos, y, 0.0);
  return y;
}

/// Offline causal filtering starting in steady state for a constant input
/// x0_steady (scipy: sosfilt(sos, x, zi=sosfilt_zi(sos) * x0_steady)).
inline std::vector<double> sosfilt(const Sos& sos, std::span<const double> x, double x0_steady) {
  std::vector<double> y(x.begin(), x.end());
  detail::sosfilt_inplace(sos, y, x0_steady);
  return y;
}

/// scipy's default pad length for sosfiltfilt: 3 * (2 n_sections + 1 - m),
/// m = min(#sections with b2 == 0, #sections with a2 == 0), so a first-order
/// section counts as one tap fewer.
inline int sosfiltfilt_default_padlen(const Sos& sos) {
  detail::validate_sos("sosfiltfilt_default_padlen", sos);
  int nb = 0, na = 0;
  for (int i = 0; i < sos.n_sections; ++i) {
    const Biquad& s = sos.sections[static_cast<std::size_t>(i)];
    nb += (s.b2 == 0.0) ? 1 : 0;
    na += (s.a2 == 0.0) ? 1 : 0;
  }
  return 3 * (2 * sos.n_sections + 1 - std::min(nb, na));
}

/// Zero-phase forward-backward filtering with scipy's edge handling
/// (padtype='odd', default padlen, steady-state start on each pass): the paper
/// filters the goniometer "causally and anticausally" to cancel phase, and
/// matching scipy exactly makes the reference reproducible outside C++.
///
/// Short signals: scipy refuses n <= padlen; here the pad shrinks to n - 1
/// (the longest odd extension the signal supports), and signals of fewer than
/// two samples are returned unchanged since no slope can be extended.
/// The magnitude response is |H|^2, so the -3 dB point of the single pass
/// becomes -6 dB. As in scipy, one NaN spreads over the whole output (the
/// backward pass carries it to the start); eval.hpp filters finite runs apart.
inline std::vector<double> sosfiltfilt(const Sos& sos, std::span<const double> x) {
  detail::validate_sos("sosfiltfilt", sos);
  const std::size_t n = x.size();
  if (n < 2 || sos.n_sections == 0) return {x.begin(), x.end()};
  const std::size_t edge = std::min<std::size_t>(static_cast<std::size_t>(sosfiltfilt_default_padlen(sos)), n - 1);

  // Odd extension about each end point: 2 x[0] - x[edge..1], x, 2 x[n-1] - x[n-2..n-1-edge].
  std::vector<double> ext;
  ext.reserve(n + 2 * edge);
  for (std::size_t k = edge; k >= 1; --k) ext.push_back(2.0 * x[0] - x[k]);
  ext.insert(ext.end(), x.begin(), x.end());
  for (std::size_t k = 1; k <= edge; ++k) ext.push_back(2.0 * x[n - 1] - x[n - 1 - k]);

  detail::sosfilt_inplace(sos, ext, ext.front());
  std::reverse(ext.begin(), ext.end());
  detail::sosfilt_inplace(sos, ext, ext.front());
  std::reverse(ext.begin(), ext.end());
  return {ext.begin() + static_cast<std::ptrdiff_t>(edge), ext.begin() + static_cast<std::ptrdiff_t>(edge + n)};
}

}  // namespace gyrogonio
