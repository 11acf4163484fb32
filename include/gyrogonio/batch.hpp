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

#include "gyrogonio/butterworth.hpp"
#include "gyrogonio/fast_math.hpp"
#include "gyrogonio/knee.hpp"
#include "gyrogonio/methods.hpp"
#include "gyrogonio/nuller.hpp"
#include "gyrogonio/params.hpp"
#include "gyrogonio/resetter.hpp"
#include "gyrogonio/sample.hpp"
#include "gyrogonio/tilt.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <numeric>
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

/// Number of trials one group of lanes carries: as many doubles as the widest vector unit the
/// headers are compiled for holds, at least 2 (more would spill registers: measured in bench/),
/// or GYROGONIO_BATCH_LANES (2, 4 or 8).
#if defined(GYROGONIO_BATCH_LANES)
inline constexpr std::size_t kBatchLanes = GYROGONIO_BATCH_LANES;
#elif defined(__AVX512F__)
inline constexpr std::size_t kBatchLanes = 8;
#elif defined(__AVX__)
inline constexpr std::size_t kBatchLanes = 4;
#else
inline constexpr std::size_t kBatchLanes = 2;
#endif
static_assert(kBatchLanes == 2 || kBatchLanes == 4 || kBatchLanes == 8, "GYROGONIO_BATCH_LANES: 2, 4 or 8");

/// One trial to estimate: columns of equal length (the layout of an in-memory trial).
template <class Scalar>
struct BatchTrial {
  std::span<const double> t_s;
  std::span<const ClusterSample<Scalar>> thigh;
  std::span<const ClusterSample<Scalar>> shank;
  /// Methods A and D: this trial's stored nulls; unset = KneeParams::{thigh,shank}.previous_null_dps.
  std::optional<double> thigh_previous_null_dps{};
  std::optional<double> shank_previous_null_dps{};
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

/// How many trials went through the lanes and how many through the scalar path.
struct BatchStats {
  std::size_t lane_trials{0};
  std::size_t scalar_trials{0};
};

namespace detail::batch {

using LaneD = double __attribute__((vector_size(kBatchLanes * sizeof(double))));
using LaneF = float __attribute__((vector_size(kBatchLanes * sizeof(float))));
using LaneI = decltype(LaneD{} < LaneD{});  // 64-bit lane masks: all ones or zero
using LaneIElem = std::remove_cvref_t<decltype(LaneI{}[0])>;
/// True if any lane of the mask is set: shuffle-and-or folds, no per-lane extraction.
template <class M>  // a template so that only the branch for this width is instantiated
[[gnu::always_inline]] inline bool any(const M& m) noexcept {
  if constexpr (sizeof(M) / sizeof(m[0]) == 8) {
    const M a = m | __builtin_shufflevector(m, m, 4, 5, 6, 7, 0, 1, 2, 3);
    const M b = a | __builtin_shufflevector(a, a, 2, 3, 0, 1, 6, 7, 4, 5);
    return (b[0] | b[1]) != 0;
  } else if constexpr (sizeof(M) / sizeof(m[0]) == 4) {
    const M a = m | __builtin_shufflevector(m, m, 2, 3, 0, 1);
    return (a[0] | a[1]) != 0;
  } else {
    return (m[0] | m[1]) != 0;
  }
}

[[gnu::noinline]] inline void wrap_slow(LaneD& a) noexcept {
  for (std::size_t l = 0; l < kBatchLanes; ++l) a[l] = wrap_deg(a[l]);
}

/// wrap_deg lane-wise: the in-range lanes are returned unchanged (as the scalar function does) and
/// the rare others go through the scalar function itself.
[[gnu::always_inline]] inline void wrap_lanes(LaneD& a) noexcept {
  const LaneI out = (a < -180.0) | (a >= 180.0);
  if (__builtin_expect(any(out), 0)) wrap_slow(a);
}

/// The value the scalar path would produce after rounding through Scalar (identity for double).
template <class Scalar>
inline void round_through(LaneD& v) noexcept {
  if constexpr (std::is_same_v<Scalar, float>) {
    const LaneF f = __builtin_convertvector(v, LaneF);
    v = __builtin_convertvector(f, LaneD);
  }
}

/// SosFilter<double> over lanes: the same DF2T recursion, in the same order.
class LaneSos {
 public:
  LaneSos() = default;
  explicit LaneSos(const Sos& sos) : sos_(sos), zi_(sosfilt_zi(sos)) {}
  void reset(const LaneD& x0) noexcept {
    for (std::size_t i = 0; i < state_.size(); ++i) {
      state_[i][0] = zi_[i][0] * x0;
      state_[i][1] = zi_[i][1] * x0;
    }
  }
  [[gnu::always_inline]] void update(LaneD& v) noexcept {
    for (int i = 0; i < sos_.n_sections; ++i) {
      const auto si = static_cast<std::size_t>(i);
      const Biquad& s = sos_.sections[si];
      auto& z = state_[si];
      const LaneD y = s.b0 * v + z[0];
      z[0] = s.b1 * v - s.a1 * y + z[1];
      z[1] = s.b2 * v - s.a2 * y;
      v = y;
    }
  }
  int sections() const noexcept { return sos_.n_sections; }

