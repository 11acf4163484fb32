// SPDX-License-Identifier: MIT
#pragma once
/// @file bridge_core.hpp
/// The transport-independent part of `gyrogonio bridge`: sequence checking, pairing of thigh and
/// shank samples by time stamp, timeouts, health counters and the events derived from the
/// estimator's flags. No LCM here: the transport (lcm_bridge.hpp) decodes messages, hands them to
/// BridgeCore and publishes what BridgeCore hands to its sink. Fixed-capacity storage only, so
/// after construction nothing is allocated per message.
///
/// Handling rules (documented in docs/lcm.md, "Bridge rules"):
///  - seq: a 64-wide window behind the newest seq of each stream. A jump forward counts the
///    skipped numbers as `dropped`, unless it skips more numbers than the time since the newest
///    sample allows (more than 2 × the sample periods elapsed + 16): that is a re-synchronisation of
///    the sender's counter (`resyncs`), not a loss; a seq already in the window is a `duplicate` (discarded); an
///    older seq not yet seen fills its gap (dropped − 1) and is then paired if still in time
///    (`reordered`) or discarded (`late`); a seq older than the window with a newer utime is a
///    sensor restart (the window restarts, nothing counted).
///  - pairing: the oldest thigh and shank samples pair when their utimes differ by at most
///    `pair_tolerance_us`; the pair takes the thigh's utime. When they do not, the older one is
///    discarded as `unpaired` once the other stream has moved `reorder_window_us` beyond it (so a
///    late partner can still arrive). A sample not newer than the last one consumed from its stream
///    is `late`. A full queue discards its oldest sample as `unpaired`.
///  - timeout: a cluster silent for `timeout_s` of host time (or never heard while the other is)
///    is timed out: TIMEOUT event, state TIMEOUT. When it sends again: RESUMED, and the estimator
///    restarts its initialisation (REINIT) before the next estimate, since its integral has lost
///    the motion during the silence.
#include "gyrogonio/inclination.hpp"
#include "gyrogonio/sample.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace gyrogonio::bridge {

/// One sample of one stream as it came off the transport: a planar cluster (`ClusterSample`) or a
/// 6-axis board (`ImuSample`).
template <class Sample>
struct BasicRawSample {
  std::int64_t utime_us{};  ///< sensor time stamp, µs
  std::int64_t seq{};       ///< per-stream sequence number
  Sample sample{};
  std::int64_t recv_us{};   ///< host receive time (set by BridgeCore from on_sample's now_us)
};
using RawSample = BasicRawSample<ClusterSample<double>>;  ///< raw_cluster_t / raw_pair_t
using RawImuSample = BasicRawSample<ImuSample<double>>;   ///< raw_imu_t / raw_imu_pair_t

/// Values match knee_event_t's constants.
enum class EventType : std::int8_t {
  kAutoNull = 1, kAutoReset = 2, kGap = 3, kGyroSaturation = 4, kAccelSaturation = 5,
  kReinit = 6, kTimeout = 7, kResumed = 8,
};
/// Values match knee_event_t's CLUSTER_* constants.
enum class EventCluster : std::int8_t { kBoth = 0, kThigh = 1, kShank = 2 };

struct Event {
  std::int64_t utime_us{};
  EventType type{};
  EventCluster cluster{};
  double value{};  ///< new null °/s, reset °, gap s or silence s (see knee_event_t)
};

/// Values match bridge_status_t's constants.
enum class State : std::int8_t { kWaiting = 0, kInitialising = 1, kRunning = 2, kTimeout = 3 };

struct ClusterHealth {
  std::int64_t utime_us{0};        ///< newest accepted sample's utime (0: none)
  double rate_hz{0.0};             ///< accepted samples per second over the last status period
  double last_seen_age_s{-1.0};    ///< host time since the last message (-1: never)
  bool timed_out{false};
  std::int64_t received{0}, dropped{0}, duplicates{0}, reordered{0}, late{0}, unpaired{0};
  std::int64_t resyncs{0};         ///< implausible sequence jumps (not counted as drops)
  /// The same counts over the last status period (set in each Status).
  std::int64_t received_period{0}, dropped_period{0}, resyncs_period{0};
  bool rate_off{false};            ///< rate_hz differs from the nominal rate by more than kRateTolerance
};

