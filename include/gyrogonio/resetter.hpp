// SPDX-License-Identifier: MIT
#pragma once
/// @file resetter.hpp
/// Integrator reset policies of Williamson & Andrews 2001: none (methods A–C) and auto-resetting
/// against the low-passed accelerometer tilt (eqs. 8–9; methods D–F).
///
/// A policy is a plain class the SegmentEstimator owns and calls, no virtual calls; the contract is
/// the concept `Resetter` (concepts.hpp). Its member template `Lanes<W>` is the same policy on W trials
/// at once for the batch path (concept `LaneResetter`; detail::batch::NoResetLanes for NoResetter): a new
/// policy is this one file.

#include "gyrogonio/butterworth.hpp"
#include "gyrogonio/detail/lanes.hpp"
#include "gyrogonio/detail/ring.hpp"
#include "gyrogonio/detail/stateless.hpp"
#include "gyrogonio/params.hpp"
#include "gyrogonio/tilt.hpp"

#include <cmath>
#include <array>
#include <cstddef>
#include <stdexcept>
#include <vector>

namespace gyrogonio {

/// Methods A–C: the integral is never reset (nothing changes: an empty State, detail::Stateless).
class NoResetter : public detail::Stateless<NoResetter> {
 public:
  NoResetter() = default;
  NoResetter(const SegmentParams&, const SegmentCoefficients&) {}
  void push(double, bool, double) noexcept {}
  void apply(double) noexcept {}

#if GYROGONIO_HAS_LANES
  /// The lane form: nothing to do.
  template <std::size_t W>
  using Lanes = detail::batch::NoResetLanes<W>;
#endif
};

/// Methods D–F: auto-resetting, eqs. (8)–(9) of Williamson & Andrews 2001.
///
/// The accelerometer tilt (unwrapped) is low-passed by a Butterworth of accel_filter_order at
/// accel_filter_hz whose state starts in steady state at the first accelerometer tilt. At each check,
/// the mean over the last reset_window_s of (gyro tilt gd samples earlier − low-passed accelerometer
/// tilt), each difference wrapped to ±180°, is compared with λ = reset_threshold_deg; above it the
/// mean is the correction. gd is the filter's low-frequency group delay (16 samples at 100 Hz).
///
/// ResetRule::kCumulative also subtracts the correction from the stored gyro-tilt history, so the
/// next checks see corrected values; kLiteral does not, and is unstable (see ResetRule).
/// After a non-finite accelerometer sample or a gap, the filter restarts in steady state at the next
/// valid tilt and no check is made until the window again holds only valid samples.
///
/// `Sums` (params.hpp): kTwoPass (AutoResetter) sums the window at every check. kRunning also keeps
/// each sample's difference as it enters and their running sum; a check whose running mean lies
/// below λ by more than its rounding-error bound, with every difference in the window inside
/// ±179° (so wrap_deg leaves it as it is), makes no reset in O(1). Every other check runs the pass,
/// which also re-sums the running sum exactly; so does a reset's change of the history. The
/// decision and the correction are those of kTwoPass. kRunning is not the default: its per-sample
/// update costs more than the pass it saves (bench/compare_trees.sh: method D 1 837 instructions per
/// knee sample with kTwoPass, 1 959 with kRunning; docs/speed.md).
template <WindowSums Sums = WindowSums::kTwoPass>
class BasicAutoResetter {
 public:
  BasicAutoResetter() = default;
  BasicAutoResetter(const SegmentParams& p, const SegmentCoefficients& c)
      : threshold_deg_(p.reset_threshold_deg), literal_(p.reset_rule == ResetRule::kLiteral),
        window_(static_cast<std::size_t>(c.reset_samples)), gd_(static_cast<std::size_t>(c.group_delay_samples)),
        filter_(c.accel_filter), gyro_tilt_(window_ + gd_), acc_lp_(window_),
        diff_(Sums == WindowSums::kRunning ? window_ : 1, 0.0) {}

  void push(double acc_tilt_deg, bool acc_ok, double gyro_tilt_deg) noexcept {
    gyro_tilt_.push(gyro_tilt_deg);
    if (!acc_ok) {
      restart_ = true;
      acc_lp_.clear();
      valid_run_ = 0;
      return;
    }
    if (restart_) {
      filter_.reset(acc_tilt_deg);
      restart_ = false;
    }
    last_lp_deg_ = filter_.update(acc_tilt_deg);
    acc_lp_.push(last_lp_deg_);
    ++valid_run_;
    if constexpr (Sums == WindowSums::kRunning) {
      // This sample's difference, as the check's pass will form it (unless a reset changes the history).
      const double d = gyro_tilt_.size() > gd_ ? gyro_tilt_.back(gd_) - last_lp_deg_ : 0.0;
      sum_ += d - diff_[pos_];
      diff_[pos_] = d;
      pos_ = pos_ + 1 == window_ ? 0 : pos_ + 1;
      const double ad = std::abs(d);
      if (!(ad < kMaxDiffDeg)) {
        updates_ = kMaxUpdates;  // wraps or is huge: the sum is re-made by the next check's pass
      } else {
        max_diff_ = ad > max_diff_ ? ad : max_diff_;
        ++updates_;
      }
    }
  }

