// SPDX-License-Identifier: MIT
#pragma once
/// @file batch.hpp
/// Many independent trials estimated in lock-step: one SIMD lane per trial (structure of arrays),
/// for re-processing recorded trials in bulk (`gyrogonio eval`). Methods A–F of Williamson &
/// Andrews 2001; the accelerometer-only comparison (Method::Acc) runs on the scalar path.
///
/// Same results as the scalar path. Each lane executes the scalar SegmentEstimator's operations
/// in the same order on the same `double` values, so knee angle, velocity, tilts and flags are
/// bit-identical in a build without floating-point contraction (the default x86-64 build, and the
/// tests); a build that contracts a·b + c into FMA differently in scalar and vector code
/// (-march=native, -ffp-contract=fast) may differ by a few ulp. The stated, tested tolerance is
/// kBatchToleranceDeg on angles and velocities, with identical flags.
///
/// Lanes run in step only while every trial is "clean": all times finite, strictly increasing and
/// without a gap (dt <= max_gap_s), all six sensor values finite. A trial that is not clean is
/// estimated by the scalar path instead (the result is then identical by construction); BatchStats
/// says how many trials took each path. Trials of different lengths share lanes (the shorter
/// ones are padded by repeating their last sample, and the padding is never written out).
///
/// The lock-step speed comes from std::atan2 being replaced by fast_atan2 (fast_math.hpp) in
/// vector form, so set SegmentParams::fast_atan2 for it; with the default (std::atan2) the lanes
/// call std::atan2 one lane at a time and match the scalar paper-faithful mode exactly.
///
/// Kept as one header because its parts are one path: the lane segment and lane knee are instantiated
/// only by estimate_batch, per method and lane width, together with the AVX2 dispatch around them;
/// the vector primitives and the policies' lane forms are in detail/lanes.hpp, nuller.hpp and resetter.hpp.

#include "gyrogonio/butterworth.hpp"
#include "gyrogonio/concepts.hpp"
#include "gyrogonio/detail/lanes.hpp"
#include "gyrogonio/detail/stillness.hpp"
#include "gyrogonio/fast_math.hpp"
#include "gyrogonio/knee.hpp"
#include "gyrogonio/method_table.hpp"
#include "gyrogonio/methods.hpp"
#include "gyrogonio/params.hpp"
#include "gyrogonio/sample.hpp"
#include "gyrogonio/tilt.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace gyrogonio {

/// Largest difference between the batch and the scalar path on any angle (degrees) or velocity
/// (°/s) output; flags are identical (tests/lib/test_batch.cpp).
inline constexpr double kBatchToleranceDeg = 1e-9;

/// One trial to estimate: columns of equal length (the layout of an in-memory trial).
template <class Scalar>
struct BatchTrial {
  std::span<const double> t_s;
  std::span<const ClusterSample<Scalar>> thigh;
  std::span<const ClusterSample<Scalar>> shank;
  /// Methods A and D: this trial's stored nulls; unset = KneeParams::{thigh,shank}.previous_null_dps.
  std::optional<double> thigh_previous_null_dps{};
  std::optional<double> shank_previous_null_dps{};

  /// Sample k as the estimators take it (KneeSample, sample.hpp): what the scalar path feeds.
  KneeSample<Scalar> sample(std::size_t k) const noexcept { return {t_s[k], thigh[k], shank[k]}; }
};

/// Where one trial's results go: each span is empty (not written) or as long as the trial.
template <class Scalar>
struct BatchOutput {
  std::span<Scalar> knee_deg{};
  std::span<Scalar> knee_vel_dps{};
  std::span<std::uint32_t> flags{};
  std::span<Scalar> thigh_tilt_deg{};
  std::span<Scalar> shank_tilt_deg{};
};

/// How many trials went through the lanes and how many through the scalar path, and how many lanes
/// ran side by side (batch_lane_width).
struct BatchStats {
  std::size_t lane_trials{0};
  std::size_t scalar_trials{0};
  std::size_t lane_width{0};
};

