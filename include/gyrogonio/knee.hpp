// SPDX-License-Identifier: MIT
#pragma once
/// @file knee.hpp
/// Knee flexion and angular velocity from a thigh and a shank segment estimator (eq. 5 of
/// Williamson & Andrews 2001, with the signs of docs/conventions.md).

#include "gyrogonio/accel_only.hpp"
#include "gyrogonio/butterworth.hpp"
#include "gyrogonio/concepts.hpp"
#include "gyrogonio/params.hpp"
#include "gyrogonio/sample.hpp"
#include "gyrogonio/segment.hpp"
#include "gyrogonio/tilt.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace gyrogonio {

struct KneeParams {
  SegmentParams thigh{};
  SegmentParams shank{};
  /// Optional second-order Butterworth low-pass on the velocity output (the paper's 10 Hz option,
  /// section 4.3). 0 = off. Default 0.
  double velocity_lowpass_hz{0.0};

  void validate(double sample_rate_hz) const {
    thigh.validate(sample_rate_hz, "thigh");
    shank.validate(sample_rate_hz, "shank");
    if (!(std::isfinite(velocity_lowpass_hz) && velocity_lowpass_hz >= 0.0 &&
          velocity_lowpass_hz < sample_rate_hz / 2)) {
      std::ostringstream os;
      os << "velocity_lowpass_hz = " << velocity_lowpass_hz << " is out of range: 0 (off) <= velocity_lowpass_hz < "
         << sample_rate_hz / 2;
      throw std::invalid_argument(os.str());
    }
  }
};

template <class Scalar>
struct KneeOutput {
  double t_s{};
  Scalar knee_deg{};      ///< flexion = shank tilt − thigh tilt, wrapped to [−180, 180), degrees
  Scalar knee_vel_dps{};  ///< shank rate − thigh rate (nulled gyros), optionally low-passed, °/s
  SegmentOutput<Scalar> thigh{};
  SegmentOutput<Scalar> shank{};
  std::uint32_t flags{};  ///< thigh flags in bits 0–15, shank flags in bits 16–31
};

namespace detail {
inline SosFilter<double> velocity_filter(double hz, double rate) {
  return hz > 0.0 ? SosFilter<double>(butterworth_lowpass(2, hz, rate)) : SosFilter<double>{};
}

/// The knee from its two segments' outputs, eq. (5) with the signs of docs/conventions.md: flexion =
/// shank tilt − thigh tilt (wrapped), velocity = shank rate − thigh rate through the optional
/// low-pass, flags packed. Every knee estimator (methods A–F, acc, robust) combines through this.
class KneeCombiner {
 public:
  KneeCombiner() = default;
  KneeCombiner(double velocity_lowpass_hz, double sample_rate_hz)
      : velocity_lowpass_hz_(velocity_lowpass_hz), filter_(velocity_filter(velocity_lowpass_hz, sample_rate_hz)) {}

  /// The knee output of the two segments' outputs at `t_s`, built whole: filled in place, the output
  /// was first zeroed (a `rep stos` of 104 bytes on every sample) and then overwritten.
  template <class Scalar>
  [[gnu::always_inline]] KneeOutput<Scalar> combine(double t_s, const SegmentOutput<Scalar>& thigh,
                                                    const SegmentOutput<Scalar>& shank) noexcept {
    const auto knee = static_cast<Scalar>(
        wrap_deg(static_cast<double>(shank.tilt_deg) - static_cast<double>(thigh.tilt_deg)));
    double vel = static_cast<double>(shank.rate_dps) - static_cast<double>(thigh.rate_dps);
    if (velocity_lowpass_hz_ > 0.0) {
      if (!started_) {
        filter_.reset(vel);
        started_ = true;
      }
      vel = filter_.update(vel);
    }
    return {t_s, knee, static_cast<Scalar>(vel), thigh, shank, thigh.flags | (shank.flags << kShankShift)};
  }

  void reset() noexcept { started_ = false; }

  /// The velocity filter's state and whether it has started.
  struct State {
    std::array<std::array<double, 2>, 4> filter{};
    bool started{false};
  };
  State get_state() const noexcept { return {filter_.state(), started_}; }
  void set_state(const State& s) noexcept {
    filter_.set_state(s.filter);
    started_ = s.started;
  }

 private:
  double velocity_lowpass_hz_{0.0};
  SosFilter<double> filter_{};
  bool started_{false};
};
}  // namespace detail

/// Everything of a knee estimator made of two segments that changes.
template <class SegmentStateT>
struct KneeState {
  SegmentStateT thigh{};
  SegmentStateT shank{};
  detail::KneeCombiner::State combiner{};
};

