// SPDX-License-Identifier: MIT
#pragma once
/// @file nuller.hpp
/// Gyro null (zero-rate offset) policies of Williamson & Andrews 2001: the null measured on a
/// previous day (methods A, D), at the start of the trial (eq. 3; methods B, E), and auto-nulling
/// whenever the accelerometer tilt is still (eqs. 6–7; methods C, F).
///
/// A policy is a plain class the SegmentEstimator owns and calls, no virtual calls; the contract is
/// the concept `Nuller` (concepts.hpp). Its member template `Lanes<W>` is the same policy on W trials
/// at once for the batch path (concept `LaneNuller`; detail::batch::FixedNullLanes for the two that never
/// re-estimate): a new policy is this one file.

#include "gyrogonio/detail/lanes.hpp"
#include "gyrogonio/detail/ring.hpp"
#include "gyrogonio/detail/running_moments.hpp"
#include "gyrogonio/detail/stateless.hpp"
#include "gyrogonio/params.hpp"

#include <cmath>
#include <cstddef>
#include <stdexcept>

namespace gyrogonio {

/// Methods A and D: a null measured on a previous day, passed in through
/// SegmentParams::previous_null_dps (and changeable with set_stored_null_dps()).
class PreviousDayNuller {
 public:
  PreviousDayNuller() = default;
  PreviousDayNuller(const SegmentParams& p, const SegmentCoefficients&) : stored_(p.previous_null_dps) {}
  double initial_null(double /*start_mean_dps*/) const noexcept { return stored_; }
  void push(double, double, bool, bool) noexcept {}
  void invalidate() noexcept {}
  bool check(double&) noexcept { return false; }
  void reset() noexcept {}
  double stored_null_dps() const noexcept { return stored_; }
  void set_stored_null_dps(double v) noexcept { stored_ = v; }

  /// Everything that changes: the stored null (set_stored_null_dps()).
  struct State {
    double stored_null_dps{0.0};
  };
  State get_state() const { return {stored_}; }
  void set_state(const State& s) noexcept { stored_ = s.stored_null_dps; }

#if GYROGONIO_HAS_LANES
  /// The lane form: each lane's stored null (one per trial) throughout.
  template <std::size_t W>
  using Lanes = detail::batch::FixedNullLanes<W, detail::batch::FixedNull::kStored>;
#endif

 private:
  double stored_{0.0};
};

/// Methods B and E: the mean gyro output over the initialisation window, eq. (3). Nothing changes
/// (an empty State, detail::Stateless): the null lives in the estimator.
class StartOfTrialNuller : public detail::Stateless<StartOfTrialNuller> {
 public:
  StartOfTrialNuller() = default;
  StartOfTrialNuller(const SegmentParams&, const SegmentCoefficients&) {}
  double initial_null(double start_mean_dps) const noexcept { return start_mean_dps; }
  void push(double, double, bool, bool) noexcept {}

#if GYROGONIO_HAS_LANES
  /// The lane form: the start-of-trial mean, never re-estimated.
  template <std::size_t W>
  using Lanes = detail::batch::FixedNullLanes<W, detail::batch::FixedNull::kStartOfTrial>;
#endif
};

/// Methods C and F: auto-nulling, eqs. (6)–(7) of Williamson & Andrews 2001. Starts from the
/// start-of-trial null; at each check, if the population SD (divide by N) of the accelerometer tilt
/// over the last null_window_s (ending at and including the current sample) is below
/// still_sigma_deg, the null becomes the mean gyro output over the same window.
/// A window is used only when every sample in it had finite accelerometer and gyro values and no
/// time gap lies inside it.
///
/// `Sums` (params.hpp): kTwoPass makes two passes over the window at every check (the SD of a tilt
/// near 90° over 0.1° is cancellation-prone as Σx² − (Σx)²). kRunning (AutoNuller) also keeps
/// Σ(x − a) and Σ(x − a)² about an anchor a near the window's values, updated as samples enter and
/// leave; a check whose running variance lies above (below) still_sigma_deg² by more than its
/// rounding-error bound is decided "not still" in O(1) ("still", with eq. 7's pass over the gyro
/// window), last_sd_deg() then from the running sums within 1e-9°; every other check (too close to
/// call, or its sums too old) runs the two passes, which re-anchor the sums at the window's mean.
/// The decision and the null are those of kTwoPass.
template <WindowSums Sums = WindowSums::kRunning>
class BasicAutoNuller {
 public:
  BasicAutoNuller() = default;
  BasicAutoNuller(const SegmentParams& p, const SegmentCoefficients& c)
      : sigma_deg_(p.still_sigma_deg), window_(static_cast<std::size_t>(c.null_samples)),
        acc_(window_), gyro_(window_) {}

