// SPDX-License-Identifier: MIT
#pragma once
/// @file eval/stats.hpp
/// The statistics of the offline evaluation (Williamson & Andrews 2001): RMS differences against
/// the goniometer (Tables 2-4), paired t-tests between methods, the goniometer
/// reference processing of section 3.1 (zero-phase 2nd-order 2.5 Hz, then the
/// simple difference of eq. (10)), and the high-frequency residual of Table 5.
///
/// None of this runs in the real-time path, so it allocates freely.
///
/// Missing data: NaN marks a missing sample everywhere here (a goniometer
/// drop-out, an estimator that has not initialised). Statistics skip NaN
/// samples or pairs; filters run separately over each contiguous finite run,
/// because filtering through a gap would smear the NaN (or a fill value) over
/// the whole record.

#include "gyrogonio/butterworth.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace gyrogonio {

namespace detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

inline void require_same_size(std::string_view where, std::string_view na, std::size_t a, std::string_view nb,
                              std::size_t b) {
  if (a == b) return;
  std::string msg;
  msg.append(where).append(": ").append(na).append(" has ").append(std::to_string(a));
  msg.append(" samples but ").append(nb).append(" has ").append(std::to_string(b)).append("; they must match");
  throw std::invalid_argument(msg);
}

/// Calls f(begin, end) for each maximal run of finite values in x.
template <class F>
void for_each_finite_run(std::span<const double> x, F&& f) {
  std::size_t i = 0;
  while (i < x.size()) {
    while (i < x.size() && !std::isfinite(x[i])) ++i;
    const std::size_t begin = i;
    while (i < x.size() && std::isfinite(x[i])) ++i;
    if (i > begin) f(begin, i);
  }
}

/// Zero-phase filtering of each finite run on its own; non-finite samples stay NaN.
inline std::vector<double> sosfiltfilt_runs(const Sos& sos, std::span<const double> x) {
  std::vector<double> y(x.size(), kNaN);
  for_each_finite_run(x, [&](std::size_t b, std::size_t e) {
    const auto part = sosfiltfilt(sos, x.subspan(b, e - b));
    std::copy(part.begin(), part.end(), y.begin() + static_cast<std::ptrdiff_t>(b));
  });
  return y;
}

// Continued fraction for I_x(a, b), evaluated with the modified Lentz method:
// I_x(a,b) = x^a (1-x)^b / (a B(a,b)) * 1 / (1 + d1 / (1 + d2 / (1 + ...))) with
//   d_{2m+1} = -(a+m)(a+b+m) x / ((a+2m)(a+2m+1)),  d_{2m} = m(b-m) x / ((a+2m-1)(a+2m)).
// It converges fast for x < (a+1)/(a+b+2); the caller swaps to 1 - I_{1-x}(b, a) otherwise.
inline double incbeta_cf(double a, double b, double x) {
  constexpr double tiny = 1e-300;
  constexpr double eps = 1e-16;
  // The fraction's value f = 1 / (1 + d1 / (1 + d2 / ...)); Lentz builds it as a product.
  double c = 1.0;
  double d = 1.0 - (a + b) * x / (a + 1.0);  // 1 + d1
  if (std::abs(d) < tiny) d = tiny;
  d = 1.0 / d;
  double f = d;
  for (int m = 1; m <= 10000; ++m) {
    const double dm = static_cast<double>(m);
    // even term d_{2m}
    double num = dm * (b - dm) * x / ((a + 2.0 * dm - 1.0) * (a + 2.0 * dm));
    d = 1.0 + num * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1.0 + num / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    f *= d * c;
    // odd term d_{2m+1}
    num = -(a + dm) * (a + b + dm) * x / ((a + 2.0 * dm) * (a + 2.0 * dm + 1.0));
    d = 1.0 + num * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1.0 + num / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    f *= delta;
    if (std::abs(delta - 1.0) < eps) break;
  }
  return f;
}

}  // namespace detail