  void invalidate() noexcept {
    restart_ = true;
    acc_lp_.clear();
    gyro_tilt_.clear();
    valid_run_ = 0;
  }

  bool check(double& correction_deg) noexcept {
    // The delayed gyro-tilt window must lie inside the valid accelerometer run as well.
    if (valid_run_ < window_ + gd_ || gyro_tilt_.size() < window_ + gd_) return false;
    const double n = static_cast<double>(window_);
    if constexpr (Sums == WindowSums::kRunning) {
      // The window's differences are the last window_ entered (valid_run_ >= window_), all within
      // ±kMaxDiffDeg since the sum was exact.
      if (updates_ < kMaxUpdates && std::abs(sum_) / n < threshold_deg_ - sum_error_bound()) return false;
    }
    double sum = 0.0;
    for (std::size_t i = 0; i < window_; ++i) sum += wrap_deg(gyro_tilt_.back(i + gd_) - acc_lp_.back(i));
    const double mean = sum / n;
    if (!(std::abs(mean) > threshold_deg_)) {
      // Re-made only when the screen could not be used; a reset re-makes it in apply().
      if constexpr (Sums == WindowSums::kRunning) {
        if (updates_ >= kMaxUpdates) resum();
      }
      return false;
    }
    correction_deg = mean;
    return true;
  }

  void apply(double correction_deg) noexcept {
    if (literal_) {
      // Eq. (9) literally: only the current value (already corrected by the estimator's own state);
      // the stored history keeps the pre-reset value of this sample too.
      return;
    }
    for (std::size_t i = 0; i < gyro_tilt_.size(); ++i) gyro_tilt_.back(i) -= correction_deg;
    if constexpr (Sums == WindowSums::kRunning) resum();  // the window's differences changed
  }

  void reset() noexcept {
    invalidate();
    last_lp_deg_ = 0.0;
  }

  /// The low-passed accelerometer tilt of the last valid sample, in degrees.
  double filtered_accel_tilt_deg() const noexcept { return last_lp_deg_; }

  /// Everything that changes: the filter's state, the two windows and the run counters. (The running
  /// sum is not part of it: the first check after set_state re-makes it.)
  struct State {
    std::array<std::array<double, 2>, 4> filter{};
    detail::Ring<double> gyro_tilt_deg{1}, acc_lp_deg{1};
    std::size_t valid_run{0};
    bool restart{true};
    double last_lp_deg{0.0};
  };
  /// Copies the windows (allocates: not for the sample loop).
  State get_state() const { return {filter_.state(), gyro_tilt_, acc_lp_, valid_run_, restart_, last_lp_deg_}; }
  /// Throws std::invalid_argument when the windows are not this policy's length (another
  /// reset_window_s, filter or rate); otherwise copies without allocating.
  void set_state(const State& s) {
    if (s.gyro_tilt_deg.capacity() != gyro_tilt_.capacity() || s.acc_lp_deg.capacity() != acc_lp_.capacity()) {
      throw std::invalid_argument("AutoResetter state: window length differs (reset_window_s, the filter or the rate)");
    }
    filter_.set_state(s.filter);
    gyro_tilt_ = s.gyro_tilt_deg;
    acc_lp_ = s.acc_lp_deg;
    valid_run_ = s.valid_run;
    restart_ = s.restart;
    last_lp_deg_ = s.last_lp_deg;
    updates_ = kMaxUpdates;  // the running sum is unknown: the next check runs the pass
  }

#if GYROGONIO_HAS_LANES
  /// The lane form of push(), check() and apply() on clean samples: the same filter recursion and
  /// sums in the same order, so every lane's decision and correction equal the scalar ones.
  template <std::size_t W>
  struct Lanes : detail::batch::LaneForm<W> {
    using typename detail::batch::LaneForm<W>::LaneD, typename detail::batch::LaneForm<W>::LaneI;
    Lanes(const SegmentParams& p, const SegmentCoefficients& c)
        : threshold_deg_(p.reset_threshold_deg), literal_(p.reset_rule == ResetRule::kLiteral),
          window_(static_cast<std::size_t>(c.reset_samples)), gd_(static_cast<std::size_t>(c.group_delay_samples)),
          filter_(c.accel_filter), gyro_tilt_(window_ + gd_), acc_lp_(window_) {}

    /// Every sample; `first` = the trial's first sample (the filter starts in steady state there).
    [[gnu::always_inline]] void push(const LaneD& acc_tilt_deg, const LaneD& gyro_tilt_deg, bool first) noexcept {
      gyro_tilt_.push(gyro_tilt_deg);
      if (first) filter_.reset(acc_tilt_deg);
      LaneD lp = acc_tilt_deg;
      filter_.update(lp);
      acc_lp_.push(lp);
    }

