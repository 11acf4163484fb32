// SPDX-License-Identifier: MIT
// `gyrogonio bridge`: raw sensor messages in, knee estimates, events and health out, over LCM.
#include "bridge/estimator_options.hpp"
#include "bridge/lcm_bridge.hpp"
#include "bridge/lcm_url.hpp"
#include "bridge/signals.hpp"
#include "gyrogonio/registry.hpp"
#include "io/errors.hpp"
#include "io/guard.hpp"
#include "io/lcmlog.hpp"
#include "io/trial.hpp"

#include <gyrogonio_lcm/raw_cluster_t.hpp>
#include <gyrogonio_lcm/raw_pair_t.hpp>

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <set>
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
  cli::InputOptions in;     ///< estimate's units, calibration, axis maps and tilt offsets (no --map)
  double pair_tolerance_ms{-1.0};
  double reorder_window_ms{-1.0};
  double timeout_s{0.5};
  double status_period_s{1.0};
  double duration_s{0.0};
  bool quiet{false};
  std::string config;
  std::string state;           ///< --state: loaded at start when it exists, saved periodically and at exit
  double state_period_s{10.0};
};

/// liblcm reads a file:// log itself and trusts its lengths: check the log first (io/lcmlog.hpp).
void check_log(const std::string& path) {
  io::LiblcmLogCheck c;
  try {
    c = io::check_log_for_liblcm(path);
  } catch (const io::IoError& e) {
    throw cli::Error{cli::kIo, e.what()};
  }
  if (c.unsafe)
    throw cli::Error{cli::kInputData, fmt::format("{}:{}: a corrupt event header that LCM's log reader cannot survive; "
                                                  "`gyrogonio estimate` reads the intact events", path, c.unsafe_reason)};
  // liblcm would stop there with a message of its own and drop the rest without a count: refuse
  // the log instead (a log that is only cut short it reads quietly up to the cut: a warning).
  if (c.corrupt)
    throw cli::Error{cli::kInputData, fmt::format("{}:byte {}: {}: LCM's log reader would stop here after {} event(s) "
                                                  "and drop the last {} byte(s); `gyrogonio estimate` skips the damage "
                                                  "and reads on", path, c.stop_offset, c.stop_reason, c.events,
                                                  c.unread_bytes)};
  if (c.events == 0)
    throw cli::Error{cli::kInputData, fmt::format("{}: no complete LCM event in the log{}", path,
                                                  c.stop_reason.empty() ? "" : " (" + c.stop_reason + ")")};
  if (!c.stop_reason.empty())
    cli::warn(fmt::format("{}:byte {}: {}: LCM's log reader stops here after {} event(s), and the last {} byte(s) are "
                          "not replayed (`gyrogonio estimate` skips the damage and reads on)",
                          path, c.stop_offset, c.stop_reason, c.events, c.unread_bytes));
  else if (c.unread_bytes > 0)
    cli::warn(fmt::format("{}: {} byte(s) before the first event are not LCM events: skipped", path, c.unread_bytes));
}

