// SPDX-License-Identifier: MIT
#pragma once
/// @file detail/robust_rest.hpp
/// Sliding-window statistics for the robust method's rest detector: gyro mean and SD, the
/// specific-force SD and the least-squares slope of the accelerometer tilt over the last
/// rest_window_s. Storage is allocated once; statistics are computed in two passes at each check
/// (every rest_check_period_s). Running sums of the gyro and the two accelerometer axes screen a
/// check first (certainly_moving()): a window whose running variance is above the rest threshold by
/// more than its rounding-error bound is one the two passes would also call moving, so the check
/// skips them (issue 18: during motion most checks end there).

#include "gyrogonio/detail/ring.hpp"
#include "gyrogonio/detail/running_moments.hpp"
#include "gyrogonio/sample.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>

namespace gyrogonio::detail {

struct RestStats {
  double gyro_mean_dps{0.0};
  double gyro_sd_dps{0.0};
  double accel_sd_g{0.0};            ///< sqrt(var ax + var ay)
  double accel_tilt_slope_dps{0.0};  ///< least-squares slope of the accelerometer tilt over the window
};

class RestWindow {
 public:
  RestWindow() = default;
  explicit RestWindow(std::size_t n) : n_(n < 3 ? 3 : n), t_(n_), gz_(n_), ax_(n_), ay_(n_), tilt_(n_) {}

  void push(double t_s, double gz, double ax, double ay, double acc_tilt_deg) noexcept {
    if (t_.size() == 0) {  // a new window: the sums anchored at its first values
      mg_.start(gz);
      mx_.start(ax);
      my_.start(ay);
      updates_ = 0;
    } else if (t_.size() == n_) {
      mg_.remove(gz_.oldest());
      mx_.remove(ax_.oldest());
      my_.remove(ay_.oldest());
    }
    mg_.add(gz);
    mx_.add(ax);
    my_.add(ay);
    ++updates_;
    t_.push(t_s);
    gz_.push(gz);
    ax_.push(ax);
    ay_.push(ay);
    tilt_.push(acc_tilt_deg);
  }
  void clear() noexcept {
    t_.clear();
    gz_.clear();
    ax_.clear();
    ay_.clear();
    tilt_.clear();
  }
  bool full() const noexcept { return t_.size() >= n_; }

  /// True when stats() would certainly give gyro_sd_dps >= gyro_threshold or accel_sd_g >=
  /// accel_threshold (the rest test fails): decided in O(1) from the running sums, with a margin of
  /// four times their rounding-error bound. False means "cannot tell": run stats(). Precondition:
  /// full(). NaN in the sums or thresholds gives false.
  bool certainly_moving(double gyro_threshold, double accel_threshold) const noexcept {
    if (updates_ >= kMaxUpdates) return false;  // the sums are old (or unknown after set_state)
    const double n = static_cast<double>(n_), k = static_cast<double>(updates_);
    if (mg_.variance(n) - gyro_threshold * gyro_threshold > 4.0 * mg_.error_bound(n, k)) return true;
    return mx_.variance(n) + my_.variance(n) - accel_threshold * accel_threshold >
           4.0 * (mx_.error_bound(n, k) + my_.error_bound(n, k));
  }

  /// The five windows, as plain data.
  struct State {
    Ring<double> t_s{3}, gz_dps{3}, ax_g{3}, ay_g{3}, tilt_deg{3};
  };
  State get_state() const { return {t_, gz_, ax_, ay_, tilt_}; }
  /// Throws std::invalid_argument when the windows' length is not this one's.
  void set_state(const State& s) {
    for (const Ring<double>* r : {&s.t_s, &s.gz_dps, &s.ax_g, &s.ay_g, &s.tilt_deg}) {
      if (r->capacity() != n_) throw std::invalid_argument("rest window state: length differs (rest_window_s or the rate)");
    }
    t_ = s.t_s;
    gz_ = s.gz_dps;
    ax_ = s.ax_g;
    ay_ = s.ay_g;
    tilt_ = s.tilt_deg;
    updates_ = kMaxUpdates;  // the running sums are not part of the state: the next stats() rebuilds them
  }
  std::size_t capacity() const noexcept { return n_; }