 private:
  Sos sos_{};
  std::array<std::array<double, 2>, 4> zi_{};
  std::array<std::array<LaneD, 2>, 4> state_{};
};

/// A history shared by all lanes: one head, one fill count (lanes run in step).
class LaneRing {
 public:
  LaneRing() = default;
  explicit LaneRing(std::size_t capacity) : buf_(capacity == 0 ? 1 : capacity) {}
  void push(const LaneD& v) noexcept {
    head_ = head_ + 1 == buf_.size() ? 0 : head_ + 1;
    buf_[head_] = v;
    if (size_ < buf_.size()) ++size_;
  }
  std::size_t index(std::size_t i) const noexcept { return head_ >= i ? head_ - i : head_ + buf_.size() - i; }
  const LaneD& back(std::size_t i) const noexcept { return buf_[index(i)]; }
  std::size_t size() const noexcept { return size_; }
  std::vector<LaneD>& data() noexcept { return buf_; }
  /// f(back(0)), f(back(1)), ..., f(back(n − 1)) in that order, n <= capacity.
  template <class F>
  [[gnu::always_inline]] void for_newest(std::size_t n, F&& f) const noexcept {
    const LaneD* b = buf_.data();
    const std::size_t first = std::min(n, head_ + 1);
    for (std::size_t i = 0; i < first; ++i) f(b[head_ - i]);
    for (std::size_t i = first; i < n; ++i) f(b[head_ + buf_.size() - i]);
  }
  void clear() noexcept { size_ = 0; }

 private:
  std::vector<LaneD> buf_{LaneD{}};
  std::size_t head_{0};
  std::size_t size_{0};
};

/// One sample's outputs of a segment, lane-wise.
struct LaneOut {
  LaneD tilt, rate, null_dps, reset_deg;
  LaneI flags;
};

/// SegmentEstimator<Scalar, Nuller, Resetter>::update on clean samples, for kBatchLanes trials.
template <class Nuller, class Resetter>
class LaneSegment {
  static constexpr bool kPreviousDay = std::is_same_v<Nuller, PreviousDayNuller>;
  static constexpr bool kAutoNull = std::is_same_v<Nuller, AutoNuller>;
  static constexpr bool kAutoReset = std::is_same_v<Resetter, AutoResetter>;
  static_assert(kPreviousDay || kAutoNull || std::is_same_v<Nuller, StartOfTrialNuller>,
                "the batch path knows the three nullers of nuller.hpp");
  static_assert(kAutoReset || std::is_same_v<Resetter, NoResetter>,
                "the batch path knows the two resetters of resetter.hpp");