/// The raw channels' prefixes in a log ("" for none), to say which ones a wrong --prefix missed.
std::string prefixes_in_log(const std::string& path) {
  std::set<std::string> found;
  try {
    io::LcmLogReader log(path);
    io::LcmLogEvent ev;
    while (log.next(ev)) {
      for (std::string_view suffix : {"_RAW_THIGH", "_RAW_SHANK", "_RAW"}) {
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
  throw cli::Error{cli::kInputData,
                   fmt::format("{}: no message on {}, {} or {} (--prefix {}); {}", path, ch.raw_thigh, ch.raw_shank,
                               ch.raw_pair, prefix,
                               found.empty() ? std::string("the log has no raw channels of any prefix")
                                             : "the log's raw channels have the prefix(es) " + found)};
}

/// A raw message held back while --sample-rate-hz 0 measures the rate, handed to the bridge after.
struct Held {
  std::string channel;
  std::vector<std::uint8_t> data;
  std::int64_t recv_utime{};
};

/// --sample-rate-hz 0: the median rate of the first 100 intervals of the thigh (or pair) stream, as
/// `estimate` takes it from a trial. Every raw message received meanwhile is kept in `held`.
/// Returns 0 when stopped (signal, --duration-s, the end of a log) before two samples arrived.
double measure_rate(lcm_t* in, const std::vector<Channels>& all, const StopOnSignals& stop, std::int64_t t_end,
                    std::vector<Held>& held, bool& end_of_log) {
  const Channels& ch = all.front();  // the rate of the first prefix's streams; every prefix's messages are held
  struct Probe {
    std::vector<Held>* held;
    std::vector<std::int64_t> utimes;
    const Channels* ch;
  } probe{&held, {}, &ch};
  auto on = [](const lcm_recv_buf_t* rb, const char* channel, void* u) {
    auto* p = static_cast<Probe*>(u);
    const auto* d = static_cast<const std::uint8_t*>(rb->data);
    p->held->push_back(Held{channel, std::vector<std::uint8_t>(d, d + rb->data_size), rb->recv_utime});
    const int n = static_cast<int>(rb->data_size);
    if (p->ch->raw_thigh == channel) {
      gyrogonio_lcm::raw_cluster_t m;
      if (m.decode(rb->data, 0, n) >= 0) p->utimes.push_back(m.utime);
    } else if (p->ch->raw_pair == channel) {
      gyrogonio_lcm::raw_pair_t m;
      if (m.decode(rb->data, 0, n) >= 0) p->utimes.push_back(m.utime);
    }
  };
  std::vector<lcm_subscription_t*> subs;
  for (const Channels& c : all)
    for (const std::string* name : {&c.raw_thigh, &c.raw_shank, &c.raw_pair}) {
      subs.push_back(lcm_subscribe(in, name->c_str(), on, &probe));
      lcm_subscription_set_queue_capacity(subs.back(), 1000);
    }
  constexpr std::size_t kProbeSamples = 101;
  while (probe.utimes.size() < kProbeSamples && !stop.requested() && wall_utime_us() < t_end) {
    if (lcm_handle_timeout(in, 100) < 0) {
      end_of_log = true;
      break;
    }
  }
  for (auto* sub : subs) lcm_unsubscribe(in, sub);
  std::sort(probe.utimes.begin(), probe.utimes.end());
  std::vector<double> t_s;  // from the first: seconds since the epoch would lose the microseconds
  for (const std::int64_t u : probe.utimes)
    t_s.push_back(static_cast<double>(detail::sat_sub(u, probe.utimes.front())) * 1e-6);
  const double rate = io::median_rate_hz(t_s);
  return std::isfinite(rate) ? rate : 0.0;
}

void run_bridge(BridgeOptions o) {
  if (o.prefixes.empty()) o.prefixes.emplace_back(kDefaultPrefix);
  std::set<std::string> seen;
  for (const auto& p : o.prefixes) {
    if (!Channels::valid_prefix(p))
      throw cli::Error{cli::kUsage, fmt::format("--prefix '{}' is not UPPER_SNAKE ([A-Z][A-Z0-9_]*)", p)};
    if (!seen.insert(p).second) throw cli::Error{cli::kUsage, fmt::format("--prefix {} is given twice", p)};
  }
  const bool several = o.prefixes.size() > 1;
  if (several && !o.state.empty())
    throw cli::Error{cli::kUsage, "--state holds one estimator: it takes a single --prefix (run one bridge per leg "
                                  "to keep their states)"};
  // Every number below becomes microseconds or a deadline: out of range is a usage error naming
  // the option, never a trap (issue 12, class 2).
  auto range = [](const char* option, double v, double lo, double hi, bool auto_ok, const char* note) {
    if (!(std::isfinite(v) && ((v >= lo && v <= hi) || (auto_ok && v == -1.0))))
      throw cli::Error{cli::kUsage, fmt::format("{} {} is out of range: {} <= {} <= {}{}", option, v, lo,
                                                option + 2, hi, note)};
  };
  range("--pair-tolerance-ms", o.pair_tolerance_ms, 0.0, 3.6e6, true, " (or -1: auto)");
  range("--reorder-window-ms", o.reorder_window_ms, 0.0, 3.6e6, true, " (or -1: auto)");
  range("--timeout-s", o.timeout_s, 1e-6, 3600.0, false, "");
  range("--status-period-s", o.status_period_s, 1e-6, 3600.0, false, "");
  range("--duration-s", o.duration_s, 0.0, 1e9, false, " (0: until a signal)");
  cli::apply_guard([&](io::FileGuard& g) {
    cli::guard_common(g, o.in, o.config);
    const std::string in_url = resolve_lcm_url(o.lcm_url);
    if (is_file_url(in_url)) g.input(file_url_path(in_url), "the --lcm-url log");
    if (is_file_url(o.publish_url)) g.output(file_url_path(o.publish_url), "the --publish-url log");
    g.output(o.state, "--state");  // read at start and written: never one of the inputs
  });
  if (!(std::isfinite(o.est.rate_hz()) && o.est.rate_hz() >= 0.0 && o.est.rate_hz() <= 1e6))
    throw cli::Error{cli::kUsage, fmt::format("--sample-rate-hz {} is out of range: 0 (measure it) or 0 < rate <= 1e6",
                                              o.est.rate_hz())};
  const io::TrialOptions topts = o.in.to_trial_options(false);  // estimate's own conversion of the options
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
  const bool measured = o.est.rate_hz() == 0.0;
  if (measured) {
    // A saved state carries the rate its windows were sized for, as with `estimate --state-in`.
    if (!o.state.empty() && std::filesystem::exists(o.state)) {
      try {
        o.est.params.sample_rate_hz = io::state_sample_rate_hz(io::read_state_file(o.state), o.state);
      } catch (const io::InputError& e) {
        throw cli::Error{cli::kInputData, e.what()};
      } catch (const io::IoError& e) {
        throw cli::Error{cli::kIo, e.what()};
      }
    } else {
      const double rate = measure_rate(in.get(), channels, stop, t_end, held, end_of_log);
      if (rate == 0.0) {
        if (from_log && held.empty()) no_message_of_prefix(file_url_path(in_url), channels.front(), o.prefixes.front());
        if (from_log)
          throw cli::Error{cli::kInputData, fmt::format("{}: fewer than two samples on {} or {}: no rate to measure "
                                                        "(give --sample-rate-hz)", file_url_path(in_url),
                                                        channels.front().raw_thigh, channels.front().raw_pair)};
        return;  // stopped before a rate could be measured
      }
      if (!(rate >= io::kMinDataRateHz && rate <= io::kMaxDataRateHz))
        throw cli::Error{cli::kInputData, fmt::format("--sample-rate-hz 0: the streams' measured rate {} Hz is not a knee "
                                                      "sensor's ({} to {} Hz): are the utimes in microseconds?", rate,
                                                      io::kMinDataRateHz, io::kMaxDataRateHz)};
      o.est.params.sample_rate_hz = rate;
    }
    if (!o.quiet)
      fmt::print(stderr, "gyrogonio bridge: --sample-rate-hz 0: {} {:.6g} Hz\n",
                 held.empty() ? "the saved state's rate" : "measured", o.est.rate_hz());
  }
  BridgeParams bp;
  bp.rate_hz = o.est.rate_hz();
  bp.pair_tolerance_us = o.pair_tolerance_ms < 0 ? -1 : std::llround(o.pair_tolerance_ms * 1e3);
  bp.reorder_window_us = o.reorder_window_ms < 0 ? -1 : std::llround(o.reorder_window_ms * 1e3);
  bp.timeout_s = o.timeout_s;
  bp.status_period_s = o.status_period_s;
  auto est = make_estimator(o.est);
  try {
    bp.validate();
  } catch (const std::invalid_argument& e) {
    throw cli::Error{cli::kUsage, e.what()};
  }
  const std::string method(method_name(est.method()));

  std::unique_ptr<LcmHandle> out;
  if (!o.publish_url.empty()) out = std::make_unique<LcmHandle>(o.publish_url);
  if (from_log && !out)
    throw cli::Error{cli::kUsage, "a file:// input log cannot be published to: give --publish-url "
                                  "(e.g. 'file:///tmp/estimates.lcmlog?mode=w')"};

  if (!(std::isfinite(o.state_period_s) && o.state_period_s > 0.0 && o.state_period_s <= 86400.0))
    throw cli::Error{cli::kUsage, fmt::format("--state-period-s {} is out of range: 0 < value <= 86400", o.state_period_s)};
  const io::StateSpec spec = estimator_spec(o.est);
  std::optional<std::int64_t> origin;
  bool loaded = false;
  if (!o.state.empty() && std::filesystem::exists(o.state)) {
    try {
      origin = io::load_state(o.state, est, spec);
    } catch (const io::InputError& e) {
      throw cli::Error{cli::kInputData, e.what()};
    } catch (const io::IoError& e) {
      throw cli::Error{cli::kIo, e.what()};
    } catch (const std::invalid_argument& e) {
      throw cli::Error{cli::kUsage, e.what()};
    }
    loaded = true;
  }

  // One bridge, with its own estimator, channels and STATUS, per prefix, all on the one LCM instance.
  using Bridge = LcmBridge<AnyKneeEstimator<double>>;
  std::vector<std::unique_ptr<Bridge>> bridges;
  for (std::size_t i = 0; i < channels.size(); ++i) {
    bridges.push_back(std::make_unique<Bridge>(in.get(), out ? out->get() : in.get(), channels[i], method,
                                               i == 0 ? std::move(est) : make_estimator(o.est), bp,
                                               from_log ? ClockMode::kLog : ClockMode::kWall));
    bridges.back()->set_input_map(InputMap(topts));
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
    try {
      io::save_state(o.state, first.core().estimator(), spec, t0);
    } catch (const io::IoError& e) {
      throw cli::Error{cli::kIo, e.what()};
    }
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
                 ch.raw_thigh, ch.raw_shank, ch.raw_pair, ch.knee, ch.event, ch.status,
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
  while (!end_of_log && !stop.requested() && wall_utime_us() < t_end) {
    const int r = first.step(100);  // handles a message of any prefix, then checks the first's clock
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
      throw cli::Error{cli::kIo, fmt::format("LCM receive failed on '{}'", in_url)};
    }
  }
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
  }
  for (std::size_t i = 0; i < bridges.size(); ++i) {
    const auto& c = bridges[i]->core();
    if (from_log && c.health(Cluster::kThigh).received == 0 && c.health(Cluster::kShank).received == 0 &&
        bridges[i]->counters().malformed == 0)
      no_message_of_prefix(file_url_path(in_url), channels[i], o.prefixes[i]);
  }
  if (publish_failures > 0)
    throw cli::Error{cli::kIo, fmt::format("{} messages could not be published", publish_failures)};
}

void setup_bridge(CLI::App& app) {
  auto o = std::make_shared<BridgeOptions>();
  auto* sub = app.add_subcommand(
      "bridge",
      "Live knee estimates over LCM: subscribes to <PREFIX>_RAW_THIGH + <PREFIX>_RAW_SHANK (raw_cluster_t, "
      "paired by utime) and <PREFIX>_RAW (raw_pair_t); publishes <PREFIX>_KNEE, <PREFIX>_EVENT and "
      "<PREFIX>_STATUS (1 Hz). Stops on SIGINT/SIGTERM (exit 0) or at the end of a file:// log.");
  sub->add_option("--lcm-url", o->lcm_url,
                  "LCM URL of the raw channels (default: $LCM_DEFAULT_URL, else LCM's udpm default)");
  sub->add_option("--publish-url", o->publish_url,
                  "LCM URL to publish on, if not the input's (needed when the input is a file:// log)");
  sub->add_option("--prefix", o->prefixes,
                  "Channel name prefix (UPPER_SNAKE); repeat it (--prefix LEFT --prefix RIGHT, or a list in --config) "
                  "for several legs: one estimator, one KNEE/EVENT/STATUS set per prefix")
      ->capture_default_str()->type_name("PREFIX");
  add_estimator_options(sub, o->est);
  // estimate's input options, by the same code (tools/cli/common.hpp), but --map: a message has no columns.
  cli::add_input_options(sub, o->in);
  sub->remove_option(sub->get_option("--map"));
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
  cli::add_config_option(sub, o->config);
  sub->callback([sub, o] {
    cli::apply_config(sub, o->config);
    run_bridge(*o);
  });
}

const cli::Registrar registrar{80, setup_bridge};

}  // namespace
}  // namespace gyrogonio::bridge
