// SPDX-License-Identifier: MIT
#pragma once
/// @file lcm_bridge.hpp
/// The LCM transport around BridgeCore: subscribes to the raw channels, decodes into members,
/// feeds BridgeCore, encodes its estimates, events and status into a fixed buffer and publishes
/// them. Uses LCM's C subscription API (the C++ one builds a std::string per message) so that,
/// after the first messages, this code allocates nothing per message.
///
/// `Sample` chooses the input: ClusterSample<double> (planar: raw_cluster_t on <P>_RAW_THIGH /
/// <P>_RAW_SHANK, raw_pair_t on <P>_RAW) or ImuSample<double> (6-axis: raw_imu_t on <P>_RAW6_THIGH /
/// <P>_RAW6_SHANK, raw_imu_pair_t on <P>_RAW6). The outputs are the same either way.
#include "bridge/bridge_core.hpp"
#include "bridge/channels.hpp"
#include "bridge/input_map.hpp"
#include "io/plausibility.hpp"

#include <gyrogonio_lcm/bridge_status2_t.hpp>
#include <gyrogonio_lcm/bridge_status_t.hpp>
#include <gyrogonio_lcm/knee2_t.hpp>
#include <gyrogonio_lcm/knee_event_t.hpp>
#include <gyrogonio_lcm/knee_t.hpp>
#include <gyrogonio_lcm/raw_cluster_t.hpp>
#include <gyrogonio_lcm/raw_imu_pair_t.hpp>
#include <gyrogonio_lcm/raw_imu_t.hpp>
#include <gyrogonio_lcm/raw_pair_t.hpp>
#include <lcm/lcm.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace gyrogonio::bridge {