 public:
  LaneSegment(const SegmentParams& p, double rate_hz, const char* name)
      : p_(p), c_(p, rate_hz, name), null_window_(static_cast<std::size_t>(c_.null_samples)),
        reset_window_(static_cast<std::size_t>(c_.reset_samples)),
        gd_(static_cast<std::size_t>(c_.group_delay_samples)), acc_(kAutoNull ? null_window_ : 1),
        gyro_(kAutoNull ? null_window_ : 1), gyro_tilt_(kAutoReset ? reset_window_ + gd_ : 1),
        acc_lp_(kAutoReset ? reset_window_ : 1), filter_(c_.accel_filter),
        gyro_range_finite_(std::isfinite(p.gyro_range_dps)), accel_range_finite_(std::isfinite(p.accel_range_g)) {}

  /// Back to initialising, with each lane's stored null (used by methods A and D only).
  void reset(const LaneD& previous_null_dps) noexcept {
    stored_null_ = previous_null_dps;
    k_ = init_count_ = since_init_ = 0;
    acc_sum_ = gyro_sum_ = tilt_ = LaneD{};
    null_ = kPreviousDay ? stored_null_ : LaneD{};
    acc_.clear();
    gyro_.clear();
    gyro_tilt_.clear();
    acc_lp_.clear();
  }

  [[gnu::always_inline]] void step(const LaneD& t, const LaneD& ax, const LaneD& ay, const LaneD& gz,
                                   LaneOut& o) noexcept {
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
      for (std::size_t l = 0; l < kBatchLanes; ++l) a[l] = std::atan2(my[l], ax[l]);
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
      ++init_count_;
      const double n = static_cast<double>(init_count_);
      tilt_ = acc_sum_ / n;
      null_ = kPreviousDay ? stored_null_ : gyro_sum_ / n;
      rate = gz - null_;
    } else {
      rate = gz - null_;
      tilt_ += rate * dt;  // eq. (4)
      check_now = since_init_ % c_.check_samples == 0;
      ++since_init_;
    }
    ++k_;

    if constexpr (kAutoNull) {
      acc_.push(a);
      gyro_.push(gz);
    }
    if constexpr (kAutoReset) {
      gyro_tilt_.push(tilt_);
      if (first) filter_.reset(a);
      LaneD lp = a;
      filter_.update(lp);
      acc_lp_.push(lp);
    }

    LaneD correction = LaneD{};
    if (check_now) {
      if constexpr (kAutoNull) check_null(flags);
      if constexpr (kAutoReset) check_reset(flags, correction);
    }
    o.tilt = tilt_;
    o.rate = rate;
    o.null_dps = null_;
    o.reset_deg = correction;
    o.flags = flags;
  }

 private:
  // AutoNuller::check, eqs. (6)–(7): two-pass SD, summed newest to oldest as the scalar path does.
  void check_null(LaneI& flags) noexcept {
    if (acc_.size() < null_window_) return;
    const double n = static_cast<double>(null_window_);
    LaneD mean = LaneD{};
    acc_.for_newest(null_window_, [&](const LaneD& v) { mean += v; });
    mean /= n;
    LaneD ss = LaneD{};
    acc_.for_newest(null_window_, [&](const LaneD& v) {
      const LaneD d = v - mean;
      ss += d * d;
    });
    LaneD sd = ss / n;
    for (std::size_t l = 0; l < kBatchLanes; ++l) sd[l] = std::sqrt(sd[l]);
    const LaneI still = sd < p_.still_sigma_deg;
    if (!any(still)) return;
    LaneD g = LaneD{};
    gyro_.for_newest(null_window_, [&](const LaneD& v) { g += v; });
    null_ = still ? g / n : null_;
    flags |= still & static_cast<LaneIElem>(kNullUpdated);
  }