namespace detail::batch {

/// A method-table row the lanes can carry: a paper row whose policies both have a lane form.
template <class Row>
concept has_lanes = requires {
  typename Row::nuller;
  typename Row::resetter;
} && LaneNuller<typename Row::nuller> && LaneResetter<typename Row::resetter>;

/// One sample's outputs of a segment, lane-wise.
template <std::size_t W>
struct alignas(kLaneAlign) LaneOut {
  using LaneD = typename LaneTypes<W>::LaneD;
  LaneD tilt, rate, null_dps, reset_deg;
  typename LaneTypes<W>::LaneI flags;
};

/// SegmentEstimator<Scalar, N, R>::update on clean samples, for W trials. The nulling and
/// resetting are each policy's own lane form (`N::Lanes<W>`, `R::Lanes<W>`: nuller.hpp, resetter.hpp).
template <LaneNuller N, LaneResetter R, std::size_t W>
class alignas(kLaneAlign) LaneSegment {
 public:
  using LaneD = typename LaneTypes<W>::LaneD;
  using LaneI = typename LaneTypes<W>::LaneI;
  using LaneIElem = typename LaneTypes<W>::LaneIElem;
  LaneSegment(const SegmentParams& p, double rate_hz, const char* name)
      : p_(p), c_(p, rate_hz, name), nuller_(p_, c_), resetter_(p_, c_),
        gyro_range_finite_(std::isfinite(p.gyro_range_dps)), accel_range_finite_(std::isfinite(p.accel_range_g)) {}

  /// Back to initialising, with each lane's stored null (used by the previous-day nuller only).
  void reset(const LaneD& previous_null_dps) noexcept {
    stored_null_ = previous_null_dps;
    k_ = init_count_ = since_init_ = 0;
    acc_sum_ = gyro_sum_ = tilt_ = LaneD{};
    still_ = {};
    in_motion_ = LaneI{};
    N::template Lanes<W>::initial_null(LaneD{}, stored_null_, null_);
    nuller_.reset();
    resetter_.reset();
  }

  [[gnu::always_inline]] void step(const LaneD& t, const LaneD& ax, const LaneD& ay, const LaneD& gz,
                                   LaneOut<W>& o) noexcept {
    const bool first = k_ == 0;
    const LaneD dt = first ? LaneD{} + c_.nominal_dt_s : t - t_prev_;
    t_prev_ = t;
    LaneI flags = LaneI{};
    if (gyro_range_finite_) {
      const LaneD agz = gz < 0.0 ? -gz : gz;
      flags |= (agz >= p_.gyro_range_dps) & static_cast<LaneIElem>(kGyroSaturated);
    }
    if (accel_range_finite_) {
      const LaneD aax = ax < 0.0 ? -ax : ax;
      const LaneD aay = ay < 0.0 ? -ay : ay;
      flags |= ((aax >= p_.accel_range_g) | (aay >= p_.accel_range_g)) & static_cast<LaneIElem>(kAccelSaturated);
    }

    LaneD a;
    const LaneD my = -ay;
    if (p_.fast_atan2) {
      fast_atan2_lanes(my, ax, a);
    } else {
      for (std::size_t l = 0; l < W; ++l) a[l] = std::atan2(my[l], ax[l]);
    }
    a = a * kDegPerRad;
    if (!first) {
      LaneD d = a - acc_prev_;
      wrap_lanes(d);
      a = acc_prev_ + d;  // unwrap_near_deg
    }
    acc_prev_ = a;

    LaneD rate;
    bool check_now = false;
    if (init_count_ < c_.init_samples) {
      flags |= static_cast<LaneIElem>(kInitialising);
      acc_sum_ += a;
      gyro_sum_ += gz;
      still_.add(ax, ay, gz);  // the scalar path's stillness sums, lane-wise (detail/stillness.hpp)
      ++init_count_;
      const double n = static_cast<double>(init_count_);
      tilt_ = acc_sum_ / n;
      N::template Lanes<W>::initial_null(gyro_sum_ / n, stored_null_, null_);
      rate = gz - null_;
      if (init_count_ == c_.init_samples) {
        for (std::size_t l = 0; l < W; ++l) {
          in_motion_[l] = still_.lane(l).still(p_) ? 0 : static_cast<LaneIElem>(kInitInMotion);
        }
      }
    } else {
      rate = gz - null_;
      tilt_ += rate * dt;  // eq. (4)
      check_now = since_init_ % c_.check_samples == 0;
      ++since_init_;
    }
    ++k_;

    nuller_.push(a, gz);
    resetter_.push(a, tilt_, first);

    LaneD correction = LaneD{};
    if (check_now) {
      nuller_.check(null_, flags);
      resetter_.check(k_, tilt_, correction, flags);
    }
    o.tilt = tilt_;
    o.rate = rate;
    o.null_dps = null_;
    o.reset_deg = correction;
    o.flags = flags | in_motion_;
  }

