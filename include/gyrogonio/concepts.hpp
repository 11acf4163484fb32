// SPDX-License-Identifier: MIT
#pragma once
/// @file concepts.hpp
/// The contracts the estimators are composed by, as C++20 concepts: a gyro-null policy (`Nuller`),
/// an integrator-reset policy (`Resetter`), their lane forms for the batch path (`LaneNuller`,
/// `LaneResetter`), a segment tilt estimator (`SegmentTiltEstimator`) and a knee estimator
/// (`KneeEstimatorOf`). A class that satisfies `Nuller` and `Resetter` plugs into SegmentEstimator
/// (segment.hpp); one that also carries a `Lanes<W>` member template satisfying the lane concepts runs
/// on the batch path (batch.hpp) too, with no edit elsewhere.

#include "gyrogonio/detail/lanes.hpp"
#include "gyrogonio/params.hpp"
#include "gyrogonio/sample.hpp"

#include <concepts>
#include <cstddef>
#include <utility>

namespace gyrogonio {

/// A gyro-null policy (nuller.hpp), owned and called by SegmentEstimator:
///   initial_null(start_mean_dps)          the null during and after initialisation, from the window's mean
///   push(acc_tilt_deg, gyro_dps, acc_ok, gyro_ok)   every sample
///   invalidate()                          a time gap: windows restart
///   check(null_dps&) -> bool              at check samples; true (and null_dps set) when re-estimated
///   reset()                               back to the state after construction
///   State, get_state(), set_state(s)      every value that changes, as plain copyable data, so an
///                                         estimator can be saved and continue bit-identically
///                                         (an empty `struct State {};` for a policy without any)
template <class N>
concept Nuller = std::copy_constructible<N> && std::constructible_from<N, const SegmentParams&, const SegmentCoefficients&> &&
                 std::copyable<typename N::State> &&
                 requires(N n, const N& cn, double x, bool b, double& out, const typename N::State& st) {
                   { cn.initial_null(x) } noexcept -> std::same_as<double>;
                   { n.push(x, x, b, b) } noexcept;
                   { n.invalidate() } noexcept;
                   { n.check(out) } noexcept -> std::same_as<bool>;
                   { n.reset() } noexcept;
                   { cn.get_state() } -> std::same_as<typename N::State>;
                   n.set_state(st);
                 };

/// An integrator-reset policy (resetter.hpp), owned and called by SegmentEstimator:
///   push(acc_tilt_deg, acc_ok, gyro_tilt_deg)   every sample
///   invalidate()                               a time gap: windows restart
///   check(correction_deg&) -> bool             at check samples; true when the tilt must change
///   apply(correction_deg)                      the estimator subtracted it from the tilt
///   reset()
///   State, get_state(), set_state(s)           as for Nuller
template <class R>
concept Resetter = std::copy_constructible<R> &&
                   std::constructible_from<R, const SegmentParams&, const SegmentCoefficients&> &&
                   std::copyable<typename R::State> &&
                   requires(R r, const R& cr, double x, bool b, double& out, const typename R::State& st) {
                     { r.push(x, b, x) } noexcept;
                     { r.invalidate() } noexcept;
                     { r.check(out) } noexcept -> std::same_as<bool>;
                     { r.apply(x) } noexcept;
                     { r.reset() } noexcept;
                     { cr.get_state() } -> std::same_as<typename R::State>;
                     r.set_state(st);
                   };

#if GYROGONIO_HAS_LANES
/// A Nuller whose member template `Lanes<W>` (a class or an alias template) runs it on W clean trials at once (W = 2, 4, 8;
/// batch.hpp instantiates kBatchLanes and, in a portable x86-64 build, 4 for its AVX2 dispatch):
///   Lanes<W>::initial_null(start_mean, stored, null&)   static; stored = each lane's previous-day null
///   push(acc_tilt, gyro)   check(null&, flags&)   reset()
/// Lanes cross every call by reference (a wide vector's by-value ABI depends on the target).
template <class N, std::size_t W>
concept LaneNullerOf =
    std::constructible_from<typename N::template Lanes<W>, const SegmentParams&, const SegmentCoefficients&> &&
    requires(typename N::template Lanes<W> l, const typename detail::batch::LaneTypes<W>::LaneD& v,
             typename detail::batch::LaneTypes<W>::LaneD& out, typename detail::batch::LaneTypes<W>::LaneI& flags) {
      { N::template Lanes<W>::initial_null(v, v, out) } noexcept;
      { l.push(v, v) } noexcept;
      { l.check(out, flags) } noexcept;
      { l.reset() } noexcept;
    };
template <class N>
concept LaneNuller = Nuller<N> && LaneNullerOf<N, kBatchLanes> && LaneNullerOf<N, 4>;

/// A Resetter whose member template `Lanes<W>` runs it on W clean trials at once:
///   push(acc_tilt, gyro_tilt, first)   check(samples, tilt&, correction&, flags&)   reset()
template <class R, std::size_t W>
concept LaneResetterOf =
    std::constructible_from<typename R::template Lanes<W>, const SegmentParams&, const SegmentCoefficients&> &&
    requires(typename R::template Lanes<W> l, const typename detail::batch::LaneTypes<W>::LaneD& v,
             typename detail::batch::LaneTypes<W>::LaneD& out, typename detail::batch::LaneTypes<W>::LaneI& flags,
             std::size_t k, bool first) {
      { l.push(v, v, first) } noexcept;
      { l.check(k, out, out, flags) } noexcept;
      { l.reset() } noexcept;
    };
template <class R>
concept LaneResetter = Resetter<R> && LaneResetterOf<R, kBatchLanes> && LaneResetterOf<R, 4>;
#endif

/// One segment's tilt estimator (SegmentEstimator, AccelOnlySegmentEstimator, RobustSegmentEstimator):
/// a sample in, SegmentOutput out, never throwing, never allocating; its State saved and restored.
template <class E>
concept SegmentTiltEstimator = std::copyable<typename E::State> &&
                               requires(E e, const E& ce, double t_s, const ClusterSample<typename E::scalar_type>& s,
                                        const typename E::State& st) {
  typename E::scalar_type;
  { e.update(t_s, s) } noexcept -> std::same_as<SegmentOutput<typename E::scalar_type>>;
  { e.reset() } noexcept;
  { ce.tilt_deg() } noexcept -> std::convertible_to<double>;
  { ce.get_state() } -> std::same_as<typename E::State>;
  e.set_state(st);
};

/// A knee estimator on samples of one kind (`Sample`: ClusterSample for BasicKneeEstimator,
/// RobustKneeEstimator and AnyKneeEstimator; ImuSample for SixAxisKnee): a time and the thigh's and
/// shank's samples in, as three arguments or as one BasicKneeSample with the same result, never throwing.
template <class E, class Sample>
concept KneeEstimatorOf = requires(E e, double t_s, const Sample& s, const BasicKneeSample<Sample>& k) {
  { e.update(t_s, s, s) } noexcept;
  { e.update(k) } noexcept -> std::same_as<decltype(e.update(t_s, s, s))>;
};

}  // namespace gyrogonio