    /// Eqs. (8)–(9) in every lane after `samples` samples of the trial: where the mean difference
    /// exceeds λ, the tilt is corrected, `correction_deg` set and kResetApplied flagged.
    void check(std::size_t samples, LaneD& tilt_deg, LaneD& correction_deg, LaneI& flags) noexcept {
      if (acc_lp_.size() < window_ || samples < window_ + gd_) return;
      // wrap_deg leaves in-range differences unchanged: sum them straight, and only if some lane
      // had one out of range sum again with the scalar wrap (identical values either way).
      LaneD sum = LaneD{};
      LaneI out = LaneI{};
      for (std::size_t i = 0; i < window_; ++i) {
        const LaneD d = gyro_tilt_.back(i + gd_) - acc_lp_.back(i);
        out |= (d < -180.0) | (d >= 180.0);
        sum += d;
      }
      if (__builtin_expect(detail::batch::any(out), 0)) {
        sum = LaneD{};
        for (std::size_t i = 0; i < window_; ++i) {
          LaneD d = gyro_tilt_.back(i + gd_) - acc_lp_.back(i);
          detail::batch::wrap_slow(d);
          sum += d;
        }
      }
      const LaneD mean = sum / static_cast<double>(window_);
      const LaneD amean = mean < 0.0 ? -mean : mean;
      const LaneI applied = amean > threshold_deg_;
      if (!detail::batch::any(applied)) return;
      correction_deg = applied ? mean : LaneD{};
      tilt_deg = applied ? tilt_deg - correction_deg : tilt_deg;
      detail::batch::set_flag_where(flags, applied, kResetApplied);
      if (literal_) return;
      // x − 0 is x exactly, so the lanes without a reset keep their history bit for bit.
      for (LaneD& v : gyro_tilt_.data()) v -= correction_deg;
    }

    void reset() noexcept {
      gyro_tilt_.clear();
      acc_lp_.clear();
    }

   private:
    double threshold_deg_;
    bool literal_;
    std::size_t window_, gd_;
    detail::batch::LaneSos<W> filter_;
    detail::batch::LaneRing<W> gyro_tilt_, acc_lp_;
  };
#endif

 private:
  /// kRunning: differences at or beyond this (or not finite) send the next check to the pass (wrap_deg
  /// changes only those beyond ±180°); so does a sum updated this many times since it was exact.
  static constexpr double kMaxDiffDeg = 179.0;
  static constexpr long kMaxUpdates = 1000;

  /// A bound on |running sum − the pass's sum| / N. With u = 2^-53, k updates since the sum was exact,
  /// N = window and D the largest |difference| entered since (<= kMaxDiffDeg): each update rounds
  /// twice within (N + 1)·D, and both the pass and the re-sum round N times within N·D. Doubled.
  double sum_error_bound() const noexcept {
    constexpr double u = 0x1p-53;
    const double n = static_cast<double>(window_), k = static_cast<double>(updates_);
    return 2.0 * (2.0 * k * (n + 1.0) + 2.0 * n * n) * u * max_diff_ / n;
  }

  /// kRunning: the window's differences and their sum from the history as it is now (after the pass
  /// or a reset), in the slots the next pushes overwrite oldest first.
  void resum() noexcept {
    updates_ = 0;
    max_diff_ = 0.0;
    sum_ = 0.0;
    std::size_t slot = pos_;
    for (std::size_t i = 0; i < window_; ++i) {
      slot = slot == 0 ? window_ - 1 : slot - 1;  // newest first
      const double d = gyro_tilt_.back(i + gd_) - acc_lp_.back(i);
      diff_[slot] = d;
      sum_ += d;
      const double ad = std::abs(d);
      if (!(ad < kMaxDiffDeg)) updates_ = kMaxUpdates;
      max_diff_ = ad > max_diff_ ? ad : max_diff_;
    }
  }

  double threshold_deg_{1.0};
  bool literal_{false};
  std::size_t window_{30};
  std::size_t gd_{16};
  SosFilter<double> filter_{};
  detail::Ring<double> gyro_tilt_{46};
  detail::Ring<double> acc_lp_{30};
  std::size_t valid_run_{0};
  bool restart_{true};
  double last_lp_deg_{0.0};
  // kRunning only: each entered difference (a ring over the window), their sum, the largest
  // |difference| and the updates since the sum was exact.
  std::vector<double> diff_ = std::vector<double>(1, 0.0);
  std::size_t pos_{0};
  double sum_{0.0}, max_diff_{0.0};
  long updates_{kMaxUpdates};
};

/// Methods D–F's resetter: the pass over the window at every check (WindowSums::kTwoPass).
using AutoResetter = BasicAutoResetter<>;

}  // namespace gyrogonio