  double initial_null(double start_mean_dps) const noexcept { return start_mean_dps; }

  void push(double acc_tilt_deg, double gyro_dps, bool acc_ok, bool gyro_ok) noexcept {
    if (!(acc_ok && gyro_ok)) {
      invalidate();
      return;
    }
    if constexpr (Sums == WindowSums::kRunning) {
      if (acc_.size() == 0) {  // a new window: anchored at its first value
        sums_.start(acc_tilt_deg);
        updates_ = 0;
      } else if (acc_.size() == window_) {
        sums_.remove(acc_.oldest());
      }
      sums_.add(acc_tilt_deg);
      ++updates_;
    }
    acc_.push(acc_tilt_deg);
    gyro_.push(gyro_dps);
  }

  void invalidate() noexcept {
    acc_.clear();
    gyro_.clear();
  }

  bool check(double& null_dps) noexcept {
    if (acc_.size() < window_) return false;
    const double n = static_cast<double>(window_);
    // The population SD's divisor, N (eq. 6), in both the running and the two-pass variance.
    const double sd_divisor = n;
    if constexpr (Sums == WindowSums::kRunning) {
      if (updates_ < kMaxUpdates) {
        const double var = sums_.variance(sd_divisor);
        const double margin = variance_error_bound();
        // NaN fails every comparison: it falls through to the two passes. Either way the SD is
        // taken from the running sums only if its error, <= margin / (2 SD), is <= 1e-9°.
        const double sd = std::sqrt(var);
        if (margin <= 2e-9 * sd) {
          if (var - sigma_deg_ * sigma_deg_ > margin) {  // certainly not still
            last_sd_deg_ = sd;
            return false;
          }
          if (sigma_deg_ * sigma_deg_ - var > margin) {  // certainly still: eq. (7)'s mean only
            last_sd_deg_ = sd;
            null_dps = gyro_mean(n);
            return true;
          }
        }
      }
    }
    double mean = 0.0;
    for (std::size_t i = 0; i < window_; ++i) mean += acc_.back(i);
    mean /= n;
    double ss = 0.0;
    [[maybe_unused]] double s1 = 0.0, y2max = 0.0;
    for (std::size_t i = 0; i < window_; ++i) {
      const double d = acc_.back(i) - mean;
      ss += d * d;
      if constexpr (Sums == WindowSums::kRunning) {
        s1 += d;
        y2max = d * d > y2max ? d * d : y2max;
      }
    }
    if constexpr (Sums == WindowSums::kRunning) {  // re-anchored at the mean: exact sums again
      sums_ = {mean, s1, ss, y2max};
      updates_ = 0;
    }
    last_sd_deg_ = std::sqrt(ss / sd_divisor);
    if (!(last_sd_deg_ < sigma_deg_)) return false;
    null_dps = gyro_mean(n);
    return true;
  }

  void reset() noexcept {
    invalidate();
    last_sd_deg_ = 0.0;
  }

  /// The accelerometer-tilt SD found at the last check with a full window, in degrees.
  double last_sd_deg() const noexcept { return last_sd_deg_; }

