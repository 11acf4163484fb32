// SPDX-License-Identifier: MIT
#pragma once
// Reliability test support: a seeded generator of its own (results do not depend on the standard
// library's distributions), the estimators under test (methods A–F and acc through
// AnyKneeEstimator, plus the robust method when its header exists) and the output invariants.
#include <gyrogonio/knee.hpp>
#include <gyrogonio/methods.hpp>
#include <gyrogonio/sample.hpp>
#if __has_include(<gyrogonio/robust.hpp>)
#include <gyrogonio/robust.hpp>
#define GYROGONIO_REL_HAVE_ROBUST 1
#endif

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

namespace gyrogonio::rel {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDeg = kPi / 180.0;

/// splitmix64: tiny, seedable, the same numbers everywhere.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) noexcept : s_(seed) {}
  std::uint64_t next() noexcept {
    std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  ///< [0, 1)
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }
  int below(int n) noexcept { return static_cast<int>(uniform() * n); }
  /// Zero mean, unit variance, bounded: the sum of four uniforms (Irwin–Hall), cheap enough for
  /// the 8.64 M-sample runs.
  double noise() noexcept {
    return (uniform() + uniform() + uniform() + uniform() - 2.0) * 1.7320508075688772;
  }

 private:
  std::uint64_t s_;
};

/// The readings of a segment rotating about its cluster: gravity only (docs/conventions.md).
template <class S>
ClusterSample<S> reading(double tilt_deg, double rate_dps) noexcept {
  return {static_cast<S>(std::cos(tilt_deg * kDeg)), static_cast<S>(-std::sin(tilt_deg * kDeg)),
          static_cast<S>(rate_dps)};
}

/// One estimator under test behind a uniform call (std::function: these are tests, not the hot path).
template <class S>
struct Under {
  std::string name;
  std::function<KneeOutput<S>(double, const ClusterSample<S>&, const ClusterSample<S>&)> update;
  bool flags_saturation{true};  ///< the method reports kGyroSaturated / kAccelSaturated
};

template <class E, class S>
Under<S> wrap(std::string name, std::shared_ptr<E> e, bool sat = true) {
  return {std::move(name),
          [e](double t, const ClusterSample<S>& a, const ClusterSample<S>& b) { return e->update(t, a, b); }, sat};
}

/// Whether `names` (comma list) contains `n`, or `names` is empty (all).
inline bool wanted(const std::string& names, const std::string& n) {
  if (names.empty()) return true;
  return ("," + names + ",").find("," + n + ",") != std::string::npos;
}

inline bool have_robust() {
#ifdef GYROGONIO_REL_HAVE_ROBUST
  return true;
#else
  return false;
#endif
}

/// Every method (A–F, acc, robust if present), or those named in `names` ("C,F,robust").
template <class S>
std::vector<Under<S>> methods_under_test(const KneeParams& p, double rate_hz, const std::string& names = "") {
  std::vector<Under<S>> v;
  bool robust_in_variant = false;
  for (Method m : kAllMethods) {
    const std::string n(method_name(m));
    if (n == "robust") robust_in_variant = true;
    if (!wanted(names, n)) continue;
    // The accelerometer-only comparison has no full-scale parameters (AccelOnlyParams).
    v.push_back(wrap<AnyKneeEstimator<S>, S>(n, std::make_shared<AnyKneeEstimator<S>>(m, p, rate_hz), n != "acc"));
  }
#ifdef GYROGONIO_REL_HAVE_ROBUST
  if (!robust_in_variant && wanted(names, "robust"))
    v.push_back(wrap<RobustKneeEstimator<S>, S>("robust", std::make_shared<RobustKneeEstimator<S>>(p, rate_hz)));
#else
  (void)robust_in_variant;
#endif
  return v;
}

/// Every number a knee output carries is finite (t_s echoes the input time, checked apart).
template <class S>
bool all_finite(const KneeOutput<S>& o) noexcept {
  auto f = [](S x) { return std::isfinite(static_cast<double>(x)); };
  return f(o.knee_deg) && f(o.knee_vel_dps) && f(o.thigh.tilt_deg) && f(o.thigh.rate_dps) &&
         f(o.thigh.null_dps) && f(o.thigh.reset_deg) && f(o.shank.tilt_deg) && f(o.shank.rate_dps) &&
         f(o.shank.null_dps) && f(o.shank.reset_deg);
}

inline double wrap180(double a) noexcept {
  double w = std::fmod(a + 180.0, 360.0);
  if (w < 0) w += 360.0;
  return w - 180.0;
}

}  // namespace gyrogonio::rel