 private:
  SegmentParams p_;
  SegmentCoefficients c_;
  // Aligned members: the policies' lanes are moved with aligned loads in the AVX2 dispatch.
  alignas(kLaneAlign) typename N::template Lanes<W> nuller_;
  alignas(kLaneAlign) typename R::template Lanes<W> resetter_;
  bool gyro_range_finite_, accel_range_finite_;  // |x| >= inf never holds: skip the compares
  std::size_t k_{0};
  long init_count_{0}, since_init_{0};
  alignas(kLaneAlign) LaneD t_prev_{}, acc_prev_{}, acc_sum_{}, gyro_sum_{}, tilt_{}, null_{}, stored_null_{};
  alignas(kLaneAlign) detail::BasicStillnessSums<LaneD> still_{};
  LaneI in_motion_{};  // kInitInMotion per lane once the window has ended
};

/// Input columns and output columns of one chunk of samples, lane-major per sample.
template <std::size_t W>
struct Chunk {
  using LaneD = typename LaneTypes<W>::LaneD;
  static constexpr std::size_t kSamples = 64;  // 12 columns x 64 x 64 B = 48 KB: stays in L1/L2
  LaneVector<LaneD> t, tax, tay, tgz, sax, say, sgz;
  LaneVector<LaneD> knee, vel, thigh_tilt, shank_tilt;
  LaneVector<typename LaneTypes<W>::LaneI> flags;
  Chunk()
      : t(kSamples), tax(kSamples), tay(kSamples), tgz(kSamples), sax(kSamples), say(kSamples), sgz(kSamples),
        knee(kSamples), vel(kSamples), thigh_tilt(kSamples), shank_tilt(kSamples), flags(kSamples) {}
};

/// Methods A–F on W clean trials at a time.
template <class Scalar, LaneNuller N, LaneResetter R, std::size_t W>
class alignas(kLaneAlign) LaneKnee {
 public:
  static constexpr std::size_t kWidth = W;
  using LaneD = typename LaneTypes<W>::LaneD;
  using LaneI = typename LaneTypes<W>::LaneI;
  using LaneIElem = typename LaneTypes<W>::LaneIElem;
  using Chunk = batch::Chunk<W>;
  using LaneSos = batch::LaneSos<W>;
  LaneKnee(const KneeParams& p, double rate_hz)
      : thigh_((p.validate(rate_hz), p.thigh), rate_hz, "thigh"), shank_(p.shank, rate_hz, "shank"),
        thigh_null_(p.thigh.previous_null_dps), shank_null_(p.shank.previous_null_dps),
        nominal_dt_s_(1.0 / rate_hz), max_gap_s_(std::min(p.thigh.max_gap_s, p.shank.max_gap_s)),
        velocity_lowpass_(p.velocity_lowpass_hz > 0.0),
        velocity_filter_(velocity_lowpass_ ? LaneSos(butterworth_lowpass(2, p.velocity_lowpass_hz, rate_hz))
                                           : LaneSos{}) {}

  /// Estimates up to W trials, each written to its output. Returns a bit per lane whose
  /// trial turned out not to be clean (the file comment): its output must be recomputed by the scalar path.
  /// Lanes never mix, so such a lane's values do not reach the others.
  std::uint32_t run(std::span<const BatchTrial<Scalar>* const> trials,
                    std::span<const BatchOutput<Scalar>* const> outs) {
    dirty_ = 0;
    std::size_t n_max = 0;
    LaneD tn{}, sn{};
    for (std::size_t l = 0; l < W; ++l) {
      const BatchTrial<Scalar>* tr = l < trials.size() ? trials[l] : nullptr;
      n_max = std::max(n_max, tr ? tr->t_s.size() : std::size_t{0});
      tn[l] = tr && tr->thigh_previous_null_dps ? *tr->thigh_previous_null_dps : thigh_null_;
      sn[l] = tr && tr->shank_previous_null_dps ? *tr->shank_previous_null_dps : shank_null_;
    }
    thigh_.reset(tn);
    shank_.reset(sn);
    LaneOut<W> th{}, sh{};
    for (std::size_t k0 = 0; k0 < n_max; k0 += Chunk::kSamples) {
      const std::size_t m = std::min(Chunk::kSamples, n_max - k0);
      load(trials, k0, m);
      for (std::size_t j = 0; j < m; ++j) {
        thigh_.step(ch_.t[j], ch_.tax[j], ch_.tay[j], ch_.tgz[j], th);
        shank_.step(ch_.t[j], ch_.sax[j], ch_.say[j], ch_.sgz[j], sh);
        round_through<Scalar>(th.tilt);
        round_through<Scalar>(sh.tilt);
        round_through<Scalar>(th.rate);
        round_through<Scalar>(sh.rate);
        LaneD knee = sh.tilt - th.tilt;
        wrap_lanes(knee);
        LaneD vel = sh.rate - th.rate;
        if (velocity_lowpass_) {
          if (k0 + j == 0) velocity_filter_.reset(vel);
          velocity_filter_.update(vel);
        }
        ch_.knee[j] = knee;
        ch_.vel[j] = vel;
        ch_.thigh_tilt[j] = th.tilt;
        ch_.shank_tilt[j] = sh.tilt;
        ch_.flags[j] = th.flags | (sh.flags << kShankShift);
      }
      store(trials, outs, k0, m);
    }
    return dirty_;
  }

