// `gyrogonio bridge`: raw sensor messages in, knee estimates, events and health out, over LCM.
#include "bridge/estimator_options.hpp"
#include "bridge/lcm_bridge.hpp"
#include "bridge/lcm_url.hpp"
#include "bridge/signals.hpp"
#include "gyrogonio/registry.hpp"
#include "io/errors.hpp"
#include "io/guard.hpp"
#include "io/lcmlog.hpp"

#include <fmt/core.h>

#include <cmath>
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
  std::string prefix{kDefaultPrefix};
  EstimatorOptions est;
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

void run_bridge(const BridgeOptions& o) {
  if (!Channels::valid_prefix(o.prefix))
    throw cli::Error{cli::kUsage, fmt::format("--prefix '{}' is not UPPER_SNAKE ([A-Z][A-Z0-9_]*)", o.prefix)};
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
    g.input(o.config, "--config");
    const std::string in_url = resolve_lcm_url(o.lcm_url);
    if (is_file_url(in_url)) g.input(file_url_path(in_url), "the --lcm-url log");
    if (is_file_url(o.publish_url)) g.output(file_url_path(o.publish_url), "the --publish-url log");
    g.output(o.state, "--state");  // read at start and written: never one of the inputs
  });
  BridgeParams bp;
  auto est = make_estimator(o.est);
  bp.rate_hz = o.est.rate_hz();
  bp.pair_tolerance_us = o.pair_tolerance_ms < 0 ? -1 : std::llround(o.pair_tolerance_ms * 1e3);
  bp.reorder_window_us = o.reorder_window_ms < 0 ? -1 : std::llround(o.reorder_window_ms * 1e3);
  bp.timeout_s = o.timeout_s;
  bp.status_period_s = o.status_period_s;
  try {
    bp.validate();
  } catch (const std::invalid_argument& e) {
    throw cli::Error{cli::kUsage, e.what()};
  }
  const std::string method(method_name(est.method()));

  const std::string in_url = resolve_lcm_url(o.lcm_url);
  if (is_file_url(in_url)) check_log(file_url_path(in_url));
  LcmHandle in(in_url);
  std::unique_ptr<LcmHandle> out;
  if (!o.publish_url.empty()) out = std::make_unique<LcmHandle>(o.publish_url);
  const bool from_log = is_file_url(in_url);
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

  LcmBridge<AnyKneeEstimator<double>> bridge(in.get(), out ? out->get() : in.get(), Channels::from_prefix(o.prefix),
                                             method, std::move(est), bp,
                                             from_log ? ClockMode::kLog : ClockMode::kWall);
  bridge.set_state_loaded(loaded);
  if (origin) bridge.core().set_time_origin_us(*origin);
  // The state is saved only once the estimator has seen a sample of this run (or was loaded): an idle
  // bridge never replaces a saved state with a fresh one.
  auto save = [&] {
    if (o.state.empty()) return;
    const auto t0 = bridge.core().time_origin_us();
    if (!t0) return;
    try {
      io::save_state(o.state, bridge.core().estimator(), spec, t0);
    } catch (const io::IoError& e) {
      throw cli::Error{cli::kIo, e.what()};
    }
  };
  if (!o.quiet && !o.state.empty())
    fmt::print(stderr, "gyrogonio bridge: state {}: {}\n", o.state,
               loaded ? "loaded (nulls and tilts resumed)" : "none yet, saved every --state-period-s");
  const std::int64_t save_us = std::llround(o.state_period_s * 1e6);
  std::int64_t next_save = wall_utime_us() + save_us;
  const auto& ch = bridge.channels();
  if (!o.quiet)
    fmt::print(stderr, "gyrogonio bridge: method {}, {} + {} or {} -> {}, {}, {} (url '{}')\n", method,
               ch.raw_thigh, ch.raw_shank, ch.raw_pair, ch.knee, ch.event, ch.status,
               in_url.empty() ? "LCM default" : in_url);

  StopOnSignals stop;
  const std::int64_t t_end = o.duration_s > 0 ? wall_utime_us() + std::llround(o.duration_s * 1e6) : INT64_MAX;  // <= 1e15
  bool end_of_log = false;
  while (!stop.requested() && wall_utime_us() < t_end) {
    const int r = bridge.step(100);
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
  bridge.publish_status();
  save();
  const auto& c = bridge.core();
  if (!o.quiet) {
    auto line = [](const char* name, const ClusterHealth& h) {
      fmt::print(stderr,
                 "  {}: received {}, dropped {}, duplicates {}, reordered {}, late {}, unpaired {}\n", name,
                 h.received, h.dropped, h.duplicates, h.reordered, h.late, h.unpaired);
    };
    fmt::print(stderr, "gyrogonio bridge: stopped ({}): {} estimates, {} re-initialisations, {} malformed, "
                       "{} publish failures\n",
               end_of_log ? "end of log" : stop.requested() ? stop.signal_name() : "duration", c.estimates(),
               c.reinits(), bridge.counters().malformed, bridge.counters().publish_failures);
    line("thigh", c.health(Cluster::kThigh));
    line("shank", c.health(Cluster::kShank));
  }
  if (bridge.counters().publish_failures > 0)
    throw cli::Error{cli::kIo, fmt::format("{} messages could not be published", bridge.counters().publish_failures)};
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
  sub->add_option("--prefix", o->prefix, "Channel name prefix (UPPER_SNAKE)")->capture_default_str();
  add_estimator_options(sub, o->est);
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