  // AutoResetter::check and apply, eqs. (8)–(9).
  void check_reset(LaneI& flags, LaneD& correction) noexcept {
    if (acc_lp_.size() < reset_window_ || k_ < reset_window_ + gd_) return;
    // wrap_deg leaves in-range differences unchanged: sum them straight, and only if some lane
    // had one out of range sum again with the scalar wrap (identical values either way).
    LaneD sum = LaneD{};
    LaneI out = LaneI{};
    for (std::size_t i = 0; i < reset_window_; ++i) {
      const LaneD d = gyro_tilt_.back(i + gd_) - acc_lp_.back(i);
      out |= (d < -180.0) | (d >= 180.0);
      sum += d;
    }
    if (__builtin_expect(any(out), 0)) {
      sum = LaneD{};
      for (std::size_t i = 0; i < reset_window_; ++i) {
        LaneD d = gyro_tilt_.back(i + gd_) - acc_lp_.back(i);
        wrap_slow(d);
        sum += d;
      }
    }
    const LaneD mean = sum / static_cast<double>(reset_window_);
    const LaneD amean = mean < 0.0 ? -mean : mean;
    const LaneI applied = amean > p_.reset_threshold_deg;
    if (!any(applied)) return;
    correction = applied ? mean : LaneD{};
    tilt_ = applied ? tilt_ - correction : tilt_;
    flags |= applied & static_cast<LaneIElem>(kResetApplied);
    if (p_.reset_rule == ResetRule::kLiteral) return;
    // x − 0 is x exactly, so the lanes without a reset keep their history bit for bit.
    for (LaneD& v : gyro_tilt_.data()) v -= correction;
  }

  SegmentParams p_;
  SegmentCoefficients c_;
  std::size_t null_window_, reset_window_, gd_;
  LaneRing acc_, gyro_, gyro_tilt_, acc_lp_;
  LaneSos filter_;
  bool gyro_range_finite_, accel_range_finite_;  // |x| >= inf never holds: skip the compares
  std::size_t k_{0};
  long init_count_{0}, since_init_{0};
  LaneD t_prev_{}, acc_prev_{}, acc_sum_{}, gyro_sum_{}, tilt_{}, null_{}, stored_null_{};
};

/// Input columns and output columns of one chunk of samples, lane-major per sample.
struct Chunk {
  static constexpr std::size_t kSamples = 64;  // 12 columns x 64 x 64 B = 48 KB: stays in L1/L2
  std::vector<LaneD> t, tax, tay, tgz, sax, say, sgz;
  std::vector<LaneD> knee, vel, thigh_tilt, shank_tilt;
  std::vector<LaneI> flags;
  Chunk()
      : t(kSamples), tax(kSamples), tay(kSamples), tgz(kSamples), sax(kSamples), say(kSamples), sgz(kSamples),
        knee(kSamples), vel(kSamples), thigh_tilt(kSamples), shank_tilt(kSamples), flags(kSamples) {}
};

/// Methods A–F on kBatchLanes clean trials at a time.
template <class Scalar, class Nuller, class Resetter>
class LaneKnee {
 public:
  LaneKnee(const KneeParams& p, double rate_hz)
      : thigh_((p.validate(rate_hz), p.thigh), rate_hz, "thigh"), shank_(p.shank, rate_hz, "shank"),
        thigh_null_(p.thigh.previous_null_dps), shank_null_(p.shank.previous_null_dps),
        nominal_dt_s_(1.0 / rate_hz), max_gap_s_(std::min(p.thigh.max_gap_s, p.shank.max_gap_s)),
        velocity_lowpass_(p.velocity_lowpass_hz > 0.0),
        velocity_filter_(velocity_lowpass_ ? LaneSos(butterworth_lowpass(2, p.velocity_lowpass_hz, rate_hz))
                                           : LaneSos{}) {}

