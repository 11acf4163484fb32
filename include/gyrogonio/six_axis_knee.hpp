// SPDX-License-Identifier: MIT
#pragma once
/// @file six_axis_knee.hpp
/// Knee flexion and its rate from two 6-axis IMUs at any mounting: each segment's 3-D inclination
/// (inclination.hpp), the hinge axis in each board's axes — stated, or identified online from the
/// gyros (hinge.hpp, Seel, Raisch & Schauer 2014) — and the flexion about it (HingePlane,
/// hinge_knee_deg): the planar rule of conventions.md on each board's projection onto its hinge
/// plane. With align_at_start, a static pose of stated knee angle at the start removes the
/// mounting offset; it is kept as the two segments' mean up vectors, so the offset is recomputed
/// whenever the identified axes change.
///
/// update() is noexcept and allocation free; outputs are always finite. Until the axes are known
/// (identified, or stated) the boards' z axes stand in for them and the output is kUncertain.

#include "gyrogonio/hinge.hpp"
#include "gyrogonio/inclination.hpp"
#include "gyrogonio/sample.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <type_traits>

namespace gyrogonio {

/// Parameters of the 6-axis knee.
struct SixAxisKneeParams {
  InclinationParams thigh{};  ///< thigh board's inclination
  InclinationParams shank{};  ///< shank board's inclination
  HingeAxisParams hinge{};    ///< online identification (unused when both axes are stated)
  std::optional<std::array<double, 3>> thigh_hinge_axis{};  ///< stated axis in the thigh board's axes (any length > 0)
  std::optional<std::array<double, 3>> shank_hinge_axis{};  ///< stated axis in the shank board's axes
  bool align_at_start{false};  ///< remove the mounting offset over the first align_window_s (a static pose)
  double align_window_s{1.0};  ///< length of that pose. Default 1 s
  double align_knee_deg{0.0};  ///< the knee flexion of that pose. Default 0° (standing straight)

  /// Throws std::invalid_argument naming the parameter, its value and the allowed range.
  template <std::size_t Capacity>
  void validate(double sample_rate_hz) const {
    thigh.validate(sample_rate_hz);
    shank.validate(sample_rate_hz);
    hinge.validate(Capacity);
    auto axis = [](const char* name, const std::optional<std::array<double, 3>>& a) {
      if (!a) return;
      const double n = std::sqrt((*a)[0] * (*a)[0] + (*a)[1] * (*a)[1] + (*a)[2] * (*a)[2]);
      detail::require(std::isfinite(n) && n > 1e-9, "six_axis_knee", name, n, "a finite axis of length > 0");
    };
    axis("thigh_hinge_axis", thigh_hinge_axis);
    axis("shank_hinge_axis", shank_hinge_axis);
    detail::require(thigh_hinge_axis.has_value() == shank_hinge_axis.has_value(), "six_axis_knee",
                    "thigh_hinge_axis", thigh_hinge_axis ? 1.0 : 0.0, "stated together with shank_hinge_axis");
    detail::require(std::isfinite(align_window_s) && align_window_s > 0.0 && align_window_s <= 60.0, "six_axis_knee",
                    "align_window_s", align_window_s, "0 < align_window_s <= 60 s");
    detail::require(std::isfinite(align_knee_deg) && std::abs(align_knee_deg) <= 180.0, "six_axis_knee",
                    "align_knee_deg", align_knee_deg, "-180 <= align_knee_deg <= 180");
  }
};

template <class Scalar>
struct SixAxisKneeOutput {
  Scalar knee_deg{};      ///< flexion about the hinge, positive flexed (conventions.md)
  Scalar knee_vel_dps{};  ///< shank rate − thigh rate about the hinge axis, °/s
  InclinationOutput<Scalar> thigh{};
  InclinationOutput<Scalar> shank{};
  std::array<double, 3> thigh_axis{0.0, 0.0, 1.0};  ///< hinge axis in use, thigh board's axes
  std::array<double, 3> shank_axis{0.0, 0.0, 1.0};  ///< hinge axis in use, shank board's axes
  bool axes_known{false};   ///< stated, or identified at least once
  std::uint32_t flags{};    ///< thigh's Flag bits in 0–15, shank's in 16–31 (kShankShift)
};

template <class Scalar, std::size_t Capacity = 1024>
class SixAxisKnee {
  static_assert(std::is_floating_point_v<Scalar>, "SixAxisKnee needs a floating-point Scalar");

 public:
  SixAxisKnee(const SixAxisKneeParams& p, double sample_rate_hz)
      : p_((p.template validate<Capacity>(sample_rate_hz), p)), thigh_(p.thigh, sample_rate_hz),
        shank_(p.shank, sample_rate_hz), hinge_(p.hinge) {}

