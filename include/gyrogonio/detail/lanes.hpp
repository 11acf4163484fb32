// SPDX-License-Identifier: MIT
#pragma once
/// @file detail/lanes.hpp
/// The vector primitives of the lock-step batch path (batch.hpp): lanes of doubles (GCC/Clang vector
/// extensions), their masks, the lane-wise Butterworth and history, and the lane forms of the policies
/// that do nothing per sample. Each policy's lane form (the `Lanes` member template of nuller.hpp and
/// resetter.hpp) is written with these, so batch.hpp never names a concrete policy. Not part of the
/// public API.

#include "gyrogonio/butterworth.hpp"
#include "gyrogonio/params.hpp"
#include "gyrogonio/tilt.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>
#include <vector>

#if defined(__GNUC__)  // GCC and Clang: the vector extensions the lanes are written in
#define GYROGONIO_HAS_LANES 1
#else
#define GYROGONIO_HAS_LANES 0
#endif

namespace gyrogonio {

/// Number of trials one group of lanes carries in the build's own target (batch.hpp may run 4 AVX2
/// lanes instead where the CPU has them: batch_lane_width): as many doubles as the widest vector unit the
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

/// 1 where batch.hpp also carries 4 AVX2 lanes chosen at run time: an x86-64 build whose own lanes
/// are 2 (no -mavx), with GCC or Clang, unless GYROGONIO_NO_BATCH_DISPATCH is defined.
#if GYROGONIO_HAS_LANES && defined(__x86_64__) && !defined(__AVX__) && !defined(GYROGONIO_BATCH_LANES) && \
    !defined(GYROGONIO_NO_BATCH_DISPATCH)
#define GYROGONIO_BATCH_DISPATCH 1
#else
#define GYROGONIO_BATCH_DISPATCH 0
#endif

#if GYROGONIO_HAS_LANES
namespace detail::batch {

/// The lane types of a group of W trials (W = 2, 4 or 8 doubles: SSE2, AVX, AVX-512). The batch path
/// is written for any W so that one portable build can carry both its baseline width and, where the
/// CPU has AVX2, a wider one chosen at run time (batch.hpp). A policy's `Lanes<W>` takes its names
/// from here.
template <std::size_t W>
struct LaneVectors;  // W doubles and W floats, spelled per width: GCC 12 drops a vector_size that depends on W
template <>
struct LaneVectors<2> {
  using D = double __attribute__((vector_size(16)));
  using F = float __attribute__((vector_size(8)));
};
template <>
struct LaneVectors<4> {
  using D = double __attribute__((vector_size(32)));
  using F = float __attribute__((vector_size(16)));
};
template <>
struct LaneVectors<8> {
  using D = double __attribute__((vector_size(64)));
  using F = float __attribute__((vector_size(32)));
};
template <std::size_t W>
struct LaneTypes {
  static constexpr std::size_t kLanes = W;
  using LaneD = typename LaneVectors<W>::D;
  using LaneF = typename LaneVectors<W>::F;
  using LaneI = decltype(LaneD{} < LaneD{});  // 64-bit lane masks: all ones or zero
  using LaneIElem = std::remove_cvref_t<decltype(LaneI{}[0])>;
};

/// Every object and buffer holding lanes is aligned to this: code compiled for AVX2 inside a build
/// that is not (batch.hpp's dispatch) moves 32-byte lanes with aligned loads, while GCC gives such a
/// vector type only 16-byte alignment outside an AVX build (so std::allocator would not align it).
inline constexpr std::size_t kLaneAlign = 64;

/// std::allocator with kLaneAlign alignment, for the lanes' buffers.
template <class T>
struct LaneAllocator {
  using value_type = T;
  LaneAllocator() = default;
  template <class U>
  LaneAllocator(const LaneAllocator<U>&) noexcept {}  // NOLINT: rebinding converts implicitly
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{kLaneAlign}));
  }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t{kLaneAlign}); }
  template <class U>
  bool operator==(const LaneAllocator<U>&) const noexcept {
    return true;
  }
};
template <class T>
using LaneVector = std::vector<T, LaneAllocator<T>>;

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

/// Sets `flag` in the lanes of `flags` where `mask` is set (by reference: a wide vector's by-value ABI
/// depends on the target).
template <class M>
[[gnu::always_inline]] inline void set_flag_where(M& flags, const M& mask, std::uint32_t flag) noexcept {
  flags |= mask & static_cast<std::remove_cvref_t<decltype(mask[0])>>(flag);
}

/// Number of lanes of a lane vector.
template <class V>
inline constexpr std::size_t lanes_of = sizeof(V) / sizeof(double);

template <class V>
[[gnu::noinline]] inline void wrap_slow(V& a) noexcept {
  for (std::size_t l = 0; l < lanes_of<V>; ++l) a[l] = wrap_deg(a[l]);
}

/// wrap_deg lane-wise: the in-range lanes are returned unchanged (as the scalar function does) and
/// the rare others go through the scalar function itself.
template <class V>
[[gnu::always_inline]] inline void wrap_lanes(V& a) noexcept {
  const auto out = (a < -180.0) | (a >= 180.0);
  if (__builtin_expect(any(out), 0)) wrap_slow(a);
}