/// Regularized incomplete beta function I_x(a, b) for a, b > 0, 0 <= x <= 1
/// (NaN outside). Needed for Student's t distribution; written here rather
/// than pulled in so that the library stays Eigen-only.
inline double regularized_incomplete_beta(double a, double b, double x) {
  if (!(a > 0.0 && b > 0.0 && x >= 0.0 && x <= 1.0)) return detail::kNaN;
  if (x == 0.0) return 0.0;
  if (x == 1.0) return 1.0;
  const bool swap = x > (a + 1.0) / (a + b + 2.0);
  const double aa = swap ? b : a;
  const double bb = swap ? a : b;
  const double xx = swap ? 1.0 - x : x;
  const double log_front =
      aa * std::log(xx) + bb * std::log1p(-xx) - (std::lgamma(aa) + std::lgamma(bb) - std::lgamma(aa + bb));
  const double v = std::exp(log_front) / aa * detail::incbeta_cf(aa, bb, xx);
  return swap ? 1.0 - v : v;
}

/// Two-sided p-value of Student's t with df degrees of freedom:
/// P(|T| >= |t|) = I_{df / (df + t^2)}(df / 2, 1 / 2).
inline double student_t_two_sided_p(double t, double df) {
  if (std::isnan(t) || !(df > 0.0)) return detail::kNaN;
  if (std::isinf(t)) return 0.0;
  return regularized_incomplete_beta(0.5 * df, 0.5, df / (df + t * t));
}

/// Root mean square of a - b over the pairs where neither is NaN: the paper's
/// "RMS difference" between an estimate and the goniometer (Tables 2-3).
/// NaN when no pair remains. @throws std::invalid_argument if sizes differ.
inline double rms_difference(std::span<const double> a, std::span<const double> b) {
  detail::require_same_size("rms_difference", "a", a.size(), "b", b.size());
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) || std::isnan(b[i])) continue;
    const double d = a[i] - b[i];
    sum += d * d;
    ++n;
  }
  return n == 0 ? detail::kNaN : std::sqrt(sum / static_cast<double>(n));
}

struct MeanSd {
  double mean;
  double sd;  ///< sample standard deviation (n - 1), as the paper's tables report
  int n;      ///< number of non-NaN values used
};

/// Mean and sample SD of the non-NaN values (Table 4's "mean (SD)").
/// mean is NaN for n == 0, sd is NaN for n < 2.
inline MeanSd mean_sd(std::span<const double> x) {
  // Two passes: the one-pass sum of squares cancels badly for errors that are
  // small against their mean.
  double sum = 0.0;
  int n = 0;
  for (double v : x) {
    if (std::isnan(v)) continue;
    sum += v;
    ++n;
  }
  if (n == 0) return {detail::kNaN, detail::kNaN, 0};
  const double mean = sum / n;
  if (n < 2) return {mean, detail::kNaN, n};
  double ss = 0.0;
  for (double v : x) {
    if (std::isnan(v)) continue;
    ss += (v - mean) * (v - mean);
  }
  return {mean, std::sqrt(ss / (n - 1)), n};
}

struct TTest {
  double t;          ///< t statistic of mean(a - b)
  double p;          ///< two-sided p-value
  int df;            ///< n - 1 (0 when no pair is left)
  double mean_diff;  ///< mean of a - b
};

/// Paired (dependent-samples) t-test of a against b, as used to compare
/// methods trial by trial; matches scipy.stats.ttest_rel (two-sided).
/// Pairs with a NaN are dropped. Degenerate cases: fewer than two pairs gives
/// t = p = NaN; identical differences give t = +-inf, p = 0 when their mean is
/// non-zero and t = p = NaN when it is zero (as scipy does).
/// @throws std::invalid_argument if sizes differ.
inline TTest paired_ttest(std::span<const double> a, std::span<const double> b) {
  detail::require_same_size("paired_ttest", "a", a.size(), "b", b.size());
  std::vector<double> d;
  d.reserve(a.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!std::isnan(a[i]) && !std::isnan(b[i])) d.push_back(a[i] - b[i]);
  const MeanSd ms = mean_sd(d);
  TTest r{detail::kNaN, detail::kNaN, ms.n > 0 ? ms.n - 1 : 0, ms.mean};
  if (ms.n < 2) return r;
  if (ms.sd == 0.0) {
    if (ms.mean != 0.0) {
      r.t = std::copysign(std::numeric_limits<double>::infinity(), ms.mean);
      r.p = 0.0;
    }
    return r;
  }
  r.t = ms.mean / (ms.sd / std::sqrt(static_cast<double>(ms.n)));
  r.p = student_t_two_sided_p(r.t, static_cast<double>(r.df));
  return r;
}