  /// Estimates up to kBatchLanes trials, each written to its output. Returns a bit per lane whose
  /// trial turned out not to be clean (the file comment): its output must be recomputed by the scalar path.
  /// Lanes never mix, so such a lane's values do not reach the others.
  std::uint32_t run(std::span<const BatchTrial<Scalar>* const> trials,
                    std::span<const BatchOutput<Scalar>* const> outs) {
    dirty_ = 0;
    std::size_t n_max = 0;
    LaneD tn{}, sn{};
    for (std::size_t l = 0; l < kBatchLanes; ++l) {
      const BatchTrial<Scalar>* tr = l < trials.size() ? trials[l] : nullptr;
      n_max = std::max(n_max, tr ? tr->t_s.size() : std::size_t{0});
      tn[l] = tr && tr->thigh_previous_null_dps ? *tr->thigh_previous_null_dps : thigh_null_;
      sn[l] = tr && tr->shank_previous_null_dps ? *tr->shank_previous_null_dps : shank_null_;
    }
    thigh_.reset(tn);
    shank_.reset(sn);
    LaneOut th{}, sh{};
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
    // Lane l of sample j is element j * kBatchLanes + l. Stores through double* (a GCC vector
    // aliases its element type) avoid a read-modify-write of the whole vector per element.
    constexpr std::size_t W = kBatchLanes;
    auto col = [](std::vector<LaneD>& v) { return reinterpret_cast<double*>(v.data()); };
    double* const ct = col(ch_.t);
    double* const c0 = col(ch_.tax);
    double* const c1 = col(ch_.tay);
    double* const c2 = col(ch_.tgz);
    double* const c3 = col(ch_.sax);
    double* const c4 = col(ch_.say);
    double* const c5 = col(ch_.sgz);
    std::array<std::size_t, kBatchLanes> n{};
    std::array<const double*, kBatchLanes> tp{};
    std::array<const ClusterSample<Scalar>*, kBatchLanes> ap{}, bp{};
    std::size_t n_min = ~std::size_t{0};
    for (std::size_t l = 0; l < kBatchLanes; ++l) {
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
      for (std::size_t l = 0; l < kBatchLanes; ++l) put(j * W + l, tp[l][k], ap[l][k], bp[l][k]);
    }
    for (; j < m; ++j) {
      const std::size_t k = k0 + j;
      for (std::size_t l = 0; l < kBatchLanes; ++l) {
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
      for (std::size_t l = 0; l < kBatchLanes; ++l) dirty_ |= bad[l] ? 1u << l : 0u;
    }
  }

  void store(std::span<const BatchTrial<Scalar>* const> trials, std::span<const BatchOutput<Scalar>* const> outs,
             std::size_t k0, std::size_t m) const noexcept {
    for (std::size_t l = 0; l < trials.size() && l < kBatchLanes; ++l) {
      const std::size_t n = trials[l]->t_s.size();
      if (k0 >= n) continue;
      const std::size_t e = std::min(m, n - k0);
      const BatchOutput<Scalar>& o = *outs[l];
      auto put = [&](std::span<Scalar> dst, const std::vector<LaneD>& src) {
        if (dst.empty()) return;
        const double* s = reinterpret_cast<const double*>(src.data()) + l;
        for (std::size_t j = 0; j < e; ++j) dst[k0 + j] = static_cast<Scalar>(s[j * kBatchLanes]);
      };
      put(o.knee_deg, ch_.knee);
      put(o.knee_vel_dps, ch_.vel);
      put(o.thigh_tilt_deg, ch_.thigh_tilt);
      put(o.shank_tilt_deg, ch_.shank_tilt);
      if (!o.flags.empty()) {
        const auto* f = reinterpret_cast<const LaneIElem*>(ch_.flags.data()) + l;
        for (std::size_t j = 0; j < e; ++j) o.flags[k0 + j] = static_cast<std::uint32_t>(f[j * kBatchLanes]);
      }
    }
  }

  LaneSegment<Nuller, Resetter> thigh_, shank_;
  double thigh_null_, shank_null_, nominal_dt_s_, max_gap_s_;
  bool velocity_lowpass_;
  std::uint32_t dirty_{0};
  LaneD prev_t_{};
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
    const KneeOutput<Scalar> r = e.update(tr.t_s[k], tr.thigh[k], tr.shank[k]);
    if (!o.knee_deg.empty()) o.knee_deg[k] = r.knee_deg;
    if (!o.knee_vel_dps.empty()) o.knee_vel_dps[k] = r.knee_vel_dps;
    if (!o.flags.empty()) o.flags[k] = r.flags;
    if (!o.thigh_tilt_deg.empty()) o.thigh_tilt_deg[k] = r.thigh.tilt_deg;
    if (!o.shank_tilt_deg.empty()) o.shank_tilt_deg[k] = r.shank.tilt_deg;
  }
}

/// Runs the trials in groups of kBatchLanes; appends to `dirty` the positions of those that were
/// not clean.
template <class Scalar, class Nuller, class Resetter>
void run_lanes(const KneeParams& p, double rate_hz, std::span<const BatchTrial<Scalar>* const> trials,
               std::span<const BatchOutput<Scalar>* const> outs, std::vector<std::size_t>& dirty) {
  LaneKnee<Scalar, Nuller, Resetter> lanes(p, rate_hz);
  for (std::size_t g = 0; g < trials.size(); g += kBatchLanes) {
    const std::size_t w = std::min(kBatchLanes, trials.size() - g);
    const std::uint32_t d = lanes.run(trials.subspan(g, w), outs.subspan(g, w));
    for (std::size_t l = 0; l < w; ++l) {
      if (d & (1u << l)) dirty.push_back(g + l);
    }
  }
}

}  // namespace detail::batch