 private:
  // Transposes samples [k0, k0 + m) of every lane's trial into the chunk; lanes past their end
  // repeat their last sample at the nominal rate (clean input whose outputs are discarded).
  void load(std::span<const BatchTrial<Scalar>* const> trials, std::size_t k0, std::size_t m) noexcept {
    // Lane l of sample j is element j * W + l. Stores through double* (a GCC vector
    // aliases its element type) avoid a read-modify-write of the whole vector per element.
    auto col = [](LaneVector<LaneD>& v) { return reinterpret_cast<double*>(v.data()); };
    double* const ct = col(ch_.t);
    double* const c0 = col(ch_.tax);
    double* const c1 = col(ch_.tay);
    double* const c2 = col(ch_.tgz);
    double* const c3 = col(ch_.sax);
    double* const c4 = col(ch_.say);
    double* const c5 = col(ch_.sgz);
    std::array<std::size_t, W> n{};
    std::array<const double*, W> tp{};
    std::array<const ClusterSample<Scalar>*, W> ap{}, bp{};
    std::size_t n_min = ~std::size_t{0};
    for (std::size_t l = 0; l < W; ++l) {
      const BatchTrial<Scalar>* tr = l < trials.size() ? trials[l] : nullptr;
      n[l] = tr ? tr->t_s.size() : 0;
      n_min = std::min(n_min, n[l]);
      if (tr) {
        tp[l] = tr->t_s.data();
        ap[l] = tr->thigh.data();
        bp[l] = tr->shank.data();
      }
    }
    // Sample-major: each sample's lanes fill whole vectors (no strided stores); each trial is
    // still read in order. While every lane has data, a copy without branches.
    auto put = [&](std::size_t e, double t, const ClusterSample<Scalar>& a, const ClusterSample<Scalar>& b) {
      ct[e] = t;
      c0[e] = static_cast<double>(a.ax_g);
      c1[e] = static_cast<double>(a.ay_g);
      c2[e] = static_cast<double>(a.gz_dps);
      c3[e] = static_cast<double>(b.ax_g);
      c4[e] = static_cast<double>(b.ay_g);
      c5[e] = static_cast<double>(b.gz_dps);
    };
    std::size_t j = 0;
    for (; j < m && k0 + j < n_min; ++j) {
      const std::size_t k = k0 + j;
      for (std::size_t l = 0; l < W; ++l) put(j * W + l, tp[l][k], ap[l][k], bp[l][k]);
    }
    for (; j < m; ++j) {
      const std::size_t k = k0 + j;
      for (std::size_t l = 0; l < W; ++l) {
        const std::size_t e = j * W + l;
        if (k < n[l]) {
          put(e, tp[l][k], ap[l][k], bp[l][k]);
        } else {
          const BatchTrial<Scalar>* tr = l < trials.size() ? trials[l] : nullptr;
          const std::size_t nl = n[l];
          const double t_last = nl > 0 ? tr->t_s[nl - 1] : 0.0;
          ct[e] = t_last + static_cast<double>(k + 1 - nl) * nominal_dt_s_;
          if (nl == 0 || k == nl) {  // keep the last real values (or a still, upright segment)
            c0[e] = nl ? static_cast<double>(tr->thigh[nl - 1].ax_g) : 1.0;
            c1[e] = nl ? static_cast<double>(tr->thigh[nl - 1].ay_g) : 0.0;
            c2[e] = nl ? static_cast<double>(tr->thigh[nl - 1].gz_dps) : 0.0;
            c3[e] = nl ? static_cast<double>(tr->shank[nl - 1].ax_g) : 1.0;
            c4[e] = nl ? static_cast<double>(tr->shank[nl - 1].ay_g) : 0.0;
            c5[e] = nl ? static_cast<double>(tr->shank[nl - 1].gz_dps) : 0.0;
          } else {  // the previous sample's slot (the last of the previous chunk when j == 0)
            const std::size_t q = (j > 0 ? j - 1 : Chunk::kSamples - 1) * W + l;
            c0[e] = c0[q];
            c1[e] = c1[q];
            c2[e] = c2[q];
            c3[e] = c3[q];
            c4[e] = c4[q];
            c5[e] = c5[q];
          }
        }
      }
    }
    // Clean (file comment), all lanes at once: x − x is 0 for a finite x and NaN otherwise; the
    // times increase without a gap. The padding is clean by construction.
    LaneI bad = LaneI{};
    for (std::size_t s = 0; s < m; ++s) {
      const LaneD& t = ch_.t[s];
      const LaneD z = (t - t) + (ch_.tax[s] - ch_.tax[s]) + (ch_.tay[s] - ch_.tay[s]) + (ch_.tgz[s] - ch_.tgz[s]) +
                      (ch_.sax[s] - ch_.sax[s]) + (ch_.say[s] - ch_.say[s]) + (ch_.sgz[s] - ch_.sgz[s]);
      bad |= ~(z == 0.0);
      if (k0 + s > 0) bad |= ~(t > prev_t_) | (t - prev_t_ > max_gap_s_);
      prev_t_ = t;
    }
    if (any(bad)) {
      for (std::size_t l = 0; l < W; ++l) dirty_ |= bad[l] ? 1u << l : 0u;
    }
  }