/// The value the scalar path would produce after rounding through Scalar (identity for double).
template <class Scalar, class V>
[[gnu::always_inline]] inline void round_through(V& v) noexcept {
  if constexpr (std::is_same_v<Scalar, float>) {
    using LaneF = typename LaneTypes<lanes_of<V>>::LaneF;
    const LaneF f = __builtin_convertvector(v, LaneF);
    v = __builtin_convertvector(f, V);
  }
}

/// SosFilter<double> over lanes: the same DF2T recursion, in the same order.
template <std::size_t W>
class alignas(kLaneAlign) LaneSos {
 public:
  using LaneD = typename LaneTypes<W>::LaneD;
  LaneSos() = default;
  explicit LaneSos(const Sos& sos) : sos_(sos), zi_(sosfilt_zi(sos)) {}
  void reset(const LaneD& x0) noexcept {
    for (std::size_t i = 0; i < state_.size(); ++i) {
      state_[i][0] = zi_[i][0] * x0;
      state_[i][1] = zi_[i][1] * x0;
    }
  }
  [[gnu::always_inline]] void update(LaneD& v) noexcept { sos_df2t_step(sos_, state_, v); }
  int sections() const noexcept { return sos_.n_sections; }

 private:
  alignas(kLaneAlign) std::array<std::array<LaneD, 2>, 4> state_{};
  Sos sos_{};
  std::array<std::array<double, 2>, 4> zi_{};
};

/// A history shared by all lanes: one head, one fill count (lanes run in step).
template <std::size_t W>
class LaneRing {
 public:
  using LaneD = typename LaneTypes<W>::LaneD;
  LaneRing() = default;
  explicit LaneRing(std::size_t capacity) : buf_(capacity == 0 ? 1 : capacity) {}
  [[gnu::always_inline]] void push(const LaneD& v) noexcept {
    head_ = head_ + 1 == buf_.size() ? 0 : head_ + 1;
    buf_[head_] = v;
    if (size_ < buf_.size()) ++size_;
  }
  std::size_t index(std::size_t i) const noexcept { return head_ >= i ? head_ - i : head_ + buf_.size() - i; }
  const LaneD& back(std::size_t i) const noexcept { return buf_[index(i)]; }
  std::size_t size() const noexcept { return size_; }
  LaneVector<LaneD>& data() noexcept { return buf_; }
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
  LaneVector<LaneD> buf_ = LaneVector<LaneD>(1);
  std::size_t head_{0};
  std::size_t size_{0};
};

/// The base of a policy's own lane form `Lanes<W>` (AutoNuller's, AutoResetter's): the alignment every
/// lane form needs (see kLaneAlign) and the two lane types it declares its members with, which it
/// brings in by one `using typename LaneForm<W>::LaneD, typename LaneForm<W>::LaneI;`.
template <std::size_t W>
struct alignas(kLaneAlign) LaneForm {
  using LaneD = typename LaneTypes<W>::LaneD;
  using LaneI = typename LaneTypes<W>::LaneI;
};

/// Where a lane form that keeps no window takes its null from, for the whole trial.
enum class FixedNull : std::uint8_t {
  kStored,       ///< each lane's stored (previous-day) null: PreviousDayNuller
  kStartOfTrial  ///< the start-of-trial mean: StartOfTrialNuller
};

/// The lane form (concept LaneNuller) of a nuller that never re-estimates its null: push and check
/// do nothing. PreviousDayNuller's and StartOfTrialNuller's `Lanes<W>` are this.
template <std::size_t W, FixedNull From>
class alignas(kLaneAlign) FixedNullLanes {
 public:
  using LaneD = typename LaneTypes<W>::LaneD;
  using LaneI = typename LaneTypes<W>::LaneI;
  FixedNullLanes(const SegmentParams&, const SegmentCoefficients&) noexcept {}
  static void initial_null(const LaneD& start_mean_dps, const LaneD& stored_dps, LaneD& null_dps) noexcept {
    null_dps = From == FixedNull::kStored ? stored_dps : start_mean_dps;
  }
  void push(const LaneD&, const LaneD&) noexcept {}
  void check(LaneD&, LaneI&) noexcept {}
  void reset() noexcept {}
};

/// The lane form (concept LaneResetter) of a resetter that never resets: NoResetter's `Lanes<W>`.
template <std::size_t W>
class alignas(kLaneAlign) NoResetLanes {
 public:
  using LaneD = typename LaneTypes<W>::LaneD;
  using LaneI = typename LaneTypes<W>::LaneI;
  NoResetLanes(const SegmentParams&, const SegmentCoefficients&) noexcept {}
  void push(const LaneD&, const LaneD&, bool) noexcept {}
  void check(std::size_t, LaneD&, LaneD&, LaneI&) noexcept {}
  void reset() noexcept {}
};

}  // namespace detail::batch
#endif  // GYROGONIO_HAS_LANES
}  // namespace gyrogonio