  /// Precondition: full(). Two passes over the window, newest sample first; the five windows are
  /// pushed together, so they are walked in step by storage position (the same order and the same
  /// operations as indexing each by back(i), without the per-element index arithmetic). Also re-sums
  /// the screen's running sums about the means.
  RestStats stats() const noexcept {
    const std::size_t h = t_.head();
    if (gz_.head() == h && ax_.head() == h && ay_.head() == h && tilt_.head() == h) {
      const double *t = t_.data(), *gz = gz_.data(), *ax = ax_.data(), *ay = ay_.data(), *tl = tilt_.data();
      // newest first: positions h, h-1, ..., 0, then n-1, ..., h+1
      return two_passes(
          [&](auto&& f) {
            for (std::size_t k = h + 1; k-- > 0;) f(k);
            for (std::size_t k = n_; k-- > h + 1;) f(k);
          },
          [&](std::size_t k) { return Row{t[k], gz[k], ax[k], ay[k], tl[k]}; });
    }
    // Windows whose storage is not in step (a hand-made State): by index, the same order.
    return two_passes([&](auto&& f) { for (std::size_t i = 0; i < n_; ++i) f(i); },
                      [&](std::size_t i) { return Row{t_.back(i), gz_.back(i), ax_.back(i), ay_.back(i), tilt_.back(i)}; });
  }

 private:
  struct Row {
    double t, gz, ax, ay, tilt;
  };

  /// `walk(f)` calls f(k) for each sample, newest first; `at(k)` is that sample.
  template <class Walk, class At>
  RestStats two_passes(Walk walk, At at) const noexcept {
    const double n = static_cast<double>(n_);
    double t0 = 0;
    bool first = true;
    double mt = 0, mg = 0, mx = 0, my = 0, mtl = 0;
    walk([&](std::size_t k) {
      const Row r = at(k);
      if (first) {
        t0 = r.t;
        first = false;
      }
      mt += r.t - t0;
      mg += r.gz;
      mx += r.ax;
      my += r.ay;
      mtl += r.tilt;
    });
    mt /= n;
    mg /= n;
    mx /= n;
    my /= n;
    mtl /= n;
    double sg = 0, sa = 0, stt = 0, sty = 0;
    // ... and the screen's sums about these means, as RunningMoments::add would sum them.
    RunningMoments g{mg}, x{mx}, y{my};
    walk([&](std::size_t k) {
      const Row r = at(k);
      const double dg = r.gz - mg, dx = r.ax - mx, dy = r.ay - my;
      const double dt = r.t - t0 - mt, dl = r.tilt - mtl;
      sg += dg * dg;
      sa += dx * dx + dy * dy;
      stt += dt * dt;
      sty += dt * dl;
      g.add_deviation(dg);
      x.add_deviation(dx);
      y.add_deviation(dy);
    });
    mg_ = g;
    mx_ = x;
    my_ = y;
    updates_ = 0;
    return finish(n, mg, sg, sa, stt, sty);
  }

  static RestStats finish(double n, double mg, double sg, double sa, double stt, double sty) noexcept {
    RestStats s;
    s.gyro_mean_dps = mg;
    s.gyro_sd_dps = std::sqrt(sg / n);
    s.accel_sd_g = std::sqrt(sa / n);
    s.accel_tilt_slope_dps = stt > 0.0 ? sty / stt : 0.0;
    return s;
  }

  /// Updates of the running sums after which the screen stops trusting them until stats() re-sums
  /// (bounds their drift; 200 samples is 2 s at 100 Hz, one check in 20 at the default period).
  static constexpr long kMaxUpdates = 200;

  std::size_t n_{3};
  Ring<double> t_{3}, gz_{3}, ax_{3}, ay_{3}, tilt_{3};
  // The screen's sums (a cache of the windows, rebuilt by stats(): mutable so that stats() stays const).
  mutable RunningMoments mg_, mx_, my_;
  mutable long updates_{kMaxUpdates};
};

}  // namespace gyrogonio::detail

namespace gyrogonio::detail {

/// Bridges a clipped gyro: while |gz| sits at full scale the true rate is above it. The excess over
/// full scale is modelled as the cubic τ(T − τ)(a + bτ) that leaves full scale with the slope seen
/// just before clipping and returns with the slope seen just after, so its area is
/// (α_in + α_out)·T²/12. While clipped, the rate is extrapolated with the previous clip's duration;
/// once kSlopeSamples clean samples follow the clip, the tilt is corrected by the area not yet
/// integrated. The excess is never negative: the estimate never falls below full scale.
/// Bounds (never reached by a body segment, they keep corrupt input finite): a slope is at most
/// kMaxSlopeDps2 and the estimated rate at most kMaxPlausibleRateDps.
class ClipBridge {
 public:
  static constexpr int kSlopeSamples = 4;
  static constexpr double kMaxSlopeDps2 = 1e6;  ///< 10 000 °/s in 10 ms; human segments stay below 1e5

  /// A clean (unclipped, finite) gyro sample.
  void clean(double t_s, double gz) noexcept {
    if (state_ == kIn) {
      state_ = kAfter;
      T_ = t_s - t0_;
      after_ = 0;
      n_hist_ = 0;
    }
    push(t_s, gz);
    if (state_ == kAfter && ++after_ >= kSlopeSamples) finish(true);
  }