  void store(std::span<const BatchTrial<Scalar>* const> trials, std::span<const BatchOutput<Scalar>* const> outs,
             std::size_t k0, std::size_t m) const noexcept {
    for (std::size_t l = 0; l < trials.size() && l < W; ++l) {
      const std::size_t n = trials[l]->t_s.size();
      if (k0 >= n) continue;
      const std::size_t e = std::min(m, n - k0);
      const BatchOutput<Scalar>& o = *outs[l];
      auto put = [&](std::span<Scalar> dst, const LaneVector<LaneD>& src) {
        if (dst.empty()) return;
        const double* s = reinterpret_cast<const double*>(src.data()) + l;
        for (std::size_t j = 0; j < e; ++j) dst[k0 + j] = static_cast<Scalar>(s[j * W]);
      };
      put(o.knee_deg, ch_.knee);
      put(o.knee_vel_dps, ch_.vel);
      put(o.thigh_tilt_deg, ch_.thigh_tilt);
      put(o.shank_tilt_deg, ch_.shank_tilt);
      if (!o.flags.empty()) {
        const auto* f = reinterpret_cast<const LaneIElem*>(ch_.flags.data()) + l;
        for (std::size_t j = 0; j < e; ++j) o.flags[k0 + j] = static_cast<std::uint32_t>(f[j * W]);
      }
    }
  }