/// Eq. (10): backward difference (theta[k] - theta[k-1]) / (t[k] - t[k-1])
/// with each sample's own dt, so irregular sampling needs no resampling.
/// The first sample has no predecessor and is NaN, as is any sample whose
/// dt is not positive or whose quotient is not finite (a NaN in the difference, or a
/// step so short that it overflows); the statistics above skip NaN, so no value is invented.
/// VelocityDiff::kCentral instead takes (a[k+1] − a[k−1]) / (t[k+1] − t[k−1]) at every inner sample
/// and the backward difference at the last: no half-sample lag (eq. (10)'s backward difference is
/// exact for a straight line but half a sample late: for a quadratic angle it is off by half the
/// second derivative times dt, where the central one is exact), for offline evaluation only (it
/// looks one sample ahead).
/// @throws std::invalid_argument if sizes differ.
enum class VelocityDiff { kBackward, kCentral };

inline std::vector<double> difference_velocity(std::span<const double> t_s, std::span<const double> angle,
                                               VelocityDiff kind = VelocityDiff::kBackward) {
  detail::require_same_size("difference_velocity", "t_s", t_s.size(), "angle", angle.size());
  std::vector<double> v(angle.size(), detail::kNaN);
  const std::size_t n = angle.size();
  for (std::size_t k = 1; k < n; ++k) {
    const bool central = kind == VelocityDiff::kCentral && k + 1 < n;
    const std::size_t a = k - 1, b = central ? k + 1 : k;
    const double dt = t_s[b] - t_s[a];
    if (!(dt > 0.0)) continue;
    const double q = (angle[b] - angle[a]) / dt;
    if (std::isfinite(q)) v[k] = q;
  }
  return v;
}

/// Holm's step-down adjustment of a family of p-values (Holm, Scand. J. Statist. 6:65–70, 1979):
/// sorted ascending, p_(i) becomes max over j <= i of min(1, (m − j + 1) p_(j)), m the number of
/// finite p-values; NaN stays NaN and does not count. Returned in the input's order.
inline std::vector<double> holm_adjust(std::span<const double> p) {
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (std::isfinite(p[i])) idx.push_back(i);
  }
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return p[a] < p[b]; });
  std::vector<double> out(p.begin(), p.end());
  const double m = static_cast<double>(idx.size());
  double running = 0.0;
  for (std::size_t j = 0; j < idx.size(); ++j) {
    running = std::max(running, std::min(1.0, (m - static_cast<double>(j)) * p[idx[j]]));
    out[idx[j]] = running;
  }
  return out;
}

struct Reference {
  std::vector<double> angle_deg;
  std::vector<double> velocity_dps;
};

/// The paper's goniometer processing (section 3.1): a Butterworth low-pass
/// (2nd order, 2.5 Hz by default) run forwards and backwards to cancel its
/// phase, then eq. (10) (or the central difference, `velocity`). The sample rate for the design is 1 / median(dt), the
/// median being indifferent to occasional jitter or gaps. Each contiguous
/// finite run of the angle is filtered on its own (sosfiltfilt edge handling
/// at both ends of the run) and NaN samples stay NaN.
/// @throws std::invalid_argument if sizes differ, if fewer than two
///         increasing time stamps give no sample rate, or (from the design) if
///         order or cutoff_hz are out of range.
inline Reference process_reference(std::span<const double> t_s, std::span<const double> angle_deg,
                                   double cutoff_hz = 2.5, int order = 2,
                                   VelocityDiff velocity = VelocityDiff::kBackward) {
  detail::require_same_size("process_reference", "t_s", t_s.size(), "angle_deg", angle_deg.size());
  std::vector<double> dt;
  dt.reserve(t_s.size());
  for (std::size_t k = 1; k < t_s.size(); ++k)
    if (t_s[k] - t_s[k - 1] > 0.0) dt.push_back(t_s[k] - t_s[k - 1]);
  if (dt.empty())
    throw std::invalid_argument("process_reference: t_s needs at least two increasing time stamps to give a sample "
                                "rate, got " + std::to_string(t_s.size()) + " samples");
  const auto mid = dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2);
  std::nth_element(dt.begin(), mid, dt.end());
  double median = *mid;
  if (dt.size() % 2 == 0) median = 0.5 * (median + *std::max_element(dt.begin(), mid));
  const Sos sos = butterworth_lowpass(order, cutoff_hz, 1.0 / median);
  Reference r;
  r.angle_deg = detail::sosfiltfilt_runs(sos, angle_deg);
  r.velocity_dps = difference_velocity(t_s, r.angle_deg, velocity);
  return r;
}