  /// Everything that changes: the two windows (null_window_s long) and the last SD. (The running
  /// sums are not part of it: they are rebuilt by the two passes at the first check after set_state.)
  struct State {
    detail::Ring<double> acc_tilt_deg{1}, gyro_dps{1};
    double last_sd_deg{0.0};
  };
  /// Copies the windows (allocates: not for the sample loop).
  State get_state() const { return {acc_, gyro_, last_sd_deg_}; }
  /// Throws std::invalid_argument when the state's windows are not this policy's length (a state
  /// made with another null_window_s or rate); otherwise copies without allocating.
  void set_state(const State& s) {
    if (s.acc_tilt_deg.capacity() != acc_.capacity() || s.gyro_dps.capacity() != gyro_.capacity()) {
      throw std::invalid_argument("AutoNuller state: window length differs (null_window_s or the rate)");
    }
    acc_ = s.acc_tilt_deg;
    gyro_ = s.gyro_dps;
    last_sd_deg_ = s.last_sd_deg;
    updates_ = kMaxUpdates;  // the running sums are unknown: the next check runs the two passes
  }

#if GYROGONIO_HAS_LANES
  /// The lane form of check(): the same two-pass SD and mean, summed newest to oldest as above, so
  /// every lane's decision and null equal the scalar ones bit for bit (lanes carry clean samples only).
  template <std::size_t W>
  struct Lanes : detail::batch::LaneForm<W> {
    using typename detail::batch::LaneForm<W>::LaneD, typename detail::batch::LaneForm<W>::LaneI;
    Lanes(const SegmentParams& p, const SegmentCoefficients& c)
        : sigma_deg_(p.still_sigma_deg), window_(static_cast<std::size_t>(c.null_samples)), acc_(window_),
          gyro_(window_) {}
    static void initial_null(const LaneD& start_mean_dps, const LaneD& /*stored_dps*/, LaneD& null_dps) noexcept {
      null_dps = start_mean_dps;
    }
    [[gnu::always_inline]] void push(const LaneD& acc_tilt_deg, const LaneD& gyro_dps) noexcept {
      acc_.push(acc_tilt_deg);
      gyro_.push(gyro_dps);
    }
    /// Eqs. (6)–(7) in every lane: where still, the null becomes the window's mean gyro and
    /// kNullUpdated is set.
    void check(LaneD& null_dps, LaneI& flags) noexcept {
      if (acc_.size() < window_) return;
      const double n = static_cast<double>(window_);
      LaneD mean = LaneD{};
      acc_.for_newest(window_, [&](const LaneD& v) { mean += v; });
      mean /= n;
      LaneD ss = LaneD{};
      acc_.for_newest(window_, [&](const LaneD& v) {
        const LaneD d = v - mean;
        ss += d * d;
      });
      LaneD sd = ss / n;
      for (std::size_t l = 0; l < W; ++l) sd[l] = std::sqrt(sd[l]);
      const LaneI still = sd < sigma_deg_;
      if (!detail::batch::any(still)) return;
      LaneD g = LaneD{};
      gyro_.for_newest(window_, [&](const LaneD& v) { g += v; });
      null_dps = still ? g / n : null_dps;
      detail::batch::set_flag_where(flags, still, kNullUpdated);
    }
    void reset() noexcept {
      acc_.clear();
      gyro_.clear();
    }

   private:
    double sigma_deg_;
    std::size_t window_;
    detail::batch::LaneRing<W> acc_, gyro_;
  };
#endif

 private:
  /// Updates of the running sums after which a check re-sums them (bounds their drift and the
  /// anchor's distance; 200 samples is 2 s at 100 Hz, a pass over 45 samples per 200 costs little).
  static constexpr long kMaxUpdates = 200;

  /// Eq. (7): the window's mean gyro output, summed newest to oldest.
  double gyro_mean(double n) const noexcept {
    double g = 0.0;
    for (std::size_t i = 0; i < window_; ++i) g += gyro_.back(i);
    return g / n;
  }

  /// detail::running_variance_error_bound (running_moments.hpp) for this window's sums.
  double variance_error_bound() const noexcept {
    return sums_.error_bound(static_cast<double>(window_), static_cast<double>(updates_));
  }

  double sigma_deg_{0.1};
  std::size_t window_{45};
  detail::Ring<double> acc_{45};
  detail::Ring<double> gyro_{45};
  double last_sd_deg_{0.0};
  // kRunning only: the sums over the window about their anchor and the largest square entered since
  // they were exact (detail::RunningMoments), and how many updates ago that was.
  detail::RunningMoments sums_;
  long updates_{kMaxUpdates};
};

/// Methods C and F's nuller: running sums screening the two-pass checks (WindowSums::kRunning).
using AutoNuller = BasicAutoNuller<>;

}  // namespace gyrogonio