  LaneSegment<N, R, W> thigh_, shank_;
  double thigh_null_, shank_null_, nominal_dt_s_, max_gap_s_;
  bool velocity_lowpass_;
  std::uint32_t dirty_{0};
  alignas(kLaneAlign) LaneD prev_t_{};
  LaneSos velocity_filter_;
  Chunk ch_{};
};

template <class Scalar, class... Extra>
void run_scalar(Method m, const KneeParams& p, double rate_hz, const BatchTrial<Scalar>& tr,
                const BatchOutput<Scalar>& o, const Extra&... extra) {
  KneeParams q = p;
  if (tr.thigh_previous_null_dps) q.thigh.previous_null_dps = *tr.thigh_previous_null_dps;
  if (tr.shank_previous_null_dps) q.shank.previous_null_dps = *tr.shank_previous_null_dps;
  AnyKneeEstimator<Scalar> e(m, q, rate_hz, extra...);
  for (std::size_t k = 0; k < tr.t_s.size(); ++k) {
    const KneeOutput<Scalar> r = e.update(tr.sample(k));
    if (!o.knee_deg.empty()) o.knee_deg[k] = r.knee_deg;
    if (!o.knee_vel_dps.empty()) o.knee_vel_dps[k] = r.knee_vel_dps;
    if (!o.flags.empty()) o.flags[k] = r.flags;
    if (!o.thigh_tilt_deg.empty()) o.thigh_tilt_deg[k] = r.thigh.tilt_deg;
    if (!o.shank_tilt_deg.empty()) o.shank_tilt_deg[k] = r.shank.tilt_deg;
  }
}

/// Runs the trials in groups of W through `lanes`; appends to `dirty` the positions of those that
/// were not clean.
template <class Scalar, class Lanes>
void run_groups(Lanes& lanes, std::span<const BatchTrial<Scalar>* const> trials,
                std::span<const BatchOutput<Scalar>* const> outs, std::vector<std::size_t>& dirty) {
  constexpr std::size_t W = Lanes::kWidth;
  for (std::size_t g = 0; g < trials.size(); g += W) {
    const std::size_t w = std::min(W, trials.size() - g);
    const std::uint32_t d = lanes.run(trials.subspan(g, w), outs.subspan(g, w));
    for (std::size_t l = 0; l < w; ++l) {
      if (d & (1u << l)) dirty.push_back(g + l);
    }
  }
}

#if GYROGONIO_BATCH_DISPATCH
/// run_groups at 4 lanes, generated for AVX2: `flatten` inlines every call made here (recursively)
/// so that the whole lane loop is compiled for AVX2 inside a build whose baseline is SSE2. Without
/// FMA: no a·b + c is contracted, so each lane computes exactly what the 2-lane and the scalar code
/// compute. Only called where the CPU has AVX2 (batch_lane_width). The lanes are built outside (their
/// parameter checks need no AVX2 and would only grow this function).
template <class Scalar, class Lanes>
[[gnu::target("avx2"), gnu::flatten]] void run_groups_avx2(Lanes& lanes,
                                                          std::span<const BatchTrial<Scalar>* const> trials,
                                                          std::span<const BatchOutput<Scalar>* const> outs,
                                                          std::vector<std::size_t>& dirty) {
  run_groups<Scalar>(lanes, trials, outs, dirty);
}
#endif

/// The lanes of W trials for method <N, R>, run over every group (AVX2 code where W is 4 in a
/// portable build).
template <class Scalar, LaneNuller N, LaneResetter R, std::size_t W = kBatchLanes>
void run_lanes(const KneeParams& p, double rate_hz, std::span<const BatchTrial<Scalar>* const> trials,
               std::span<const BatchOutput<Scalar>* const> outs, std::vector<std::size_t>& dirty) {
  LaneKnee<Scalar, N, R, W> lanes(p, rate_hz);
#if GYROGONIO_BATCH_DISPATCH
  if constexpr (W == 4) {
    run_groups_avx2<Scalar>(lanes, trials, outs, dirty);
    return;
  }
#endif
  run_groups<Scalar>(lanes, trials, outs, dirty);
}

}  // namespace detail::batch

/// Which lanes estimate_batch runs. kBest: the widest this build can use on this CPU (in a portable
/// x86-64 build, 4 AVX2 lanes where the CPU has AVX2, else the baseline); kBaseline: the lanes of the
/// build's own target (kBatchLanes), e.g. to compare the two (the results are the same bytes).
enum class BatchIsa { kBest, kBaseline };

/// The number of lanes estimate_batch runs with `isa` on this CPU.
inline std::size_t batch_lane_width(BatchIsa isa = BatchIsa::kBest) noexcept {
#if GYROGONIO_BATCH_DISPATCH
  if (isa == BatchIsa::kBest && __builtin_cpu_supports("avx2")) return 4;
#else
  (void)isa;
#endif
  return kBatchLanes;
}

/// True for the methods the lanes carry (every row of the method table whose null and reset
/// policies have a lane form: A–F); any other runs on the scalar path.
inline bool batch_lanes_support(Method m) noexcept {
  return visit_method(m, [](auto tag) { return detail::batch::has_lanes<MethodRow<decltype(tag)::value>>; });
}

