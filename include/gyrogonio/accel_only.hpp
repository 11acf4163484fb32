// SPDX-License-Identifier: MIT
#pragma once
/// @file accel_only.hpp
/// The accelerometer used as a tilt meter, the comparison of Williamson & Andrews 2001 (Table 2):
/// the accelerometer tilt low-passed by a causal Butterworth (second order in the paper) at a chosen
/// cut-off, or unfiltered, and its rate by differentiation.

#include "gyrogonio/butterworth.hpp"
#include "gyrogonio/detail/prologue.hpp"
#include "gyrogonio/fast_math.hpp"
#include "gyrogonio/sample.hpp"
#include "gyrogonio/tilt.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace gyrogonio {

struct AccelOnlyParams {
  double cutoff_hz{0.0};  ///< low-pass cut-off; 0 = unfiltered. Default 0 (the paper's best, Table 2)
  int order{2};           ///< Butterworth order. Default 2 (the paper's)
  double accel_range_g{std::numeric_limits<double>::infinity()};  ///< full scale: |a| >= it flags kAccelSaturated
  bool fast_atan2{false};  ///< tilt by fast_atan2 (fast_math.hpp) instead of std::atan2. Default false

  void validate(double sample_rate_hz) const {
    if (!(std::isfinite(cutoff_hz) && cutoff_hz >= 0.0 && cutoff_hz < sample_rate_hz / 2)) {
      std::ostringstream os;
      os << "accel.cutoff_hz = " << cutoff_hz << " is out of range: 0 (unfiltered) <= cutoff_hz < "
         << sample_rate_hz / 2 << " (half the sample rate)";
      throw std::invalid_argument(os.str());
    }
    if (!(accel_range_g > 0.0)) {
      throw std::invalid_argument("accel.accel_range_g = " + std::to_string(accel_range_g) +
                                  " is out of range: accel_range_g > 0 (inf: none)");
    }
    if (order < 1 || order > 8) {
      throw std::invalid_argument("accel.order = " + std::to_string(order) + " is out of range: 1 <= order <= 8");
    }
  }
};

/// Everything of an AccelOnlySegmentEstimator that changes, as plain data.
struct AccelOnlySegmentState {
  std::array<std::array<double, 2>, 4> filter{};
  bool have{false};
  double t_seen_s{0.0};  ///< the last time seen ...
  bool seen{false};      ///< ... and whether there is one
  double t_prev_s{0.0};
  double raw_prev_deg{0.0};
  double tilt_deg{0.0};
  double rate_dps{0.0};
};

/// One segment's tilt from its accelerometer alone. rate_dps is the backward difference of the
/// (filtered) tilt with each sample's own dt (eq. 10); it is 0 on the first sample. null_dps is 0.
template <class Scalar>
class AccelOnlySegmentEstimator {
  static_assert(std::is_floating_point_v<Scalar>, "AccelOnlySegmentEstimator needs a floating-point Scalar");

 public:
  using scalar_type = Scalar;
  AccelOnlySegmentEstimator(const AccelOnlyParams& p, double sample_rate_hz) : params_(p) {
    p.validate(sample_rate_hz);
    if (p.cutoff_hz > 0.0) filter_ = SosFilter<double>(butterworth_lowpass(p.order, p.cutoff_hz, sample_rate_hz));
  }

  /// Always inlined, as SegmentEstimator::update (segment.hpp says why).
  [[gnu::always_inline]] SegmentOutput<Scalar> update(double t_s, const ClusterSample<Scalar>& s) noexcept {
    if (!seen_.accepts(t_s)) return out(kTimeNonIncreasing | (have_ ? 0u : kInitialising), rate_);
    seen_.commit(t_s);
    const double ax = static_cast<double>(s.ax_g), ay = static_cast<double>(s.ay_g);
    if (!plausible_accel(ax, ay)) {  // also rejects NaN/Inf
      // the tilt is held over the bad sample; the next rate's dt spans it
      return out(kInputNonFinite | (have_ ? 0u : kInitialising), 0.0);
    }
    // No gyro here: the rate slot of the shared rules is a plausible 0 °/s that never clips.
    std::uint32_t flags =
        detail::sample_flags(ax, ay, 0.0, true, true, std::numeric_limits<double>::infinity(), params_.accel_range_g);
    double a = (params_.fast_atan2 ? fast_atan2(-ay, ax) : std::atan2(-ay, ax)) * kDegPerRad;
    if (have_) a = unwrap_near_deg(a, raw_prev_deg_);
    raw_prev_deg_ = a;
    double tilt = a;
    if (params_.cutoff_hz > 0.0) {
      if (!have_) filter_.reset(a);
      tilt = filter_.update(a);
    }
    rate_ = have_ ? (tilt - tilt_) / derivative_step(t_s - t_prev_s_) : 0.0;
    if (!have_) flags |= kInitialising;
    tilt_ = tilt;
    t_prev_s_ = t_s;
    have_ = true;
    return out(flags, rate_);
  }

  void reset() noexcept {
    have_ = false;
    seen_.reset();
    tilt_ = rate_ = 0.0;
  }
  double tilt_deg() const noexcept { return tilt_; }

  using State = AccelOnlySegmentState;
  State get_state() const {
    return {filter_.state(), have_, seen_.last_t_s(), seen_.started(), t_prev_s_, raw_prev_deg_, tilt_, rate_};
  }
  void set_state(const State& s) noexcept {
    filter_.set_state(s.filter);
    have_ = s.have;
    seen_.restore(s.t_seen_s, s.seen);
    t_prev_s_ = s.t_prev_s;
    raw_prev_deg_ = s.raw_prev_deg;
    tilt_ = s.tilt_deg;
    rate_ = s.rate_dps;
  }

 private:
  SegmentOutput<Scalar> out(std::uint32_t flags, double rate) const noexcept {
    return {static_cast<Scalar>(tilt_), static_cast<Scalar>(rate), Scalar{0}, Scalar{0}, flags};
  }
  AccelOnlyParams params_;
  SosFilter<double> filter_{};
  bool have_{false};           // a valid tilt exists
  detail::SampleClock seen_{};  // the last time seen, valid sample or not (the non-increasing rule)
  double t_prev_s_{0.0};       // the time of the last valid tilt
  double raw_prev_deg_{0.0};
  double tilt_{0.0};
  double rate_{0.0};
};

}  // namespace gyrogonio