/// A cluster whose measured rate differs from the nominal one by more than this fraction is
/// reported (Status::rate_warning): the estimator's windows are sized for the nominal rate.
inline constexpr double kRateTolerance = 0.10;

struct Status {
  std::int64_t utime_us{};  ///< host time of the report
  State state{State::kWaiting};
  double estimate_rate_hz{0.0};
  std::int64_t estimates{0};
  std::int64_t reinits{0};
  ClusterHealth thigh{}, shank{};
  double nominal_rate_hz{0.0};  ///< BridgeParams::rate_hz
  bool rate_warning{false};     ///< thigh.rate_off || shank.rate_off
};

/// One estimate as the transport publishes it (knee_t without the method name).
struct Estimate {
  std::int64_t utime_us{};
  std::int64_t thigh_recv_us{}, shank_recv_us{};  ///< host receive times of the pair's samples
  std::int64_t seq{};
  double knee_deg{}, knee_vel_dps{};
  double thigh_tilt_deg{}, thigh_rate_dps{}, shank_tilt_deg{}, shank_rate_dps{};
  double thigh_null_dps{}, shank_null_dps{};
  std::uint32_t flags{};
};

struct BridgeParams {
  double rate_hz{100.0};                ///< nominal sample rate; sets the default tolerances. Default 100 Hz
  std::int64_t pair_tolerance_us{-1};   ///< max |utime_thigh − utime_shank| of a pair; −1: 0.4 periods
  std::int64_t reorder_window_us{-1};   ///< how long a sample waits for a late partner; −1: 2 periods
  double timeout_s{0.5};                ///< a cluster silent this long (host time) is timed out. Default 0.5 s
  double status_period_s{1.0};          ///< status report period (host time). Default 1 s

  void validate() const {
    auto fail = [](const char* name, double v, const char* range) {
      std::ostringstream os;
      os << name << " = " << v << " is out of range: " << range;
      throw std::invalid_argument(os.str());
    };
    if (!(std::isfinite(rate_hz) && rate_hz > 0.0 && rate_hz <= 1e6)) fail("rate_hz", rate_hz, "0 < rate_hz <= 1e6");
    if (pair_tolerance_us < -1) fail("pair_tolerance_us", static_cast<double>(pair_tolerance_us), ">= 0 (or -1: auto)");
    if (reorder_window_us < -1) fail("reorder_window_us", static_cast<double>(reorder_window_us), ">= 0 (or -1: auto)");
    // Both become whole microseconds (the status period is divided by): below 1 µs they round
    // to 0 (1e-7 s was a SIGFPE: issue 12, class 2).
    if (!(std::isfinite(timeout_s) && timeout_s >= 1e-6 && timeout_s <= 3600.0))
      fail("timeout_s", timeout_s, "1e-06 <= timeout_s <= 3600");
    if (!(std::isfinite(status_period_s) && status_period_s >= 1e-6 && status_period_s <= 3600.0))
      fail("status_period_s", status_period_s, "1e-06 <= status_period_s <= 3600");
    if (pair_tolerance_us > kMaxWindowUs) fail("pair_tolerance_us", static_cast<double>(pair_tolerance_us), "<= 3.6e9 (1 h)");
    if (reorder_window_us > kMaxWindowUs) fail("reorder_window_us", static_cast<double>(reorder_window_us), "<= 3.6e9 (1 h)");
  }
  static constexpr std::int64_t kMaxWindowUs = 3'600'000'000;
  std::int64_t tolerance_us() const noexcept {
    return pair_tolerance_us >= 0 ? pair_tolerance_us : std::llround(0.4e6 / rate_hz);
  }
  std::int64_t reorder_us() const noexcept {
    return reorder_window_us >= 0 ? reorder_window_us : std::llround(2e6 / rate_hz);
  }
};