  /// A clipped sample at full scale `full_dps` (> 0) with sign `sign`; returns the estimated |rate|.
  double clipped(double t_s, double full_dps, double sign) noexcept {
    if (state_ == kAfter) finish(n_hist_ >= 2);  // clipped again before the exit slope was measured
    if (state_ == kIn && sign != sign_) {
      T_ = t_s - t0_;
      finish(false);
    }
    if (state_ != kIn) start(t_s, sign);
    const double tau = t_s - t0_;
    const double T = std::max(last_T_, tau + 1e-9);
    return std::min(full_dps + std::max(0.0, slope_in_ * tau * (1.0 - tau / T)), kMaxPlausibleRateDps);
  }

  /// The part of this sample's integrated rate above full scale, degrees.
  void integrated(double excess_deg) noexcept {
    if (state_ == kIn) integrated_ += excess_deg;
  }

  /// Tilt correction (degrees, signed) owed by clips measured so far; resets it.
  double take_correction() noexcept {
    const double c = pending_;
    pending_ = 0.0;
    return c;
  }

  bool active() const noexcept { return state_ == kIn; }
  void reset() noexcept { *this = ClipBridge{}; }

  struct TG {
    double t, g;
  };
  /// Everything, as plain data. `phase`: 0 idle, 1 in a clip, 2 measuring the exit slope.
  struct State {
    TG hist[kSlopeSamples]{};
    int n_hist{0};
    int phase{0};
    double sign{1.0};
    double t0_s{0.0}, T_s{0.0}, last_T_s{0.0};
    double slope_in{0.0};
    double integrated{0.0};
    double pending{0.0};
    int after{0};
  };
  State get_state() const noexcept {
    State s;
    for (int i = 0; i < kSlopeSamples; ++i) s.hist[i] = hist_[i];
    s.n_hist = n_hist_;
    s.phase = static_cast<int>(state_);
    s.sign = sign_;
    s.t0_s = t0_;
    s.T_s = T_;
    s.last_T_s = last_T_;
    s.slope_in = slope_in_;
    s.integrated = integrated_;
    s.pending = pending_;
    s.after = after_;
    return s;
  }
  void set_state(const State& s) noexcept {
    for (int i = 0; i < kSlopeSamples; ++i) hist_[i] = s.hist[i];
    n_hist_ = std::clamp(s.n_hist, 0, kSlopeSamples);
    state_ = s.phase == 1 ? kIn : (s.phase == 2 ? kAfter : kIdle);
    sign_ = s.sign;
    t0_ = s.t0_s;
    T_ = s.T_s;
    last_T_ = s.last_T_s;
    slope_in_ = s.slope_in;
    integrated_ = s.integrated;
    pending_ = s.pending;
    after_ = s.after;
  }

 private:
  enum Phase { kIdle, kIn, kAfter };

  void push(double t_s, double gz) noexcept {
    for (int i = kSlopeSamples - 1; i > 0; --i) hist_[i] = hist_[i - 1];
    hist_[0] = {t_s, gz};
    if (n_hist_ < kSlopeSamples) ++n_hist_;
  }

  void start(double t_s, double sign) noexcept {
    sign_ = sign;
    t0_ = t_s;
    T_ = 0.0;
    integrated_ = 0.0;
    slope_in_ = n_hist_ >= 2 ? std::max(0.0, sign * slope()) : 0.0;
    state_ = kIn;
  }

  void finish(bool have_exit_slope) noexcept {
    const double slope_out = have_exit_slope ? std::max(0.0, -sign_ * slope()) : slope_in_;
    const double area = (slope_in_ + slope_out) * T_ * T_ / 12.0;
    pending_ += sign_ * (area - integrated_);
    last_T_ = T_;
    state_ = kIdle;
    integrated_ = 0.0;
  }

  double slope() const noexcept {
    double mt = 0, mg = 0;
    for (int i = 0; i < n_hist_; ++i) {
      mt += hist_[i].t;
      mg += hist_[i].g;
    }
    mt /= n_hist_;
    mg /= n_hist_;
    double stt = 0, stg = 0;
    for (int i = 0; i < n_hist_; ++i) {
      stt += (hist_[i].t - mt) * (hist_[i].t - mt);
      stg += (hist_[i].t - mt) * (hist_[i].g - mg);
    }
    return stt > 0 ? std::clamp(stg / stt, -kMaxSlopeDps2, kMaxSlopeDps2) : 0.0;
  }

  TG hist_[kSlopeSamples]{};
  int n_hist_{0};
  Phase state_{kIdle};
  double sign_{1.0};
  double t0_{0.0}, T_{0.0}, last_T_{0.0};
  double slope_in_{0.0};
  double integrated_{0.0};
  double pending_{0.0};
  int after_{0};
};

}  // namespace gyrogonio::detail
