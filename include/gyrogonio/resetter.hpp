// SPDX-License-Identifier: MIT
#pragma once
/// @file resetter.hpp
/// Integrator reset policies of Williamson & Andrews 2001: none (methods A–C) and auto-resetting
/// against the low-passed accelerometer tilt (eqs. 8–9; methods D–F).
///
/// A policy is a plain class the SegmentEstimator owns and calls, no virtual calls; the contract is
/// the concept `Resetter` (concepts.hpp). Its nested class template `Lanes<W>` is the same policy on
/// W trials at once for the batch path (concept `LaneResetter`): a new policy is this one file.

#include "gyrogonio/butterworth.hpp"
#include "gyrogonio/detail/lanes.hpp"
#include "gyrogonio/detail/ring.hpp"
#include "gyrogonio/params.hpp"
#include "gyrogonio/tilt.hpp"

#include <cmath>
#include <array>
#include <cstddef>
#include <stdexcept>

namespace gyrogonio {

/// Methods A–C: the integral is never reset.
class NoResetter {
 public:
  NoResetter() = default;
  NoResetter(const SegmentParams&, const SegmentCoefficients&) {}
  void push(double, bool, double) noexcept {}
  void invalidate() noexcept {}
  bool check(double&) noexcept { return false; }
  void apply(double) noexcept {}
  void reset() noexcept {}
  struct State {};
  State get_state() const { return {}; }
  void set_state(const State&) noexcept {}

#if GYROGONIO_HAS_LANES
  /// The lane form: nothing to do.
  template <std::size_t W>
  class alignas(detail::batch::kLaneAlign) Lanes {
   public:
    using LaneD = typename detail::batch::LaneTypes<W>::LaneD;
    using LaneI = typename detail::batch::LaneTypes<W>::LaneI;
    using LaneIElem = typename detail::batch::LaneTypes<W>::LaneIElem;
    Lanes(const SegmentParams&, const SegmentCoefficients&) {}
    void push(const LaneD&, const LaneD&, bool) noexcept {}
    void check(std::size_t, LaneD&, LaneD&, LaneI&) noexcept {}
    void reset() noexcept {}
  };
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
class AutoResetter {
 public:
  AutoResetter() = default;
  AutoResetter(const SegmentParams& p, const SegmentCoefficients& c)
      : threshold_deg_(p.reset_threshold_deg), literal_(p.reset_rule == ResetRule::kLiteral),
        window_(static_cast<std::size_t>(c.reset_samples)), gd_(static_cast<std::size_t>(c.group_delay_samples)),
        filter_(c.accel_filter), gyro_tilt_(window_ + gd_), acc_lp_(window_) {}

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
    double sum = 0.0;
    for (std::size_t i = 0; i < window_; ++i) sum += wrap_deg(gyro_tilt_.back(i + gd_) - acc_lp_.back(i));
    const double mean = sum / static_cast<double>(window_);
    if (!(std::abs(mean) > threshold_deg_)) return false;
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
  }

  void reset() noexcept {
    invalidate();
    last_lp_deg_ = 0.0;
  }

  /// The low-passed accelerometer tilt of the last valid sample, in degrees.
  double filtered_accel_tilt_deg() const noexcept { return last_lp_deg_; }

  /// Everything that changes: the filter's state, the two windows and the run counters.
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
  }

#if GYROGONIO_HAS_LANES
  /// The lane form of push(), check() and apply() on clean samples: the same filter recursion and
  /// sums in the same order, so every lane's decision and correction equal the scalar ones.
  template <std::size_t W>
  class alignas(detail::batch::kLaneAlign) Lanes {
   public:
    using LaneD = typename detail::batch::LaneTypes<W>::LaneD;
    using LaneI = typename detail::batch::LaneTypes<W>::LaneI;
    using LaneIElem = typename detail::batch::LaneTypes<W>::LaneIElem;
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
      flags |= applied & static_cast<LaneIElem>(kResetApplied);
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
};

}  // namespace gyrogonio