namespace detail {

// Time stamps and sequence numbers come off the wire: any int64 is possible, so differences
// saturate instead of overflowing (which would be undefined and could pair samples 2^64 µs apart).
inline std::int64_t sat_sub(std::int64_t a, std::int64_t b) noexcept {
  constexpr std::int64_t lo = std::numeric_limits<std::int64_t>::min(), hi = std::numeric_limits<std::int64_t>::max();
  if (b > 0 && a < lo + b) return lo;
  if (b < 0 && a > hi + b) return hi;
  return a - b;
}
inline std::int64_t sat_add(std::int64_t a, std::int64_t b) noexcept {
  constexpr std::int64_t lo = std::numeric_limits<std::int64_t>::min(), hi = std::numeric_limits<std::int64_t>::max();
  if (b > 0 && a > hi - b) return hi;
  if (b < 0 && a < lo - b) return lo;
  return a + b;
}

/// Samples of one stream waiting for a partner, oldest first. A sorted ring of fixed capacity.
template <std::size_t N, class Raw = RawSample>
class SampleQueue {
 public:
  bool empty() const noexcept { return size_ == 0; }
  bool full() const noexcept { return size_ == N; }
  std::size_t size() const noexcept { return size_; }
  const Raw& front() const noexcept { return at(0); }
  const Raw& back() const noexcept { return at(size_ - 1); }
  void pop_front() noexcept { head_ = (head_ + 1) % N; --size_; }
  void clear() noexcept { size_ = 0; }
  bool contains_utime(std::int64_t u) const noexcept {
    for (std::size_t i = 0; i < size_; ++i) if (at(i).utime_us == u) return true;
    return false;
  }
  /// Inserts in utime order (the caller makes room). Returns true when it went to the back.
  bool insert(const Raw& s) noexcept {
    std::size_t i = size_;
    ++size_;
    while (i > 0 && at(i - 1).utime_us > s.utime_us) { at(i) = at(i - 1); --i; }
    at(i) = s;
    return i + 1 == size_;
  }

 private:
  Raw& at(std::size_t i) noexcept { return buf_[(head_ + i) % N]; }
  const Raw& at(std::size_t i) const noexcept { return buf_[(head_ + i) % N]; }
  std::array<Raw, N> buf_{};
  std::size_t head_{0}, size_{0};
};

/// Anti-replay window over sequence numbers (bit k set: newest − k was received).
class SeqWindow {
 public:
  enum class Verdict { kNew, kDuplicate, kFillsGap, kTooOld };
  /// Classifies `seq` and records it; `gap` gets the numbers skipped by a forward jump.
  Verdict check(std::int64_t seq, std::int64_t& gap) noexcept {
    gap = 0;
    if (!started_) { started_ = true; newest_ = seq; bits_ = 1; return Verdict::kNew; }
    if (seq > newest_) {
      // Unsigned: exact for any two int64 values with seq > newest_.
      const std::uint64_t d = static_cast<std::uint64_t>(seq) - static_cast<std::uint64_t>(newest_);
      constexpr auto hi = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
      gap = static_cast<std::int64_t>(d - 1 > hi ? hi : d - 1);
      bits_ = d >= 64 ? 1 : (bits_ << d) | 1;
      newest_ = seq;
      return Verdict::kNew;
    }
    const std::uint64_t back = static_cast<std::uint64_t>(newest_) - static_cast<std::uint64_t>(seq);
    if (back >= 64) return Verdict::kTooOld;
    const std::uint64_t bit = std::uint64_t{1} << back;
    if (bits_ & bit) return Verdict::kDuplicate;
    bits_ |= bit;
    return Verdict::kFillsGap;
  }
  void restart(std::int64_t seq) noexcept { started_ = true; newest_ = seq; bits_ = 1; }

 private:
  bool started_{false};
  std::int64_t newest_{0};
  std::uint64_t bits_{0};
};

}  // namespace detail