/// Two segment estimators of any kind with the same update() (SegmentEstimator,
/// AccelOnlySegmentEstimator, ...) combined into a knee.
template <SegmentTiltEstimator Segment>
class BasicKneeEstimator {
 public:
  using segment_type = Segment;
  using scalar_type = typename Segment::scalar_type;
  using Scalar = scalar_type;

  BasicKneeEstimator(Segment thigh, Segment shank, double velocity_lowpass_hz, double sample_rate_hz)
      : thigh_(std::move(thigh)), shank_(std::move(shank)), combiner_(velocity_lowpass_hz, sample_rate_hz) {}

  /// One sample of both segments. Always inlined with the segments' updates (segment.hpp says why).
  [[gnu::always_inline]] KneeOutput<Scalar> update(double t_s, const ClusterSample<Scalar>& thigh,
                                                   const ClusterSample<Scalar>& shank) noexcept {
    const SegmentOutput<Scalar> a = thigh_.update(t_s, thigh);
    const SegmentOutput<Scalar> b = shank_.update(t_s, shank);
    return combiner_.combine(t_s, a, b);
  }
  /// The same, on one KneeSample (sample.hpp): a CSV row, a paired LCM message.
  KneeOutput<Scalar> update(const KneeSample<Scalar>& s) noexcept { return update(s.t_s, s.thigh, s.shank); }

  void reset() noexcept {
    thigh_.reset();
    shank_.reset();
    combiner_.reset();
  }

  /// Everything that changes: both segments' states and the velocity filter's (KneeState). An
  /// estimator of the same parameters and rate given it by set_state() continues bit for bit.
  using State = KneeState<typename Segment::State>;
  State get_state() const { return {thigh_.get_state(), shank_.get_state(), combiner_.get_state()}; }
  void set_state(const State& s) {
    thigh_.set_state(s.thigh);
    shank_.set_state(s.shank);
    combiner_.set_state(s.combiner);
  }

  const Segment& thigh() const noexcept { return thigh_; }
  const Segment& shank() const noexcept { return shank_; }
  Segment& thigh() noexcept { return thigh_; }
  Segment& shank() noexcept { return shank_; }

 private:
  Segment thigh_;
  Segment shank_;
  detail::KneeCombiner combiner_;
};

/// The knee from two SegmentEstimator<Scalar, Nuller, Resetter>: methods A–F (methods.hpp).
template <class Scalar, Nuller N, Resetter R>
class KneeEstimator : public BasicKneeEstimator<SegmentEstimator<Scalar, N, R>> {
  using Base = BasicKneeEstimator<SegmentEstimator<Scalar, N, R>>;

 public:
  KneeEstimator(const KneeParams& p, double sample_rate_hz)
      : Base((p.validate(sample_rate_hz), SegmentEstimator<Scalar, N, R>(p.thigh, sample_rate_hz, "thigh")),
             SegmentEstimator<Scalar, N, R>(p.shank, sample_rate_hz, "shank"), p.velocity_lowpass_hz, sample_rate_hz) {}
};

/// The knee from the two accelerometers alone (the paper's comparison, Table 2).
template <class Scalar>
class AccelOnlyKneeEstimator : public BasicKneeEstimator<AccelOnlySegmentEstimator<Scalar>> {
  using Base = BasicKneeEstimator<AccelOnlySegmentEstimator<Scalar>>;

 public:
  AccelOnlyKneeEstimator(const AccelOnlyParams& p, double sample_rate_hz)
      : Base(AccelOnlySegmentEstimator<Scalar>(p, sample_rate_hz), AccelOnlySegmentEstimator<Scalar>(p, sample_rate_hz),
             0.0, sample_rate_hz) {}
  /// With each cluster's accelerometer full scale taken from the knee's segment parameters.
  AccelOnlyKneeEstimator(AccelOnlyParams p, double sample_rate_hz, const KneeParams& knee)
      : Base(AccelOnlySegmentEstimator<Scalar>(with_range(p, knee.thigh.accel_range_g), sample_rate_hz),
             AccelOnlySegmentEstimator<Scalar>(with_range(p, knee.shank.accel_range_g), sample_rate_hz), 0.0,
             sample_rate_hz) {}

 private:
  static AccelOnlyParams with_range(AccelOnlyParams p, double range_g) {
    if (std::isinf(p.accel_range_g)) p.accel_range_g = range_g;
    return p;
  }
};

}  // namespace gyrogonio