/// Estimates every trial with method `m` (all at `sample_rate_hz`, with the same parameters except
/// each trial's optional stored nulls), writing each trial's results to the matching output.
/// Clean trials of methods A–F run batch_lane_width(isa) at a time in lock-step; the others, and
/// every other method, run on the scalar path. `extra` (AccelOnlyParams, then any further parameters) is passed
/// on to AnyKneeEstimator for those methods. Results equal AnyKneeEstimator<Scalar>(m, p, rate,
/// extra...) fed each trial's samples in order, within kBatchToleranceDeg (bit-identical without FP
/// contraction) and with identical flags. Throws std::invalid_argument for bad parameters or
/// mismatched lengths. Independent calls may run concurrently (no shared state).
template <class Scalar, class... Extra>
BatchStats estimate_batch(BatchIsa isa, Method m, const KneeParams& p, double sample_rate_hz,
                          std::span<const BatchTrial<Scalar>> trials, std::span<const BatchOutput<Scalar>> outputs,
                          const Extra&... extra) {
  static_assert(std::is_floating_point_v<Scalar>, "estimate_batch needs a floating-point Scalar");
  using namespace detail::batch;
  if (trials.size() != outputs.size()) {
    throw std::invalid_argument("estimate_batch: " + std::to_string(trials.size()) + " trials but " +
                                std::to_string(outputs.size()) + " outputs");
  }
  p.validate(sample_rate_hz);
  if (!batch_lanes_support(m)) (void)AnyKneeEstimator<Scalar>(m, p, sample_rate_hz, extra...);  // validates
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const auto& tr = trials[i];
    const auto& o = outputs[i];
    const std::size_t n = tr.t_s.size();
    auto ok = [n](std::size_t s) { return s == 0 || s == n; };
    if (tr.thigh.size() != n || tr.shank.size() != n || !ok(o.knee_deg.size()) || !ok(o.knee_vel_dps.size()) ||
        !ok(o.flags.size()) || !ok(o.thigh_tilt_deg.size()) || !ok(o.shank_tilt_deg.size())) {
      throw std::invalid_argument("estimate_batch: trial " + std::to_string(i) + " has " + std::to_string(n) +
                                  " times but columns or outputs of another length");
    }
  }
  BatchStats stats;
  stats.lane_width = batch_lane_width(isa);
  std::vector<std::size_t> clean;  // until the lanes find otherwise (checked as they load)
  for (std::size_t i = 0; i < trials.size(); ++i) {
    if (batch_lanes_support(m) && trials[i].t_s.size() > 0) {
      clean.push_back(i);
    } else {
      run_scalar(m, p, sample_rate_hz, trials[i], outputs[i], extra...);
      ++stats.scalar_trials;
    }
  }
  // Longest first, so that the trials sharing lanes have similar lengths (little padding).
  std::stable_sort(clean.begin(), clean.end(),
                   [&](std::size_t a, std::size_t b) { return trials[a].t_s.size() > trials[b].t_s.size(); });
  std::vector<const BatchTrial<Scalar>*> tp;
  std::vector<const BatchOutput<Scalar>*> op;
  for (std::size_t i : clean) {
    tp.push_back(&trials[i]);
    op.push_back(&outputs[i]);
  }
  const std::span<const BatchTrial<Scalar>* const> ts(tp);
  const std::span<const BatchOutput<Scalar>* const> os(op);
  std::vector<std::size_t> dirty;
  if (!tp.empty()) {
    visit_method(m, [&](auto tag) {
      using Row = MethodRow<decltype(tag)::value>;
      if constexpr (has_lanes<Row>) {
#if GYROGONIO_BATCH_DISPATCH
        if (stats.lane_width == 4) {
          run_lanes<Scalar, typename Row::nuller, typename Row::resetter, 4>(p, sample_rate_hz, ts, os, dirty);
          return;
        }
#endif
        run_lanes<Scalar, typename Row::nuller, typename Row::resetter>(p, sample_rate_hz, ts, os, dirty);
      }
    });
  }
  for (std::size_t j : dirty) run_scalar(m, p, sample_rate_hz, *tp[j], *op[j], extra...);
  stats.lane_trials = tp.size() - dirty.size();
  stats.scalar_trials += dirty.size();
  return stats;
}

/// estimate_batch with the widest lanes this CPU runs (BatchIsa::kBest).
template <class Scalar, class... Extra>
BatchStats estimate_batch(Method m, const KneeParams& p, double sample_rate_hz,
                          std::span<const BatchTrial<Scalar>> trials, std::span<const BatchOutput<Scalar>> outputs,
                          const Extra&... extra) {
  return estimate_batch<Scalar>(BatchIsa::kBest, m, p, sample_rate_hz, trials, outputs, extra...);
}

}  // namespace gyrogonio