/// Pairs, checks and estimates. A pair is one `BasicKneeSample<Sample>` (sample.hpp: the time on the
/// estimator's time base, the thigh's and the shank's sample), what a CSV row is to `estimate`.
/// `Estimator` has `update(const BasicKneeSample<Sample>&)` returning a gyrogonio::KneeOutput-like
/// value, and `reset()`. `Sample` is what one stream carries: `ClusterSample<double>` (planar,
/// raw_cluster_t; the pair is a KneeSample) or `ImuSample<double>` (6-axis, raw_imu_t; a KneeImuSample);
/// the rules above do not depend on it. Every call that can produce output takes a `Sink` with
/// `estimate(const Estimate&)`, `event(const Event&)` and `status(const Status&)`; a Sink that also
/// has `sample(const BasicKneeSample<Sample>&)` and `restart()` sees every pair the estimator is given
/// and every re-initialisation (the bridge's plausibility check, planar samples).
template <class Estimator, std::size_t QueueCapacity = 256, class Sample = ClusterSample<double>>
class BridgeCore {
 public:
  using Raw = BasicRawSample<Sample>;
  using Pair = BasicKneeSample<Sample>;  ///< what the estimator is given

  BridgeCore(Estimator estimator, const BridgeParams& p) : est_(std::move(estimator)), p_(p) {
    p_.validate();
    tol_us_ = p_.tolerance_us();
    reorder_us_ = p_.reorder_us();
    timeout_us_ = std::llround(p_.timeout_s * 1e6);
    status_us_ = std::llround(p_.status_period_s * 1e6);
  }

  /// A sample from one cluster's channel. `now_us`: host receive time.
  template <class Sink>
  void on_sample(Cluster c, const Raw& s, std::int64_t now_us, Sink& sink) noexcept {
    accept(c, s, now_us, sink);
    pair(sink);
  }

  /// A two-cluster sample: a thigh and a shank sample with the same utime and seq.
  template <class Sink>
  void on_pair(std::int64_t utime_us, std::int64_t seq, const Sample& thigh, const Sample& shank,
               std::int64_t now_us, Sink& sink) noexcept {
    accept(Cluster::kThigh, Raw{utime_us, seq, thigh, now_us}, now_us, sink);
    accept(Cluster::kShank, Raw{utime_us, seq, shank, now_us}, now_us, sink);
    pair(sink);
  }

  /// Checks timeouts and publishes the status when its period has passed. Call often (every
  /// handled message and at least every 100 ms); `now_us` never goes backwards.
  template <class Sink>
  void poll(std::int64_t now_us, Sink& sink) noexcept {
    if (!heard_) return;  // nothing heard yet: nothing can time out
    for (auto& s : streams_) {
      const std::int64_t since = s.heard ? s.last_host_us : first_host_us_;
      const std::int64_t silent = detail::sat_sub(now_us, since);
      if (!s.h.timed_out && silent >= timeout_us_) {
        s.h.timed_out = true;
        sink.event(Event{s.h.utime_us, EventType::kTimeout, cluster_of(s), static_cast<double>(silent) * 1e-6});
      }
    }
    // At most one periodic status per clock value: a clock saturated at the end of int64 (a
    // corrupt utime on a file:// log) must not publish at every poll.
    if (now_us >= next_status_us_ && !(status_sent_ && now_us <= last_status_us_)) {
      publish_status(now_us, sink);
      // Next point of the status grid after now (skipping periods missed in a stall).
      const std::int64_t behind = detail::sat_sub(now_us, next_status_us_);
      next_status_us_ = detail::sat_add(now_us, status_us_ - behind % status_us_);
    }
  }