/// True for the methods the lanes carry (A–F); any other runs on the scalar path.
inline constexpr bool batch_lanes_support(Method m) noexcept {
  return m == Method::A || m == Method::B || m == Method::C || m == Method::D || m == Method::E || m == Method::F;
}

/// Estimates every trial with method `m` (all at `sample_rate_hz`, with the same parameters except
/// each trial's optional stored nulls), writing each trial's results to the matching output.
/// Clean trials of methods A–F run kBatchLanes at a time in lock-step; the others, and every other
/// method, run on the scalar path. `extra` (AccelOnlyParams, then any further parameters) is passed
/// on to AnyKneeEstimator for those methods. Results equal AnyKneeEstimator<Scalar>(m, p, rate,
/// extra...) fed each trial's samples in order, within kBatchToleranceDeg (bit-identical without FP
/// contraction) and with identical flags. Throws std::invalid_argument for bad parameters or
/// mismatched lengths. Independent calls may run concurrently (no shared state).
template <class Scalar, class... Extra>
BatchStats estimate_batch(Method m, const KneeParams& p, double sample_rate_hz,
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
    const double r = sample_rate_hz;
    switch (m) {
      case Method::A: run_lanes<Scalar, PreviousDayNuller, NoResetter>(p, r, ts, os, dirty); break;
      case Method::B: run_lanes<Scalar, StartOfTrialNuller, NoResetter>(p, r, ts, os, dirty); break;
      case Method::C: run_lanes<Scalar, AutoNuller, NoResetter>(p, r, ts, os, dirty); break;
      case Method::D: run_lanes<Scalar, PreviousDayNuller, AutoResetter>(p, r, ts, os, dirty); break;
      case Method::E: run_lanes<Scalar, StartOfTrialNuller, AutoResetter>(p, r, ts, os, dirty); break;
      case Method::F: run_lanes<Scalar, AutoNuller, AutoResetter>(p, r, ts, os, dirty); break;
      default: break;  // not carried by the lanes: already run above
    }
  }
  for (std::size_t j : dirty) run_scalar(m, p, sample_rate_hz, *tp[j], *op[j], extra...);
  stats.lane_trials = tp.size() - dirty.size();
  stats.scalar_trials += dirty.size();
  return stats;
}

}  // namespace gyrogonio