  SixAxisKneeOutput<Scalar> update(double t_s, const ImuSample<Scalar>& thigh, const ImuSample<Scalar>& shank) noexcept {
    SixAxisKneeOutput<Scalar> o;
    o.thigh = thigh_.update(t_s, thigh);
    o.shank = shank_.update(t_s, shank);
    const std::array<double, 3> ut = cast(o.thigh.up), us = cast(o.shank.up);
    if (!p_.thigh_hinge_axis) {
      const std::array<double, 3> wt = cast(o.thigh.rate_dps), ws = cast(o.shank.rate_dps);
      if (!(o.thigh.flags & (kInputNonFinite | kTimeNonIncreasing)) &&
          !(o.shank.flags & (kInputNonFinite | kTimeNonIncreasing)) && hinge_.update(wt, ws)) {
        a_.thigh_plane = HingePlane::from_axis(hinge_.axes().thigh);
        a_.shank_plane = HingePlane::from_axis(hinge_.axes().shank);
        a_.axes_known = true;
        a_.offset_valid = false;
      }
    }
    // The static pose: mean up vectors over the first align_window_s of valid samples.
    if (p_.align_at_start && !std::isfinite(a_.t0_s) && std::isfinite(t_s)) a_.t0_s = t_s;
    if (p_.align_at_start && std::isfinite(t_s) && t_s - a_.t0_s < p_.align_window_s &&
        !(o.thigh.flags & kTimeNonIncreasing)) {
      for (int i = 0; i < 3; ++i) {
        a_.pose_thigh[static_cast<std::size_t>(i)] += ut[static_cast<std::size_t>(i)];
        a_.pose_shank[static_cast<std::size_t>(i)] += us[static_cast<std::size_t>(i)];
      }
      a_.pose_n += 1.0;
      a_.offset_valid = false;
    }
    if (p_.align_at_start && !a_.offset_valid && a_.pose_n > 0.0) {
      a_.offset_deg =
          hinge_knee_deg(a_.thigh_plane, a_.pose_thigh, a_.shank_plane, a_.pose_shank) - p_.align_knee_deg;
      a_.offset_valid = true;
    }
    const double knee = std::remainder(
        hinge_knee_deg(a_.thigh_plane, ut, a_.shank_plane, us) - (p_.align_at_start ? a_.offset_deg : 0.0), 360.0);
    const double vel =
        a_.shank_plane.rate_dps(cast(o.shank.rate_dps)) - a_.thigh_plane.rate_dps(cast(o.thigh.rate_dps));
    o.knee_deg = static_cast<Scalar>(knee);
    o.knee_vel_dps = static_cast<Scalar>(vel);
    o.thigh_axis = a_.thigh_plane.j;
    o.shank_axis = a_.shank_plane.j;
    o.axes_known = a_.axes_known;
    std::uint32_t ft = o.thigh.flags, fs = o.shank.flags;
    // the hinge within 6° of vertical
    const bool singular = a_.thigh_plane.up_in_plane(ut) < 0.1 || a_.shank_plane.up_in_plane(us) < 0.1;
    if (!a_.axes_known || singular) {
      ft |= kUncertain;
      fs |= kUncertain;
    }
    o.flags = ft | (fs << kShankShift);
    return o;
  }
  /// The same, on one KneeImuSample (sample.hpp): a 6-axis CSV row, a paired raw_imu_t message.
  SixAxisKneeOutput<Scalar> update(const KneeImuSample<Scalar>& s) noexcept { return update(s.t_s, s.thigh, s.shank); }

  [[nodiscard]] const HingeAxisEstimator<Capacity>& hinge() const noexcept { return hinge_; }

  /// What the knee keeps beside its estimators: the hinge planes in use and the start pose.
  struct Own {
    HingePlane thigh_plane{}, shank_plane{};
    bool axes_known{false};
    double t0_s{std::numeric_limits<double>::quiet_NaN()};
    std::array<double, 3> pose_thigh{}, pose_shank{};
    double pose_n{0.0};
    double offset_deg{0.0};
    bool offset_valid{false};
  };
  /// Everything update() changes, plain and copyable: both inclinations, the hinge identification and
  /// the knee's own. set_state(get_state()) into a SixAxisKnee of the same parameters and rate continues
  /// bit for bit.
  struct State {
    InclinationState thigh{}, shank{};
    typename HingeAxisEstimator<Capacity>::State hinge{};
    Own own{};
  };
  [[nodiscard]] State get_state() const noexcept {
    return {thigh_.get_state(), shank_.get_state(), hinge_.get_state(), a_};
  }
  void set_state(const State& s) noexcept {
    thigh_.set_state(s.thigh);
    shank_.set_state(s.shank);
    hinge_.set_state(s.hinge);
    a_ = s.own;
  }
  /// As constructed: the stated axes (if any) kept, everything learnt forgotten.
  void reset() noexcept {
    thigh_.reset();
    shank_.reset();
    hinge_.reset();
    a_ = initial();
  }

 private:
  /// The knee's own state as built: the stated axes' planes, or none known yet.
  Own initial() const noexcept {
    Own a;
    if (p_.thigh_hinge_axis) {
      a.thigh_plane = HingePlane::from_axis(*p_.thigh_hinge_axis);
      a.shank_plane = HingePlane::from_axis(*p_.shank_hinge_axis);
      a.axes_known = true;
    }
    return a;
  }
  template <class T>
  static std::array<double, 3> cast(const std::array<T, 3>& a) noexcept {
    return {static_cast<double>(a[0]), static_cast<double>(a[1]), static_cast<double>(a[2])};
  }

  SixAxisKneeParams p_;
  InclinationEstimator<Scalar> thigh_, shank_;
  HingeAxisEstimator<Capacity> hinge_;
  Own a_{initial()};
};

}  // namespace gyrogonio