  /// The status as of `now_us` (also what poll() publishes), resetting the rate counters.
  template <class Sink>
  void publish_status(std::int64_t now_us, Sink& sink) noexcept {
    Status st;
    st.utime_us = now_us;
    const double dt_s = status_sent_ ? static_cast<double>(detail::sat_sub(now_us, last_status_us_)) * 1e-6
                        : heard_     ? static_cast<double>(detail::sat_sub(now_us, first_host_us_)) * 1e-6
                                     : 0.0;
    // A report less than half a period after the last one (the one made at stop, or at the end of a
    // file:// log) keeps the last rates: a few samples over a few microseconds say nothing.
    const bool measure = !status_sent_ || dt_s >= 0.5 * p_.status_period_s;
    auto fill = [&](Stream& s, ClusterHealth& h) {
      if (measure) {
        s.h.rate_hz = dt_s > 0 ? static_cast<double>(s.accepted_in_period) / dt_s : 0.0;
        s.accepted_in_period = 0;
        // Judged on a stream heard throughout the period and not timed out: not on the first period
        // it was heard in, which it may have joined part-way.
        s.h.rate_off = s.measured_once && !s.h.timed_out && dt_s > 0 &&
                       std::abs(s.h.rate_hz - p_.rate_hz) > kRateTolerance * p_.rate_hz;
        s.measured_once = s.heard;
      }
      h = s.h;
      h.last_seen_age_s = s.heard ? static_cast<double>(detail::sat_sub(now_us, s.last_host_us)) * 1e-6 : -1.0;
      h.received_period = h.received - s.received_mark;
      h.dropped_period = h.dropped - s.dropped_mark;
      h.resyncs_period = h.resyncs - s.resyncs_mark;
      s.received_mark = h.received;
      s.dropped_mark = h.dropped;
      s.resyncs_mark = h.resyncs;
    };
    fill(streams_[0], st.thigh);
    fill(streams_[1], st.shank);
    st.estimates = estimates_;
    st.reinits = reinits_;
    if (measure) {
      estimate_rate_hz_ = dt_s > 0 ? static_cast<double>(estimates_in_period_) / dt_s : 0.0;
      estimates_in_period_ = 0;
    }
    st.estimate_rate_hz = estimate_rate_hz_;
    st.nominal_rate_hz = p_.rate_hz;
    st.rate_warning = st.thigh.rate_off || st.shank.rate_off;
    st.state = state();
    last_status_us_ = now_us;
    status_sent_ = true;
    sink.status(st);
  }

  State state() const noexcept {
    if (streams_[0].h.timed_out || streams_[1].h.timed_out) return State::kTimeout;
    if (estimates_ == 0) return State::kWaiting;
    return (last_flags_ & (kInitialising | (kInitialising << kShankShift))) ? State::kInitialising
                                                                             : State::kRunning;
  }
  const ClusterHealth& health(Cluster c) const noexcept { return streams_[index(c)].h; }
  std::int64_t estimates() const noexcept { return estimates_; }
  std::int64_t reinits() const noexcept { return reinits_; }
  std::int64_t pair_tolerance_us() const noexcept { return tol_us_; }
  std::int64_t reorder_window_us() const noexcept { return reorder_us_; }

  /// The estimator, e.g. to save or load its state (bridge --state).
  Estimator& estimator() noexcept { return est_; }
  const Estimator& estimator() const noexcept { return est_; }
  /// The utime that the estimator's t = 0 stands for, once the first pair set it.
  std::optional<std::int64_t> time_origin_us() const noexcept {
    return origin_set_ ? std::optional<std::int64_t>(origin_us_) : std::nullopt;
  }
  /// Continues a saved state's time base (bridge --state): the next estimates' t_s follow on.
  void set_time_origin_us(std::int64_t u) noexcept {
    origin_us_ = u;
    origin_set_ = true;
  }

 private:
  struct Stream {
    ClusterHealth h{};
    detail::SeqWindow seq{};
    detail::SampleQueue<QueueCapacity, Raw> q{};
    bool heard{false};
    std::int64_t last_host_us{0};
    bool has_newest{false};
    std::int64_t newest_utime{0};
    std::int64_t last_consumed_utime{0};
    bool any_consumed{false};
    std::int64_t accepted_in_period{0};
    bool measured_once{false};  ///< a status period ended after it was first heard
    std::int64_t received_mark{0}, dropped_mark{0}, resyncs_mark{0};  ///< totals at the last status
  };

  static std::size_t index(Cluster c) noexcept { return static_cast<std::size_t>(c); }
  EventCluster cluster_of(const Stream& s) const noexcept {
    return &s == &streams_[0] ? EventCluster::kThigh : EventCluster::kShank;
  }