/// Causal Butterworth low-pass of each finite run of x, from steady state at the run's first sample
/// (as SosFilter::reset() starts the estimators' filters): what a real-time system would see, for
/// Table 2's filtered goniometer rows. NaN stays NaN; cutoff_hz <= 0 returns x unchanged.
/// @throws std::invalid_argument (from the design) for an order or cut-off out of range.
inline std::vector<double> causal_lowpass(std::span<const double> x, int order, double cutoff_hz, double rate_hz) {
  if (cutoff_hz <= 0.0) return {x.begin(), x.end()};
  const Sos sos = butterworth_lowpass(order, cutoff_hz, rate_hz);
  std::vector<double> y(x.size(), detail::kNaN);
  detail::for_each_finite_run(x, [&](std::size_t b, std::size_t e) {
    const auto part = sosfilt(sos, x.subspan(b, e - b), x[b]);
    std::copy(part.begin(), part.end(), y.begin() + static_cast<std::ptrdiff_t>(b));
  });
  return y;
}

/// Table 5's high-frequency residual (sections 3.5 and 4.3): the signal x is
/// first filtered causally by a 2nd-order Butterworth at cutoff_hz (0 = left
/// unfiltered, the "open bandwidth" column), as a real-time system would; the residual is that
/// signal minus its own zero-phase 2nd-order 2.5 Hz low-pass, i.e. what the
/// first filter let through above the movement band (the paper's FES pick-up
/// near 20 Hz). Returns the RMS of the residual.
///
/// The causal filter starts in steady state at each run's first sample, as
/// SosFilter::reset() does in the estimators, so no start-up transient is
/// counted as noise. NaN samples split x into runs handled separately and are
/// left out of the RMS; NaN if nothing finite remains.
/// @throws std::invalid_argument for cutoff_hz < 0 or any design parameter
///         out of range (the 2.5 Hz stage needs sample_rate_hz > 5 Hz).
inline double hf_residual_rms(std::span<const double> x, double sample_rate_hz, double cutoff_hz) {
  if (!(cutoff_hz >= 0.0))
    throw std::invalid_argument("hf_residual_rms: cutoff_hz = " + detail::format_value(cutoff_hz) +
                                " is outside the allowed range 0 (unfiltered) or 0 < cutoff_hz < sample_rate_hz/2");
  const Sos band = butterworth_lowpass(2, 2.5, sample_rate_hz);
  Sos pre{};
  const bool filtered = cutoff_hz > 0.0;
  if (filtered) pre = butterworth_lowpass(2, cutoff_hz, sample_rate_hz);
  double sum = 0.0;
  std::size_t n = 0;
  detail::for_each_finite_run(x, [&](std::size_t b, std::size_t e) {
    const auto part = x.subspan(b, e - b);
    const std::vector<double> xf =
        filtered ? sosfilt(pre, part, part.front()) : std::vector<double>(part.begin(), part.end());
    const std::vector<double> slow = sosfiltfilt(band, xf);
    for (std::size_t i = 0; i < xf.size(); ++i) {
      const double r = xf[i] - slow[i];
      sum += r * r;
    }
    n += xf.size();
  });
  return n == 0 ? detail::kNaN : std::sqrt(sum / static_cast<double>(n));
}

}  // namespace gyrogonio