/// Microseconds since the epoch, the clock LCM stamps received messages with.
inline std::int64_t wall_utime_us() noexcept {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// Which clock drives timeouts and the status period.
enum class ClockMode {
  kWall,  ///< host clock (live buses: udpm, memq)
  /// The newest raw utime seen (a file:// log read as fast as possible). Not the receive stamp:
  /// LCM 1.5.3's file:// provider stamps messages with the wall clock at dispatch, not with the
  /// logged time, so a log's silences would never time out.
  kLog,
};

/// Counters of the transport itself (BridgeCore counts the stream problems).
struct TransportCounters {
  std::int64_t malformed{0};        ///< messages that did not decode as their channel's type
  std::int64_t publish_failures{0}; ///< lcm_publish() returned an error
  std::int64_t published{0};        ///< messages published (estimates + events + status)
};

template <class Estimator, class Sample = ClusterSample<double>>
class LcmBridge {
 public:
  static constexpr bool kSixAxis = std::is_same_v<Sample, ImuSample<double>>;
  using Core = BridgeCore<Estimator, 256, Sample>;
  using ClusterMsg = std::conditional_t<kSixAxis, gyrogonio_lcm::raw_imu_t, gyrogonio_lcm::raw_cluster_t>;
  using PairMsg = std::conditional_t<kSixAxis, gyrogonio_lcm::raw_imu_pair_t, gyrogonio_lcm::raw_pair_t>;

  /// `in` receives the raw channels, `out` gets the published ones (the same instance on a live
  /// bus; a file:// log opened for reading cannot publish, so then another one). Neither is owned.
  LcmBridge(lcm_t* in, lcm_t* out, Channels channels, std::string method, Estimator estimator,
            const BridgeParams& params, ClockMode clock)
      : in_(in), out_(out), ch_(std::move(channels)), core_(std::move(estimator), params), clock_(clock) {
    if (in_ == nullptr || out_ == nullptr) throw std::invalid_argument("LcmBridge: null lcm_t");
    knee_.method = std::move(method);
    status_.method = knee_.method;
    status2_.method = knee_.method;
    knee2_.method = knee_.method;
    status2_.prefix = ch_.knee.substr(0, ch_.knee.size() - 5);  // "<PREFIX>_KNEE"
    status2_.warning.reserve(kWarningCapacity);  // assigned in place later: no allocation per status
    warning_.reserve(kWarningCapacity);
    subs_[0] = lcm_subscribe(in_, thigh_channel().c_str(), &LcmBridge::on_thigh, this);
    subs_[1] = lcm_subscribe(in_, shank_channel().c_str(), &LcmBridge::on_shank, this);
    subs_[2] = lcm_subscribe(in_, pair_channel().c_str(), &LcmBridge::on_pair, this);
    for (auto* s : subs_) {
      if (s == nullptr) throw std::runtime_error("lcm_subscribe failed");
      // Keep more than LCM's default 30 queued messages: at 1 kHz a 100 ms stall would lose data.
      lcm_subscription_set_queue_capacity(s, 1000);
    }
  }
  ~LcmBridge() {
    for (auto* s : subs_)
      if (s != nullptr) lcm_unsubscribe(in_, s);
  }
  LcmBridge(const LcmBridge&) = delete;
  LcmBridge& operator=(const LcmBridge&) = delete;

  /// Waits up to `timeout_ms` for messages and handles them, then checks timeouts and the status
  /// period. Returns lcm_handle_timeout()'s value: > 0 handled, 0 timed out, < 0 error or the end
  /// of a file:// log.
  int step(int timeout_ms) {
    const int r = lcm_handle_timeout(in_, timeout_ms);
    if (r >= 0) poll();
    return r;
  }

  /// Hands over a message received elsewhere (bridge --sample-rate-hz 0 holds the first messages
  /// back while it measures the rate): dispatched by channel as if this bridge had received it.
  void handle(const std::string& channel, const lcm_recv_buf_t* rb) {
    if (channel == thigh_channel()) on_cluster(Cluster::kThigh, rb);
    else if (channel == shank_channel()) on_cluster(Cluster::kShank, rb);
    else if (channel == pair_channel()) on_pair(rb, nullptr, this);
    poll();
  }

  /// The raw channels this bridge subscribes to (planar or 6-axis, by `Sample`).
  const std::string& thigh_channel() const noexcept { return kSixAxis ? ch_.raw6_thigh : ch_.raw_thigh; }
  const std::string& shank_channel() const noexcept { return kSixAxis ? ch_.raw6_shank : ch_.raw_shank; }
  const std::string& pair_channel() const noexcept { return kSixAxis ? ch_.raw6_pair : ch_.raw_pair; }

  /// Timeouts and status at the bridge's clock.
  void poll() { core_.poll(now(), sink_); }
  /// Publishes a status now (used when stopping).
  void publish_status() { core_.publish_status(now(), sink_); }

  const Core& core() const noexcept { return core_; }
  Core& core() noexcept { return core_; }
  /// What STATUS reports in state_loaded (bridge --state).
  void set_state_loaded(bool loaded) noexcept { status_.state_loaded = loaded ? 1 : 0; }
  /// Units, calibration, axis maps and tilt offsets of the raw samples (estimate's input options).
  void set_input_map(const InputMap& m) { map_ = m; }
  const TransportCounters& counters() const noexcept { return counters_; }
  /// The last status published and its warnings in words ("" when none), as in STATUS2.
  const Status& last_status() const noexcept { return last_status_; }
  const std::string& warning() const noexcept { return warning_; }
  const Channels& channels() const noexcept { return ch_; }
  /// Plausibility findings (io::PlausibilityCheck on the samples the estimator is given: units, axes,
  /// tilt at rest) not yet taken, each kind once per bridge run; the caller prints them. The check
  /// looks at the first PlausibilityCheck::kHorizonS of every (re-)initialisation; it never changes
  /// an estimate.
  std::vector<std::string> take_plausibility_warnings() { return std::exchange(plausibility_new_, {}); }

 private:
  struct Sink {
    LcmBridge* self;
    void estimate(const Estimate& e) noexcept { self->send_estimate(e); }
    void event(const Event& e) noexcept { self->send_event(e); }
    void status(const Status& s) noexcept { self->send_status(s); }
    void sample(const KneeSample<double>& s) noexcept { self->check_sample(s); }
    void restart() noexcept { self->restart_check(); }
  };

  /// Feeds the check; asks it for findings twice per initialisation, when the start window has been seen
  /// (accelerometer magnitude, tilt at rest) and after its horizon (the gyro against the accelerometer):
  /// only those two calls allocate.
  void check_sample(const KneeSample<double>& s) noexcept {
    if (check_stage_ >= 2) return;
    if (!check_started_) {
      check_t0_ = s.t_s;
      check_started_ = true;
    }
    check_.add(s);
    const double at = check_stage_ == 0 ? 2.0 * io::PlausibilityCheck::kStartWindowS
                                        : io::PlausibilityCheck::kHorizonS + io::PlausibilityCheck::kSmoothS * 5.0;
    if (s.t_s - check_t0_ < at) return;
    ++check_stage_;
    try {
      for (auto& f : check_.findings_by_kind(status2_.prefix)) {
        // The rate finding is about a CSV's time column: the bridge's times are the messages' utime.
        if (f.kind == io::PlausibilityCheck::Kind::kSampleRate) continue;
        // One warning per kind and bridge run (the check restarts at every re-initialisation).
        bool seen = false;
        for (const auto k : plausibility_kinds_) seen = seen || k == f.kind;
        if (seen) continue;
        plausibility_kinds_.push_back(f.kind);
        plausibility_new_.push_back(std::move(f.text));
      }
    } catch (...) {
      // Out of memory while describing a finding: the estimates go on without the warning.
    }
  }
  void restart_check() noexcept {
    check_ = io::PlausibilityCheck{};
    check_started_ = false;
    check_stage_ = 0;
  }

  std::int64_t now() const noexcept { return clock_ == ClockMode::kLog ? log_now_us_ : wall_utime_us(); }
  /// Arrival time of a raw message with sensor time `utime`.
  std::int64_t arrival(const lcm_recv_buf_t* rb, std::int64_t utime) noexcept {
    if (clock_ != ClockMode::kLog) return rb->recv_utime;
    if (!log_started_ || utime > log_now_us_) log_now_us_ = utime;
    log_started_ = true;
    return log_now_us_;
  }

  static void on_thigh(const lcm_recv_buf_t* rb, const char*, void* user) {
    static_cast<LcmBridge*>(user)->on_cluster(Cluster::kThigh, rb);
  }
  static void on_shank(const lcm_recv_buf_t* rb, const char*, void* user) {
    static_cast<LcmBridge*>(user)->on_cluster(Cluster::kShank, rb);
  }
  static void on_pair(const lcm_recv_buf_t* rb, const char*, void* user) {
    auto* self = static_cast<LcmBridge*>(user);
    if (self->pair_msg_.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0) {
      ++self->counters_.malformed;
      return;
    }
    const auto& m = self->pair_msg_;
    const bool cal = self->map_.calibrated();
    if constexpr (kSixAxis) {
      const auto th = InputMap::source6(cal, m.has_raw, &m.raw_counts[0],
                                        {m.thigh_ax_g, m.thigh_ay_g, m.thigh_az_g, m.thigh_gx_dps, m.thigh_gy_dps,
                                         m.thigh_gz_dps});
      const auto sh = InputMap::source6(cal, m.has_raw, &m.raw_counts[6],
                                        {m.shank_ax_g, m.shank_ay_g, m.shank_az_g, m.shank_gx_dps, m.shank_gy_dps,
                                         m.shank_gz_dps});
      if (!th || !sh) {
        ++self->counters_.malformed;  // --calibration needs the raw counts
        return;
      }
      self->core_.on_pair(m.utime, m.seq, self->map_.apply6(Cluster::kThigh, *th),
                          self->map_.apply6(Cluster::kShank, *sh), self->arrival(rb, m.utime), self->sink_);
    } else {
      const auto th = InputMap::source(cal, m.has_raw, &m.raw_counts[0], m.thigh_ax_g, m.thigh_ay_g, m.thigh_gz_dps);
      const auto sh = InputMap::source(cal, m.has_raw, &m.raw_counts[3], m.shank_ax_g, m.shank_ay_g, m.shank_gz_dps);
      if (!th || !sh) {
        ++self->counters_.malformed;  // --calibration needs the raw counts
        return;
      }
      self->core_.on_pair(m.utime, m.seq, self->map_.apply(Cluster::kThigh, *th),
                          self->map_.apply(Cluster::kShank, *sh), self->arrival(rb, m.utime), self->sink_);
    }
  }
  void on_cluster(Cluster c, const lcm_recv_buf_t* rb) {
    if (cluster_msg_.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0) {
      ++counters_.malformed;
      return;
    }
    const auto& m = cluster_msg_;
    if constexpr (kSixAxis) {
      const auto src = InputMap::source6(map_.calibrated(), m.has_raw, m.raw_counts,
                                         {m.ax_g, m.ay_g, m.az_g, m.gx_dps, m.gy_dps, m.gz_dps});
      if (!src) {
        ++counters_.malformed;  // --calibration needs the raw counts
        return;
      }
      core_.on_sample(c, typename Core::Raw{m.utime, m.seq, map_.apply6(c, *src)}, arrival(rb, m.utime), sink_);
    } else {
      const auto src = InputMap::source(map_.calibrated(), m.has_raw, m.raw_counts, m.ax_g, m.ay_g, m.gz_dps);
      if (!src) {
        ++counters_.malformed;  // --calibration needs the raw counts
        return;
      }
      core_.on_sample(c, typename Core::Raw{m.utime, m.seq, map_.apply(c, *src)}, arrival(rb, m.utime), sink_);
    }
  }

  template <class Msg>
  void send(const std::string& channel, const Msg& msg) noexcept {
    const int n = msg.encode(buf_.data(), 0, static_cast<int>(buf_.size()));
    if (n < 0 || lcm_publish(out_, channel.c_str(), buf_.data(), static_cast<unsigned>(n)) != 0) {
      ++counters_.publish_failures;
      return;
    }
    ++counters_.published;
  }
  void send_estimate(const Estimate& e) noexcept {
    knee_.utime = e.utime_us;
    knee_.seq = e.seq;
    knee_.knee_deg = e.knee_deg;
    knee_.knee_vel_dps = e.knee_vel_dps;
    knee_.thigh_tilt_deg = e.thigh_tilt_deg;
    knee_.thigh_rate_dps = e.thigh_rate_dps;
    knee_.shank_tilt_deg = e.shank_tilt_deg;
    knee_.shank_rate_dps = e.shank_rate_dps;
    knee_.thigh_null_dps = e.thigh_null_dps;
    knee_.shank_null_dps = e.shank_null_dps;
    knee_.flags = static_cast<std::int64_t>(e.flags);
    send(ch_.knee, knee_);
    knee2_.utime = e.utime_us;
    knee2_.thigh_recv_utime = e.thigh_recv_us;
    knee2_.shank_recv_utime = e.shank_recv_us;
    knee2_.publish_utime = now();
    knee2_.seq = e.seq;
    knee2_.knee_deg = e.knee_deg;
    knee2_.knee_vel_dps = e.knee_vel_dps;
    knee2_.thigh_tilt_deg = e.thigh_tilt_deg;
    knee2_.thigh_rate_dps = e.thigh_rate_dps;
    knee2_.shank_tilt_deg = e.shank_tilt_deg;
    knee2_.shank_rate_dps = e.shank_rate_dps;
    knee2_.thigh_null_dps = e.thigh_null_dps;
    knee2_.shank_null_dps = e.shank_null_dps;
    knee2_.flags = knee_.flags;
    send(ch_.knee2, knee2_);
  }
  void send_event(const Event& e) noexcept {
    event_.utime = e.utime_us;
    event_.type = static_cast<std::int8_t>(e.type);
    event_.cluster = static_cast<std::int8_t>(e.cluster);
    event_.value = e.value;
    send(ch_.event, event_);
  }
  /// The fields cluster_health_t and cluster_health2_t share.
  template <class Msg>
  static void fill(Msg& m, const ClusterHealth& h) noexcept {
    m.utime = h.utime_us;
    m.rate_hz = h.rate_hz;
    m.last_seen_age_s = h.last_seen_age_s;
    m.timed_out = h.timed_out;
    m.received = h.received;
    m.dropped = h.dropped;
    m.duplicates = h.duplicates;
    m.reordered = h.reordered;
    m.late = h.late;
    m.unpaired = h.unpaired;
  }
  static void fill2(gyrogonio_lcm::cluster_health2_t& m, const ClusterHealth& h) noexcept {
    fill(m, h);
    m.resyncs = h.resyncs;
    m.received_period = h.received_period;
    m.dropped_period = h.dropped_period;
    m.resyncs_period = h.resyncs_period;
  }
  /// The warnings in words, into warning_ (capacity reserved: no allocation).
  void describe_warnings(const Status& s) noexcept {
    warning_.clear();
    if (!s.rate_warning) return;
    char b[kWarningCapacity];
    const ClusterHealth& m = s.thigh.rate_off ? s.thigh : s.shank;
    const int n = std::snprintf(b, sizeof b,
                                "measured rate %.1f Hz (thigh %.1f Hz, shank %.1f Hz) differs from the nominal %g Hz by "
                                "more than 10 %%: the windows are sized for %g Hz; give --sample-rate-hz %.0f (or 0 to "
                                "take the measured rate)",
                                m.rate_hz, s.thigh.rate_hz, s.shank.rate_hz, s.nominal_rate_hz, s.nominal_rate_hz, m.rate_hz);
    if (n > 0) warning_.assign(b, static_cast<std::size_t>(std::min(n, static_cast<int>(sizeof b) - 1)));
  }
  void send_status(const Status& s) noexcept {
    last_status_ = s;
    describe_warnings(s);
    status2_.utime = s.utime_us;
    status2_.state = static_cast<std::int8_t>(s.state);
    status2_.nominal_rate_hz = s.nominal_rate_hz;
    status2_.estimate_rate_hz = s.estimate_rate_hz;
    status2_.estimates = s.estimates;
    status2_.reinits = s.reinits;
    status2_.malformed = counters_.malformed;
    status2_.malformed_period = counters_.malformed - malformed_mark_;
    malformed_mark_ = counters_.malformed;
    fill2(status2_.thigh, s.thigh);
    fill2(status2_.shank, s.shank);
    status2_.state_loaded = status_.state_loaded;
    status2_.warnings = s.rate_warning ? gyrogonio_lcm::bridge_status2_t::WARN_RATE : 0;
    status2_.warning.assign(warning_.data(), warning_.size());
    status_.utime = s.utime_us;
    status_.state = static_cast<std::int8_t>(s.state);
    status_.estimate_rate_hz = s.estimate_rate_hz;
    status_.estimates = s.estimates;
    status_.reinits = s.reinits;
    status_.malformed = counters_.malformed;
    fill(status_.thigh, s.thigh);
    fill(status_.shank, s.shank);
    send(ch_.status, status_);
    send(ch_.status2, status2_);
  }

  lcm_t* in_;
  lcm_t* out_;
  Channels ch_;
  Core core_;
  ClockMode clock_;
  Sink sink_{this};
  InputMap map_{};
  std::array<lcm_subscription_t*, 3> subs_{};
  std::int64_t log_now_us_{0};
  bool log_started_{false};
  TransportCounters counters_{};
  ClusterMsg cluster_msg_{};
  PairMsg pair_msg_{};
  gyrogonio_lcm::knee_t knee_{};
  gyrogonio_lcm::knee2_t knee2_{};
  gyrogonio_lcm::knee_event_t event_{};
  gyrogonio_lcm::bridge_status_t status_{};
  gyrogonio_lcm::bridge_status2_t status2_{};
  static constexpr std::size_t kWarningCapacity = 320;
  std::string warning_;
  Status last_status_{};
  std::int64_t malformed_mark_{0};
  std::array<std::uint8_t, 2048> buf_{};
  io::PlausibilityCheck check_{};
  bool check_started_{false};
  int check_stage_{0};  ///< 0: nothing asked yet, 1: the start window's findings taken, 2: all taken
  double check_t0_{0.0};
  std::vector<io::PlausibilityCheck::Kind> plausibility_kinds_;
  std::vector<std::string> plausibility_new_;
};

}  // namespace gyrogonio::bridge