  template <class Sink>
  void accept(Cluster c, const Raw& in, std::int64_t now_us, Sink& sink) noexcept {
    Raw s = in;
    s.recv_us = now_us;
    Stream& st = streams_[index(c)];
    ++st.h.received;
    st.last_host_us = now_us;
    st.heard = true;
    if (!heard_) {
      heard_ = true;
      first_host_us_ = now_us;
      next_status_us_ = detail::sat_add(now_us, status_us_);
    }
    if (st.h.timed_out) {
      st.h.timed_out = false;
      need_reinit_ = true;
      sink.event(Event{s.utime_us, EventType::kResumed, cluster_of(st), 0.0});
    }
    std::int64_t gap = 0;
    bool out_of_order = false;
    switch (st.seq.check(s.seq, gap)) {
      case detail::SeqWindow::Verdict::kNew:
        if (gap > 0 && st.has_newest && implausible_jump(gap, detail::sat_sub(s.utime_us, st.newest_utime))) {
          ++st.h.resyncs;  // the sender's counter jumped: not a loss
        } else {
          st.h.dropped = detail::sat_add(st.h.dropped, gap);
        }
        break;
      case detail::SeqWindow::Verdict::kDuplicate:
        ++st.h.duplicates;
        return;
      case detail::SeqWindow::Verdict::kFillsGap:
        --st.h.dropped;
        out_of_order = true;
        break;
      case detail::SeqWindow::Verdict::kTooOld:
        if (st.has_newest && s.utime_us > st.newest_utime) {
          st.seq.restart(s.seq);  // the sensor restarted its numbering
        } else {
          ++st.h.late;
          return;
        }
        break;
    }
    if (st.any_consumed && s.utime_us <= st.last_consumed_utime) { ++st.h.late; return; }
    if (st.q.contains_utime(s.utime_us)) { ++st.h.duplicates; return; }
    if (st.q.full()) { consume(st); ++st.h.unpaired; }
    const bool at_back = st.q.insert(s);
    if (!at_back || out_of_order) ++st.h.reordered;
    if (!st.has_newest || s.utime_us > st.newest_utime) st.newest_utime = s.utime_us;
    st.has_newest = true;
    st.h.utime_us = st.newest_utime;
    ++st.accepted_in_period;
  }

  /// More skipped sequence numbers than the time since the newest sample can hold: 2 × the sample
  /// periods elapsed + 16 (jitter, a burst), at the nominal rate.
  bool implausible_jump(std::int64_t gap, std::int64_t du_us) const noexcept {
    const double periods = static_cast<double>(du_us) * 1e-6 * p_.rate_hz;
    return static_cast<double>(gap) > 2.0 * std::max(periods, 0.0) + 16.0;
  }

  void consume(Stream& st) noexcept {
    st.last_consumed_utime = st.q.front().utime_us;
    st.any_consumed = true;
    st.q.pop_front();
  }

  template <class Sink>
  void pair(Sink& sink) noexcept {
    Stream& a = streams_[0];
    Stream& b = streams_[1];
    while (!a.q.empty() && !b.q.empty()) {
      const std::int64_t ta = a.q.front().utime_us;
      const std::int64_t tb = b.q.front().utime_us;
      const std::int64_t d = detail::sat_sub(ta, tb);
      if (d <= tol_us_ && d >= -tol_us_) {
        estimate(a.q.front(), b.q.front(), sink);
        consume(a);
        consume(b);
      } else if (ta < tb) {
        if (detail::sat_sub(b.newest_utime, ta) <= tol_us_ + reorder_us_) break;  // a late shank may still come
        consume(a);
        ++a.h.unpaired;
      } else {
        if (detail::sat_sub(a.newest_utime, tb) <= tol_us_ + reorder_us_) break;
        consume(b);
        ++b.h.unpaired;
      }
    }
  }

