// SPDX-License-Identifier: MIT
// `gyrogonio bridge`: raw sensor messages in, knee estimates, events and health out, over LCM.
#include "bridge/estimator_options.hpp"
#include "bridge/lcm_bridge.hpp"
#include "bridge/lcm_url.hpp"
#include "bridge/signals.hpp"
#include "gyrogonio/registry.hpp"
#include "options/command.hpp"
#include "options/guard.hpp"
#include "io/errors.hpp"
#include "io/guard.hpp"
#include "io/lcmlog.hpp"
#include "io/trial.hpp"

#include <gyrogonio_lcm/raw_cluster_t.hpp>
#include <gyrogonio_lcm/raw_imu_pair_t.hpp>
#include <gyrogonio_lcm/raw_imu_t.hpp>
#include <gyrogonio_lcm/raw_pair_t.hpp>

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <array>
#include <set>
#include <type_traits>
#include <string_view>
#include <vector>
#include <filesystem>
#include <optional>
#include <cstdint>
#include <memory>
#include <string>

namespace gyrogonio::bridge {
namespace {

struct BridgeOptions {
  std::string lcm_url;      ///< empty: LCM_DEFAULT_URL, then LCM's default
  std::string publish_url;  ///< empty: the same LCM instance as the input
  std::vector<std::string> prefixes{std::string(kDefaultPrefix)};  ///< one estimator and STATUS per prefix
  EstimatorOptions est;
  options::InputOptions in;     ///< estimate's units, calibration, axis maps and tilt offsets (no --map)
  double pair_tolerance_ms{-1.0};
  double reorder_window_ms{-1.0};
  double timeout_s{0.5};
  double status_period_s{1.0};
  double duration_s{0.0};
  bool quiet{false};
  std::string config;
  std::string state;           ///< --state: loaded at start when it exists, saved periodically and at exit
  double state_period_s{10.0};
  std::string imu{"auto"};     ///< --imu auto|planar|6axis: which raw channels (auto: the first raw message's)
};

/// Which raw channels a bridge serves.
enum class Imu { kAuto, kPlanar, kSixAxis };

Imu parse_imu(const std::string& s) {
  if (s == "auto") return Imu::kAuto;
  if (s == "planar") return Imu::kPlanar;
  if (s == "6axis") return Imu::kSixAxis;
  throw options::Error{options::kUsage, fmt::format("--imu '{}': expected auto, planar or 6axis", s)};
}

/// The kind of a channel among a prefix's raw channels (kAuto: none of them).
Imu raw_kind(const Channels& ch, std::string_view channel) {
  if (channel == ch.raw_thigh || channel == ch.raw_shank || channel == ch.raw_pair) return Imu::kPlanar;
  if (channel == ch.raw6_thigh || channel == ch.raw6_shank || channel == ch.raw6_pair) return Imu::kSixAxis;
  return Imu::kAuto;
}

/// liblcm reads a file:// log itself and trusts its lengths: check the log first (io/lcmlog.hpp).
void check_log(const std::string& path) {
  const io::LiblcmLogCheck c = io::check_log_for_liblcm(path);  // io::IoError: exit 4 (run_guarded)
  if (c.unsafe)
    throw options::Error{options::kInputData, fmt::format("{}:{}: a corrupt event header that LCM's log reader cannot survive; "
                                                  "`gyrogonio estimate` reads the intact events", path, c.unsafe_reason)};
  // liblcm would stop there with a message of its own and drop the rest without a count: refuse
  // the log instead (a log that is only cut short it reads quietly up to the cut: a warning).
  if (c.corrupt)
    throw options::Error{options::kInputData, fmt::format("{}:byte {}: {}: LCM's log reader would stop here after {} event(s) "
                                                  "and drop the last {} byte(s); `gyrogonio estimate` skips the damage "
                                                  "and reads on", path, c.stop_offset, c.stop_reason, c.events,
                                                  c.unread_bytes)};
  if (c.events == 0)
    throw options::Error{options::kInputData, fmt::format("{}: no complete LCM event in the log{}", path,
                                                  c.stop_reason.empty() ? "" : " (" + c.stop_reason + ")")};
  if (!c.stop_reason.empty())
    options::warn(fmt::format("{}:byte {}: {}: LCM's log reader stops here after {} event(s), and the last {} byte(s) are "
                          "not replayed (`gyrogonio estimate` skips the damage and reads on)",
                          path, c.stop_offset, c.stop_reason, c.events, c.unread_bytes));
  else if (c.unread_bytes > 0)
    options::warn(fmt::format("{}: {} byte(s) before the first event are not LCM events: skipped", path, c.unread_bytes));
}

/// The raw channels' prefixes in a log ("" for none), to say which ones a wrong --prefix missed.
std::string prefixes_in_log(const std::string& path) {
  std::set<std::string> found;
  try {
    io::LcmLogReader log(path);
    io::LcmLogEvent ev;
    while (log.next(ev)) {
      for (std::string_view suffix : {"_RAW_THIGH", "_RAW_SHANK", "_RAW", "_RAW6_THIGH", "_RAW6_SHANK", "_RAW6"}) {
        const std::string_view c = ev.channel;
        if (c.size() > suffix.size() && c.ends_with(suffix)) {
          found.emplace(c.substr(0, c.size() - suffix.size()));
          break;
        }
      }
    }
  } catch (const io::IoError&) {
  }
  std::string list;
  for (const auto& p : found) list += (list.empty() ? "" : ", ") + p;
  return list;
}

[[noreturn]] void no_message_of_prefix(const std::string& path, const Channels& ch, const std::string& prefix) {
  const std::string found = prefixes_in_log(path);
  throw options::Error{options::kInputData,
                   fmt::format("{}: no message on {}, {} or {} (planar), nor on {}, {} or {} (6-axis) (--prefix {}); {}",
                               path, ch.raw_thigh, ch.raw_shank, ch.raw_pair, ch.raw6_thigh, ch.raw6_shank,
                               ch.raw6_pair, prefix,
                               found.empty() ? std::string("the log has no raw channels of any prefix")
                                             : "the log's raw channels have the prefix(es) " + found)};
}

/// A raw message held back while --sample-rate-hz 0 measures the rate, handed to the bridge after.
struct Held {
  std::string channel;
  std::vector<std::uint8_t> data;
  std::int64_t recv_utime{};
};

/// Holds every raw message of every prefix (of the kind `imu`, or both kinds for kAuto) until `done`:
/// --sample-rate-hz 0 measures the rate meanwhile, --imu auto waits for the first raw message. `kind`
/// gets the kind of the first prefix's first raw message (kAuto: none came), `utimes` the utimes of
/// its thigh (or pair) stream of that kind.
struct Probe {
  std::vector<Held>* held;
  const Channels* ch;
  Imu imu;
  Imu kind{Imu::kAuto};
  std::vector<std::int64_t> utimes;
};

void hold_raw(lcm_t* in, const std::vector<Channels>& all, const StopOnSignals& stop, std::int64_t t_end,
              bool& end_of_log, Probe& probe, std::size_t utimes_wanted) {
  auto on = [](const lcm_recv_buf_t* rb, const char* channel, void* u) {
    auto* p = static_cast<Probe*>(u);
    const auto* d = static_cast<const std::uint8_t*>(rb->data);
    p->held->push_back(Held{channel, std::vector<std::uint8_t>(d, d + rb->data_size), rb->recv_utime});
    const Imu kind = raw_kind(*p->ch, channel);
    if (kind == Imu::kAuto) return;  // another prefix's
    if (p->kind == Imu::kAuto) p->kind = kind;
    if (kind != p->kind) return;
    const int n = static_cast<int>(rb->data_size);
    auto take = [&](auto m) {
      if (m.decode(rb->data, 0, n) >= 0) p->utimes.push_back(m.utime);
    };
    if (p->ch->raw_thigh == channel) take(gyrogonio_lcm::raw_cluster_t{});
    else if (p->ch->raw_pair == channel) take(gyrogonio_lcm::raw_pair_t{});
    else if (p->ch->raw6_thigh == channel) take(gyrogonio_lcm::raw_imu_t{});
    else if (p->ch->raw6_pair == channel) take(gyrogonio_lcm::raw_imu_pair_t{});
  };
  std::vector<lcm_subscription_t*> subs;
  for (const Channels& c : all) {
    std::vector<const std::string*> names;
    if (probe.imu != Imu::kSixAxis) names.insert(names.end(), {&c.raw_thigh, &c.raw_shank, &c.raw_pair});
    if (probe.imu != Imu::kPlanar) names.insert(names.end(), {&c.raw6_thigh, &c.raw6_shank, &c.raw6_pair});
    for (const std::string* name : names) {
      subs.push_back(lcm_subscribe(in, name->c_str(), on, &probe));
      lcm_subscription_set_queue_capacity(subs.back(), 1000);
    }
  }
  auto done = [&] { return probe.kind != Imu::kAuto && probe.utimes.size() >= utimes_wanted; };
  while (!done() && !stop.requested() && wall_utime_us() < t_end) {
    if (lcm_handle_timeout(in, 100) < 0) {
      end_of_log = true;
      break;
    }
  }
  for (auto* sub : subs) lcm_unsubscribe(in, sub);
}

/// --sample-rate-hz 0: the median rate of the first 100 intervals of the thigh (or pair) stream, as
/// `estimate` takes it from a trial. Every raw message received meanwhile is kept in `held`.
/// Returns 0 when stopped (signal, --duration-s, the end of a log) before two samples arrived.
double measure_rate(lcm_t* in, const std::vector<Channels>& all, const StopOnSignals& stop, std::int64_t t_end,
                    bool& end_of_log, Probe& probe) {
  constexpr std::size_t kProbeSamples = 101;
  hold_raw(in, all, stop, t_end, end_of_log, probe, kProbeSamples);
  std::sort(probe.utimes.begin(), probe.utimes.end());
  std::vector<double> t_s;  // from the first: seconds since the epoch would lose the microseconds
  for (const std::int64_t u : probe.utimes)
    t_s.push_back(static_cast<double>(detail::sat_sub(u, probe.utimes.front())) * 1e-6);
  const double rate = io::median_rate_hz(t_s);
  return std::isfinite(rate) ? rate : 0.0;
}

/// What run_bridge hands to serve(): the open input and what it held back.
struct Session {
  LcmHandle& in;
  const std::string& in_url;
  bool from_log;
  const std::vector<Channels>& channels;
  const StopOnSignals& stop;
  std::int64_t t_end;
  bool end_of_log;
  std::vector<Held>& held;
  const io::TrialOptions& topts;
};

/// The estimator of one prefix: planar (AnyKneeEstimator) or 6-axis (SixAxisStepper).
template <class Sample>
auto make(const EstimatorOptions& o) {
  if constexpr (std::is_same_v<Sample, ImuSample<double>>) {
    return make_six_axis_estimator(o);
  } else {
    return make_estimator(o);
  }
}

/// One bridge per prefix on the session's input, planar or 6-axis (`Sample`), until a signal, --duration-s or
/// the end of a file:// log. With `may_switch` (planar, --imu auto, nothing heard yet) the RAW6 channels are
/// watched until the first prefix's first raw message: when it comes on RAW6, the planar bridges stop
/// (having published STATUS meanwhile, WAITING), the message is kept in the session's `held`, and serve()
/// returns true: the 6-axis bridges take over.
template <class Sample>
bool serve(BridgeOptions& o, const Session& ss, bool may_switch = false) {
  constexpr bool kSix = std::is_same_v<Sample, ImuSample<double>>;
  LcmHandle& in = ss.in;
  const std::string& in_url = ss.in_url;
  const bool from_log = ss.from_log;
  const std::vector<Channels>& channels = ss.channels;
  const StopOnSignals& stop = ss.stop;
  const std::int64_t t_end = ss.t_end;
  bool end_of_log = ss.end_of_log;
  std::vector<Held>& held = ss.held;
  const bool several = o.prefixes.size() > 1;
  {
    const std::string map_error = InputMap(ss.topts).map_error(kSix);
    if (!map_error.empty()) throw options::Error{options::kUsage, fmt::format("a {} stream: {}", kSix ? "6-axis" : "planar", map_error)};
  }
  BridgeParams bp;
  bp.rate_hz = o.est.rate_hz();
  bp.pair_tolerance_us = o.pair_tolerance_ms < 0 ? -1 : std::llround(o.pair_tolerance_ms * 1e3);
  bp.reorder_window_us = o.reorder_window_ms < 0 ? -1 : std::llround(o.reorder_window_ms * 1e3);
  bp.timeout_s = o.timeout_s;
  bp.status_period_s = o.status_period_s;
  auto est = make<Sample>(o.est);
  bp.validate();  // std::invalid_argument: exit 2 naming the option (run_guarded)
  const std::string method(method_name(est.method()));

  std::unique_ptr<LcmHandle> out;
  if (!o.publish_url.empty()) out = std::make_unique<LcmHandle>(o.publish_url);
  if (from_log && !out)
    throw options::Error{options::kUsage, "a file:// input log cannot be published to: give --publish-url "
                                  "(e.g. 'file:///tmp/estimates.lcmlog?mode=w')"};

  if (!(std::isfinite(o.state_period_s) && o.state_period_s > 0.0 && o.state_period_s <= 86400.0))
    throw options::Error{options::kUsage, fmt::format("--state-period-s {} is out of range: 0 < value <= 86400", o.state_period_s)};
  if (kSix && !o.state.empty())
    throw options::Error{options::kUsage, "--state is for planar streams (a 6-axis knee has no saved state yet); the input is "
                                  "6-axis (raw_imu_t)"};
  [[maybe_unused]] const options::EstimatorConfig spec = kSix ? options::EstimatorConfig{} : estimator_config(o.est);
  std::optional<std::int64_t> origin;
  bool loaded = false;
  if constexpr (!kSix) if (!o.state.empty() && std::filesystem::exists(o.state)) {
    origin = io::load_state(o.state, est, spec);  // exit 3, 4 or 2 (run_guarded)
    loaded = true;
  }

  // One bridge, with its own estimator, channels and STATUS, per prefix, all on the one LCM instance.
  using Bridge = LcmBridge<decltype(est), Sample>;
  std::vector<std::unique_ptr<Bridge>> bridges;
  for (std::size_t i = 0; i < channels.size(); ++i) {
    bridges.push_back(std::make_unique<Bridge>(in.get(), out ? out->get() : in.get(), channels[i], method,
                                               i == 0 ? std::move(est) : make<Sample>(o.est), bp,
                                               from_log ? ClockMode::kLog : ClockMode::kWall));
    bridges.back()->set_input_map(InputMap(ss.topts));
  }
  Bridge& first = *bridges.front();
  first.set_state_loaded(loaded);
  if (origin) first.core().set_time_origin_us(*origin);
  // The state is saved only once the estimator has seen a sample of this run (or was loaded): an idle
  // bridge never replaces a saved state with a fresh one.
  auto save = [&] {
    if (o.state.empty()) return;
    const auto t0 = first.core().time_origin_us();
    if (!t0) return;
    if constexpr (!kSix) io::save_state(o.state, first.core().estimator(), spec, t0);  // io::IoError: exit 4
  };
  if (!o.quiet && !o.state.empty())
    fmt::print(stderr, "gyrogonio bridge: state {}: {}\n", o.state,
               loaded ? "loaded (nulls and tilts resumed)" : "none yet, saved every --state-period-s");
  const std::int64_t save_us = std::llround(o.state_period_s * 1e6);
  std::int64_t next_save = wall_utime_us() + save_us;
  if (!o.quiet)
    for (const auto& b : bridges) {
      const auto& ch = b->channels();
      fmt::print(stderr, "gyrogonio bridge: method {}, {} + {} or {} -> {}, {}, {} (url '{}')\n", method,
                 b->thigh_channel(), b->shank_channel(), b->pair_channel(), ch.knee, ch.event, ch.status,
                 in_url.empty() ? "LCM default" : in_url);
    }

  // The messages the rate measurement held back, in the order they came.
  for (const Held& h : held) {
    lcm_recv_buf_t rb{};
    rb.data = const_cast<std::uint8_t*>(h.data.data());
    rb.data_size = static_cast<std::uint32_t>(h.data.size());
    rb.recv_utime = h.recv_utime;
    rb.lcm = in.get();
    for (auto& b : bridges) b->handle(h.channel, &rb);
  }
  held.clear();
  // The warnings of each STATUS (STATUS2.warning) also go to stderr, when they start and when they end.
  std::vector<std::string> warned(bridges.size());
  auto report_warnings = [&] {
    for (std::size_t i = 0; i < bridges.size(); ++i) {
      for (const auto& f : bridges[i]->take_plausibility_warnings())
        fmt::print(stderr, "gyrogonio bridge{}: warning: {}\n", several ? " " + o.prefixes[i] : "", f);
      const std::string& w = bridges[i]->warning();
      if (w == warned[i]) continue;
      const std::string who = several ? " " + o.prefixes[i] : "";
      if (!w.empty())
        fmt::print(stderr, "gyrogonio bridge{}: warning: {}\n", who, w);
      else
        fmt::print(stderr, "gyrogonio bridge{}: the rate is within 10 % of the nominal {} Hz again\n", who, bp.rate_hz);
      warned[i] = w;
    }
  };
  struct SixWatch {
    std::vector<Held>* held;
    const Channels* first;
    bool heard{false};
  } watch{&held, &channels.front()};
  std::vector<lcm_subscription_t*> watch_subs;
  if constexpr (!kSix) {
    if (may_switch) {
      auto on = [](const lcm_recv_buf_t* rb, const char* channel, void* u) {
        auto* w = static_cast<SixWatch*>(u);
        const auto* d = static_cast<const std::uint8_t*>(rb->data);
        w->held->push_back(Held{channel, std::vector<std::uint8_t>(d, d + rb->data_size), rb->recv_utime});
        if (raw_kind(*w->first, channel) == Imu::kSixAxis) w->heard = true;
      };
      for (const Channels& c : channels)
        for (const std::string* name : {&c.raw6_thigh, &c.raw6_shank, &c.raw6_pair}) {
          watch_subs.push_back(lcm_subscribe(in.get(), name->c_str(), on, &watch));
          lcm_subscription_set_queue_capacity(watch_subs.back(), 1000);
        }
    }
  }
  auto unwatch = [&] {
    for (auto* sub : watch_subs) lcm_unsubscribe(in.get(), sub);
    watch_subs.clear();
  };
  auto planar_heard = [&] {
    const auto& c = first.core();
    return c.health(Cluster::kThigh).received + c.health(Cluster::kShank).received + first.counters().malformed > 0;
  };
  bool switched = false;
  while (!end_of_log && !stop.requested() && wall_utime_us() < t_end) {
    const int r = first.step(100);  // handles a message of any prefix, then checks the first's clock
    if (!watch_subs.empty()) {
      if (watch.heard) {  // the first prefix's first raw message came on RAW6
        switched = true;
        break;
      }
      if (planar_heard()) {  // planar it is: RAW6 is no longer watched
        unwatch();
        held.clear();
      }
    }
    if (r >= 0)
      for (std::size_t i = 1; i < bridges.size(); ++i) bridges[i]->poll();
    report_warnings();
    if (!o.state.empty() && wall_utime_us() >= next_save) {
      save();
      next_save = wall_utime_us() + save_us;
    }
    if (r < 0) {
      if (stop.requested()) break;  // select() interrupted by the signal
      if (from_log) { end_of_log = true; break; }
      throw options::Error{options::kIo, fmt::format("LCM receive failed on '{}'", in_url)};
    }
  }
  unwatch();
  if (switched) return true;
  for (auto& b : bridges) b->publish_status();
  report_warnings();
  save();
  std::int64_t publish_failures = 0;
  for (std::size_t i = 0; i < bridges.size(); ++i) {
    const auto& b = *bridges[i];
    const auto& c = b.core();
    publish_failures += b.counters().publish_failures;
    if (o.quiet) continue;
    auto line = [](const char* name, const ClusterHealth& h) {
      fmt::print(stderr,
                 "  {}: received {}, dropped {}, duplicates {}, reordered {}, late {}, unpaired {}, "
                 "re-synchronisations {}\n", name, h.received, h.dropped, h.duplicates, h.reordered, h.late,
                 h.unpaired, h.resyncs);
    };
    fmt::print(stderr, "gyrogonio bridge{}: stopped ({}): {} estimates, {} re-initialisations, {} malformed, "
                       "{} publish failures\n",
               several ? " " + o.prefixes[i] : std::string(),
               end_of_log ? "end of log" : stop.requested() ? stop.signal_name() : "duration", c.estimates(),
               c.reinits(), b.counters().malformed, b.counters().publish_failures);
    line("thigh", c.health(Cluster::kThigh));
    line("shank", c.health(Cluster::kShank));
    if constexpr (kSix) {
      const HingeAxes a = c.estimator().axes();
      auto v = [](const std::array<double, 3>& x) { return fmt::format("({:.4f}, {:.4f}, {:.4f})", x[0], x[1], x[2]); };
      if (a.valid)
        fmt::print(stderr, "  hinge axes {}: thigh {}, shank {}\n",
                   o.est.params.six.thigh_hinge_axis.empty() ? "identified online, at the end" : "stated", v(a.thigh),
                   v(a.shank));
      else
        fmt::print(stderr, "  hinge axes identified online: not found yet (too little motion; estimates kUncertain)\n");
    }
  }
  for (std::size_t i = 0; i < bridges.size(); ++i) {
    const auto& c = bridges[i]->core();
    if (from_log && c.health(Cluster::kThigh).received == 0 && c.health(Cluster::kShank).received == 0 &&
        bridges[i]->counters().malformed == 0)
      no_message_of_prefix(file_url_path(in_url), channels[i], o.prefixes[i]);
  }
  if (publish_failures > 0)
    throw options::Error{options::kIo, fmt::format("{} messages could not be published", publish_failures)};
  return false;
}


void run_bridge(BridgeOptions o) {
  if (o.prefixes.empty()) o.prefixes.emplace_back(kDefaultPrefix);
  std::set<std::string> seen;
  for (const auto& p : o.prefixes) {
    if (!Channels::valid_prefix(p))
      throw options::Error{options::kUsage, fmt::format("--prefix '{}' is not UPPER_SNAKE ([A-Z][A-Z0-9_]*)", p)};
    if (!seen.insert(p).second) throw options::Error{options::kUsage, fmt::format("--prefix {} is given twice", p)};
  }
  const bool several = o.prefixes.size() > 1;
  if (several && !o.state.empty())
    throw options::Error{options::kUsage, "--state holds one estimator: it takes a single --prefix (run one bridge per leg "
                                  "to keep their states)"};
  // Every number below becomes microseconds or a deadline: out of range is a usage error naming
  // the option, never a trap (issue 12, class 2).
  auto range = [](const char* option, double v, double lo, double hi, bool auto_ok, const char* note) {
    if (!(std::isfinite(v) && ((v >= lo && v <= hi) || (auto_ok && v == -1.0))))
      throw options::Error{options::kUsage, fmt::format("{} {} is out of range: {} <= {} <= {}{}", option, v, lo,
                                                option + 2, hi, note)};
  };
  range("--pair-tolerance-ms", o.pair_tolerance_ms, 0.0, 3.6e6, true, " (or -1: auto)");
  range("--reorder-window-ms", o.reorder_window_ms, 0.0, 3.6e6, true, " (or -1: auto)");
  range("--timeout-s", o.timeout_s, 1e-6, 3600.0, false, "");
  range("--status-period-s", o.status_period_s, 1e-6, 3600.0, false, "");
  range("--duration-s", o.duration_s, 0.0, 1e9, false, " (0: until a signal)");
  options::apply_guard([&](io::FileGuard& g) {
    options::guard_common(g, o.in, o.config);
    const std::string in_url = resolve_lcm_url(o.lcm_url);
    if (is_file_url(in_url)) g.input(file_url_path(in_url), "the --lcm-url log");
    if (is_file_url(o.publish_url)) g.output(file_url_path(o.publish_url), "the --publish-url log");
    g.output(o.state, "--state");  // read at start and written: never one of the inputs
  });
  if (!(std::isfinite(o.est.rate_hz()) && o.est.rate_hz() >= 0.0 && o.est.rate_hz() <= 1e6))
    throw options::Error{options::kUsage, fmt::format("--sample-rate-hz {} is out of range: 0 (measure it) or 0 < rate <= 1e6",
                                              o.est.rate_hz())};
  // estimate's own conversion of the options, its limits from the method parameters
  const io::TrialOptions topts = o.in.to_trial_options(false, o.est.params.seg);
  std::vector<Channels> channels;
  for (const auto& p : o.prefixes) channels.push_back(Channels::from_prefix(p));
  const std::string in_url = resolve_lcm_url(o.lcm_url);
  const bool from_log = is_file_url(in_url);
  if (from_log) check_log(file_url_path(in_url));
  LcmHandle in(in_url);
  StopOnSignals stop;
  const std::int64_t t_end = o.duration_s > 0 ? wall_utime_us() + std::llround(o.duration_s * 1e6) : INT64_MAX;  // <= 1e15
  bool end_of_log = false;
  std::vector<Held> held;
  const Imu imu_opt = parse_imu(o.imu);
  Probe probe{&held, &channels.front(), imu_opt, Imu::kAuto, {}};
  const bool measured = o.est.rate_hz() == 0.0;
  if (measured) {
    // A saved state carries the rate its windows were sized for, as with `estimate --state-in`.
    if (!o.state.empty() && std::filesystem::exists(o.state)) {
      o.est.params.sample_rate_hz = io::state_sample_rate_hz(io::read_state_file(o.state), o.state);  // exit 3 or 4
    } else {
      const double rate = measure_rate(in.get(), channels, stop, t_end, end_of_log, probe);
      if (rate == 0.0) {
        if (from_log && held.empty()) no_message_of_prefix(file_url_path(in_url), channels.front(), o.prefixes.front());
        if (from_log)
          throw options::Error{options::kInputData, fmt::format("{}: fewer than two samples on {} or {}: no rate to measure "
                                                        "(give --sample-rate-hz)", file_url_path(in_url),
                                                        probe.kind == Imu::kSixAxis ? channels.front().raw6_thigh
                                                                                    : channels.front().raw_thigh,
                                                        probe.kind == Imu::kSixAxis ? channels.front().raw6_pair
                                                                                    : channels.front().raw_pair)};
        return;  // stopped before a rate could be measured
      }
      if (!(rate >= io::kMinDataRateHz && rate <= io::kMaxDataRateHz))
        throw options::Error{options::kInputData, fmt::format("--sample-rate-hz 0: the streams' measured rate {} Hz is not a knee "
                                                      "sensor's ({} to {} Hz): are the utimes in microseconds?", rate,
                                                      io::kMinDataRateHz, io::kMaxDataRateHz)};
      o.est.params.sample_rate_hz = rate;
    }
    if (!o.quiet)
      fmt::print(stderr, "gyrogonio bridge: --sample-rate-hz 0: {} {:.6g} Hz\n",
                 held.empty() ? "the saved state's rate" : "measured", o.est.rate_hz());
  }
  // --imu auto: the kind of the first raw message of the (first) prefix decides, for every prefix (known
  // here when the rate was measured; else the planar bridges run and hand over at a first RAW6 message).
  Imu imu = imu_opt == Imu::kAuto ? probe.kind : imu_opt;
  if (imu == Imu::kAuto) {
    // An axis map valid for 6-axis input only (x=ay,y=-az,z=-ax) says it is 6-axis. (A planar-only map
    // does not decide: should RAW6 come, the 6-axis bridge refuses the map by name.)
    const InputMap m(topts);
    if (!m.map_error(false).empty() && m.map_error(true).empty()) imu = Imu::kSixAxis;
  }
  const Session session{in, in_url, from_log, channels, stop, t_end, end_of_log, held, topts};
  auto say_six = [&](bool by_map) {
    if (!o.quiet && imu_opt == Imu::kAuto)
      fmt::print(stderr, "gyrogonio bridge: --imu auto: 6-axis input ({})\n",
                 by_map ? std::string("the axis maps are 6-axis ones")
                        : "the first raw message came on " + (held.empty() ? channels.front().raw6_thigh : held.front().channel));
  };
  if (imu == Imu::kSixAxis) {
    say_six(probe.kind != Imu::kSixAxis);
    serve<ImuSample<double>>(o, session);
  } else if (serve<ClusterSample<double>>(o, session, imu == Imu::kAuto)) {
    say_six(false);
    serve<ImuSample<double>>(o, session);
  }
}

void setup_bridge(CLI::App& app) {
  options::Command<BridgeOptions> cmd(
      app, "bridge",
      "Live knee estimates over LCM: subscribes to <PREFIX>_RAW_THIGH + <PREFIX>_RAW_SHANK (raw_cluster_t, "
      "paired by utime) and <PREFIX>_RAW (raw_pair_t), or for 6-axis IMUs <PREFIX>_RAW6_THIGH + <PREFIX>_RAW6_SHANK "
      "(raw_imu_t) and <PREFIX>_RAW6 (raw_imu_pair_t); publishes <PREFIX>_KNEE, <PREFIX>_EVENT and "
      "<PREFIX>_STATUS (1 Hz). Stops on SIGINT/SIGTERM (exit 0) or at the end of a file:// log.");
  CLI::App* sub = cmd.app();
  BridgeOptions* o = &cmd.options();
  sub->add_option("--lcm-url", o->lcm_url,
                  "LCM URL of the raw channels (default: $LCM_DEFAULT_URL, else LCM's udpm default)");
  sub->add_option("--publish-url", o->publish_url,
                  "LCM URL to publish on, if not the input's (needed when the input is a file:// log)");
  sub->add_option("--prefix", o->prefixes,
                  "Channel name prefix (UPPER_SNAKE); repeat it (--prefix LEFT --prefix RIGHT, or a list in --config) "
                  "for several legs: one estimator, one KNEE/EVENT/STATUS set per prefix")
      ->capture_default_str()->type_name("PREFIX");
  sub->add_option("--imu", o->imu,
                  "Raw input: planar (RAW_*: raw_cluster_t, raw_pair_t), 6axis (RAW6_*: raw_imu_t, raw_imu_pair_t; "
                  "docs/six-axis.md) or auto (the kind of the first raw message heard, for every prefix)")
      ->capture_default_str()->check(CLI::IsMember({"auto", "planar", "6axis"}));
  add_estimator_options(sub, o->est);
  // estimate's input options, by the same code (tools/options/input.hpp), but --map: a message has no columns.
  options::add_input_options(sub, o->in, false);
  sub->add_option("--pair-tolerance-ms", o->pair_tolerance_ms,
                  "Max utime difference of a thigh/shank pair, ms (-1: 0.4 sample periods)")
      ->capture_default_str();
  sub->add_option("--reorder-window-ms", o->reorder_window_ms,
                  "How long a sample waits for a late partner before it is unpaired, ms (-1: 2 sample periods)")
      ->capture_default_str();
  sub->add_option("--timeout-s", o->timeout_s, "A cluster silent this long is timed out, s (1e-6 to 3600)")->capture_default_str();
  sub->add_option("--status-period-s", o->status_period_s, "Period of <PREFIX>_STATUS, s (1e-6 to 3600)")->capture_default_str();
  sub->add_option("--duration-s", o->duration_s, "Stop after this long, s (0: run until a signal; at most 1e9)")
      ->capture_default_str();
  sub->add_flag("-q,--quiet", o->quiet, "No summary on stderr");
  sub->add_option("--state", o->state,
                  "Estimator state file (JSON, docs/state.md): loaded at start when it exists (refused when made "
                  "with another method, rate or parameters), saved atomically every --state-period-s and at exit; "
                  "STATUS.state_loaded says whether one was loaded");
  sub->add_option("--state-period-s", o->state_period_s, "How often --state is saved, s (host clock)")
      ->capture_default_str();
  cmd.add_config();
  cmd.run(run_bridge);
}

const cli::Registrar registrar{80, setup_bridge};

}  // namespace
}  // namespace gyrogonio::bridge