  template <class Sink>
  void estimate(const Raw& th, const Raw& sh, Sink& sink) noexcept {
    if (need_reinit_) {
      need_reinit_ = false;
      est_.reset();
      ++reinits_;
      if constexpr (requires { sink.restart(); }) sink.restart();
      // The time origin is kept: one run's estimates stay on one time base, so `estimate` on the
      // run's log (which restarts the estimator at the same pair) sees the same t_s, bit for bit.
      sink.event(Event{th.utime_us, EventType::kReinit, EventCluster::kBoth, 0.0});
    }
    if (!origin_set_) {
      // Whole seconds, so the estimator sees small times with µs resolution.
      origin_us_ = detail::sat_sub(th.utime_us, ((th.utime_us % 1'000'000) + 1'000'000) % 1'000'000);
      origin_set_ = true;
    }
    const Pair pair{static_cast<double>(detail::sat_sub(th.utime_us, origin_us_)) / 1e6, th.sample, sh.sample};
    const double t_s = pair.t_s;
    if constexpr (requires { sink.sample(pair); }) sink.sample(pair);
    const auto o = est_.update(pair);
    Estimate e;
    e.utime_us = th.utime_us;
    e.thigh_recv_us = th.recv_us;
    e.shank_recv_us = sh.recv_us;
    e.seq = estimates_;
    e.knee_deg = static_cast<double>(o.knee_deg);
    e.knee_vel_dps = static_cast<double>(o.knee_vel_dps);
    e.thigh_tilt_deg = static_cast<double>(o.thigh.tilt_deg);
    e.thigh_rate_dps = static_cast<double>(o.thigh.rate_dps);
    e.shank_tilt_deg = static_cast<double>(o.shank.tilt_deg);
    e.shank_rate_dps = static_cast<double>(o.shank.rate_dps);
    e.thigh_null_dps = static_cast<double>(o.thigh.null_dps);
    e.shank_null_dps = static_cast<double>(o.shank.null_dps);
    e.flags = o.flags;
    const double gap_s = have_prev_t_ ? t_s - prev_t_s_ : 0.0;
    prev_t_s_ = t_s;
    have_prev_t_ = true;
    if ((o.thigh.flags | o.shank.flags) & kTimeGap)
      sink.event(Event{e.utime_us, EventType::kGap, EventCluster::kBoth, gap_s});
    segment_events(e.utime_us, o.thigh, EventCluster::kThigh, prev_thigh_flags_, sink);
    segment_events(e.utime_us, o.shank, EventCluster::kShank, prev_shank_flags_, sink);
    last_flags_ = o.flags;
    ++estimates_;
    ++estimates_in_period_;
    sink.estimate(e);
  }

  template <class Seg, class Sink>
  static void segment_events(std::int64_t u, const Seg& s, EventCluster c, std::uint32_t& prev,
                             Sink& sink) noexcept {
    const std::uint32_t f = s.flags;
    if (f & kNullUpdated) sink.event(Event{u, EventType::kAutoNull, c, static_cast<double>(s.null_dps)});
    if (f & kResetApplied) sink.event(Event{u, EventType::kAutoReset, c, static_cast<double>(s.reset_deg)});
    if ((f & kGyroSaturated) && !(prev & kGyroSaturated)) sink.event(Event{u, EventType::kGyroSaturation, c, 0.0});
    if ((f & kAccelSaturated) && !(prev & kAccelSaturated)) sink.event(Event{u, EventType::kAccelSaturation, c, 0.0});
    prev = f;
  }

  Estimator est_;
  BridgeParams p_;
  std::int64_t tol_us_{}, reorder_us_{}, timeout_us_{}, status_us_{};
  std::array<Stream, 2> streams_{};
  bool heard_{false}, status_sent_{false};
  std::int64_t first_host_us_{0}, next_status_us_{0}, last_status_us_{0};
  std::int64_t estimates_{0}, estimates_in_period_{0}, reinits_{0};
  double estimate_rate_hz_{0.0};
  std::uint32_t last_flags_{0}, prev_thigh_flags_{0}, prev_shank_flags_{0};
  bool need_reinit_{false};
  bool origin_set_{false};
  std::int64_t origin_us_{0};
  double prev_t_s_{0.0};
  bool have_prev_t_{false};
};

}  // namespace gyrogonio::bridge
