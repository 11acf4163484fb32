// SPDX-License-Identifier: MIT
// `gyrogonio replay TRIAL.csv`: a recorded trial published as raw LCM messages, so a rig can be
// rehearsed without hardware. A 6-axis trial goes out as raw_imu_t on <P>_RAW6_THIGH + <P>_RAW6_SHANK
// (or raw_imu_pair_t on <P>_RAW6), all six axes of each board.
#include "bridge/channels.hpp"
#include "bridge/lcm_bridge.hpp"
#include "bridge/lcm_url.hpp"
#include "bridge/signals.hpp"
#include "options/command.hpp"
#include "options/guard.hpp"
#include "gyrogonio/registry.hpp"
#include "io/errors.hpp"
#include "io/trial.hpp"

#include <gyrogonio_lcm/raw_cluster_t.hpp>
#include <gyrogonio_lcm/raw_imu_pair_t.hpp>
#include <gyrogonio_lcm/raw_imu_t.hpp>
#include <gyrogonio_lcm/raw_pair_t.hpp>

#include <fmt/core.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

namespace gyrogonio::bridge {
namespace {

struct ReplayOptions {
  std::string trial;
  std::string lcm_url;
  std::string prefix{kDefaultPrefix};
  std::string layout{"clusters"};
  std::string time_base{"now"};
  double speed{1.0};
  double max_rate_hz{0.0};
  double delay_s{0.0};
  bool quiet{false};
  options::InputOptions in;
};

template <class Msg>
void publish(lcm_t* lcm, const std::string& channel, const Msg& m, std::array<std::uint8_t, 512>& buf) {
  const int n = m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  if (n < 0 || lcm_publish(lcm, channel.c_str(), buf.data(), static_cast<unsigned>(n)) != 0)
    throw options::Error{options::kIo, "LCM publish failed on " + channel};
}

void run_replay(const ReplayOptions& o) {
  if (!Channels::valid_prefix(o.prefix))
    throw options::Error{options::kUsage, fmt::format("--prefix '{}' is not UPPER_SNAKE ([A-Z][A-Z0-9_]*)", o.prefix)};
  // Each becomes a std::chrono duration: a speed of 1e-300 overflowed it and replayed instantly.
  if (!(std::isfinite(o.speed) && (o.speed == 0 || (o.speed >= 1e-3 && o.speed <= 1e6))))
    throw options::Error{options::kUsage,
                     fmt::format("--speed {} is out of range: 0 (as fast as possible) or 0.001 <= speed <= 1e6", o.speed)};
  if (!(std::isfinite(o.max_rate_hz) && o.max_rate_hz >= 0 && o.max_rate_hz <= 1e7))
    throw options::Error{options::kUsage, fmt::format("--max-rate-hz {} is out of range: 0 (no cap) <= max-rate-hz <= 1e7",
                                              o.max_rate_hz)};
  if (!(std::isfinite(o.delay_s) && o.delay_s >= 0 && o.delay_s <= 86400))
    throw options::Error{options::kUsage, fmt::format("--delay-s {} is out of range: 0 <= delay-s <= 86400", o.delay_s)};
  const bool pair_layout = o.layout == "pair";
  // A file:// URL is a log replay writes: never over the trial or the calibration it reads.
  options::apply_guard([&](io::FileGuard& g) {
    options::guard_trials(g, {o.trial});
    g.input(o.in.calibration, "--calibration");
    const std::string url = resolve_lcm_url(o.lcm_url);
    if (is_file_url(url)) g.output(file_url_path(url), "the --lcm-url log");
  });

  // Read as `estimate` reads it (exit 3 or 4 from run_guarded); replay has no method parameters: the
  // default limits.
  const io::TrialOptions topts = o.in.to_trial_options(false, SegmentParams{});
  const io::Trial t = io::load_trial(o.trial, topts);
  if (t.size() == 0) throw options::Error{options::kInputData, o.trial + ": no samples"};
  for (const auto& w : io::describe(t.stats, topts)) options::warn(w);
  // Trial time becomes µs on the wire: beyond ±9.2e12 s it does not fit an int64.
  if (!(std::abs(t.t_s.front()) < 9e12 && std::abs(t.t_s.back()) < 9e12))
    throw options::Error{options::kInputData, fmt::format("{}: t_s {} does not fit a utime in microseconds", o.trial,
                                                  std::abs(t.t_s.front()) > std::abs(t.t_s.back()) ? t.t_s.front() : t.t_s.back())};

  const std::string url = resolve_lcm_url(o.lcm_url);
  LcmHandle lcm(url);
  const Channels ch = Channels::from_prefix(o.prefix);

  // utime = base + t_s in µs. "now": the current time rounded down to a whole second, so the
  // bridge (which counts from whole seconds) sees the trial's own t_s.
  std::int64_t base_us = 0;
  if (o.time_base == "now") base_us = wall_utime_us() / 1'000'000 * 1'000'000;

  StopOnSignals stop;
  using clock = std::chrono::steady_clock;
  if (o.delay_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(o.delay_s));
  const auto start = clock::now();
  auto next_allowed = start;
  const auto min_interval = o.max_rate_hz > 0 ? std::chrono::duration_cast<clock::duration>(
                                                    std::chrono::duration<double>(1.0 / o.max_rate_hz))
                                              : clock::duration::zero();
  std::array<std::uint8_t, 512> buf{};
  gyrogonio_lcm::raw_cluster_t cm{};
  gyrogonio_lcm::raw_pair_t pm{};
  gyrogonio_lcm::raw_imu_t im{};
  gyrogonio_lcm::raw_imu_pair_t ipm{};
  const bool six = t.six_axis();
  std::size_t published = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (stop.requested()) break;
    auto due = next_allowed;
    if (o.speed > 0) {
      const auto at = start + std::chrono::duration_cast<clock::duration>(
                                  std::chrono::duration<double>((t.t_s[i] - t.t_s[0]) / o.speed));
      if (at > due) due = at;
    }
    if (due > clock::now()) std::this_thread::sleep_until(due);
    next_allowed = clock::now() + min_interval;

    const std::int64_t utime = base_us + std::llround(t.t_s[i] * 1e6);
    const auto seq = static_cast<std::int64_t>(i);
    if (six && pair_layout) {
      const ImuSample<double>& a = t.thigh6[i];
      const ImuSample<double>& b = t.shank6[i];
      ipm.utime = utime;
      ipm.seq = seq;
      ipm.thigh_ax_g = a.ax_g;
      ipm.thigh_ay_g = a.ay_g;
      ipm.thigh_az_g = a.az_g;
      ipm.thigh_gx_dps = a.gx_dps;
      ipm.thigh_gy_dps = a.gy_dps;
      ipm.thigh_gz_dps = a.gz_dps;
      ipm.shank_ax_g = b.ax_g;
      ipm.shank_ay_g = b.ay_g;
      ipm.shank_az_g = b.az_g;
      ipm.shank_gx_dps = b.gx_dps;
      ipm.shank_gy_dps = b.gy_dps;
      ipm.shank_gz_dps = b.gz_dps;
      publish(lcm.get(), ch.raw6_pair, ipm, buf);
      ++published;
    } else if (six) {
      im.utime = utime;
      im.seq = seq;
      for (int c = 0; c < 2; ++c) {
        const ImuSample<double>& a = c == 0 ? t.thigh6[i] : t.shank6[i];
        im.ax_g = a.ax_g;
        im.ay_g = a.ay_g;
        im.az_g = a.az_g;
        im.gx_dps = a.gx_dps;
        im.gy_dps = a.gy_dps;
        im.gz_dps = a.gz_dps;
        publish(lcm.get(), c == 0 ? ch.raw6_thigh : ch.raw6_shank, im, buf);
      }
      published += 2;
    } else if (pair_layout) {
      pm.utime = utime;
      pm.seq = seq;
      pm.thigh_ax_g = t.thigh[i].ax_g;
      pm.thigh_ay_g = t.thigh[i].ay_g;
      pm.thigh_gz_dps = t.thigh[i].gz_dps;
      pm.shank_ax_g = t.shank[i].ax_g;
      pm.shank_ay_g = t.shank[i].ay_g;
      pm.shank_gz_dps = t.shank[i].gz_dps;
      publish(lcm.get(), ch.raw_pair, pm, buf);
      ++published;
    } else {
      cm.utime = utime;
      cm.seq = seq;
      cm.ax_g = t.thigh[i].ax_g;
      cm.ay_g = t.thigh[i].ay_g;
      cm.gz_dps = t.thigh[i].gz_dps;
      publish(lcm.get(), ch.raw_thigh, cm, buf);
      cm.ax_g = t.shank[i].ax_g;
      cm.ay_g = t.shank[i].ay_g;
      cm.gz_dps = t.shank[i].gz_dps;
      publish(lcm.get(), ch.raw_shank, cm, buf);
      published += 2;
    }
  }
  const double secs = std::chrono::duration<double>(clock::now() - start).count();
  if (!o.quiet)
    fmt::print(stderr, "gyrogonio replay: {} messages ({} samples of {}) on {} in {:.3f} s\n", published,
               pair_layout ? published : published / 2, o.trial,
               six ? (pair_layout ? ch.raw6_pair : ch.raw6_thigh + " + " + ch.raw6_shank)
                   : (pair_layout ? ch.raw_pair : ch.raw_thigh + " + " + ch.raw_shank),
               secs);
  if (stop.requested()) throw options::Error{options::kInterrupted, fmt::format("replay interrupted ({})", stop.signal_name())};
}

void setup_replay(CLI::App& app) {
  options::Command<ReplayOptions> cmd(
      app, "replay", "Publish a trial as raw LCM messages (raw_cluster_t on <PREFIX>_RAW_THIGH and <PREFIX>_RAW_SHANK, "
                "or raw_pair_t on <PREFIX>_RAW; a 6-axis trial as raw_imu_t on <PREFIX>_RAW6_THIGH and "
                "<PREFIX>_RAW6_SHANK, or raw_imu_pair_t on <PREFIX>_RAW6) at real time, at --speed X, or as fast as "
                "possible (--speed 0) paced by --max-rate-hz");
  CLI::App* sub = cmd.app();
  ReplayOptions* o = &cmd.options();
  sub->add_option("trial", o->trial, "Trial file (.csv, or anything load_trial reads)")->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--lcm-url", o->lcm_url, "LCM URL (default: $LCM_DEFAULT_URL, else LCM's udpm default)");
  sub->add_option("--prefix", o->prefix, "Channel name prefix (UPPER_SNAKE)")->capture_default_str();
  sub->add_option("--layout", o->layout, "clusters: one channel per cluster; pair: both in one raw_pair_t")
      ->check(CLI::IsMember({"clusters", "pair"}))->capture_default_str();
  sub->add_option("--time-base", o->time_base,
                  "utime = base + t_s: now (current time, whole seconds) or trial (t_s itself)")
      ->check(CLI::IsMember({"now", "trial"}))->capture_default_str();
  sub->add_option("--speed", o->speed, "Playback speed: 1 real time, 2 twice as fast (0.001 to 1e6), 0 as fast as possible")
      ->capture_default_str();
  sub->add_option("--max-rate-hz", o->max_rate_hz,
                  "Pacing: at most this many samples per second, whatever the speed (0: no cap). Unpaced "
                  "bursts overflow UDP buffers.")
      ->capture_default_str();
  sub->add_option("--delay-s", o->delay_s, "Wait this long before the first sample (lets subscribers join), s")
      ->capture_default_str();
  sub->add_flag("-q,--quiet", o->quiet, "No summary on stderr");
  options::add_input_options(sub, o->in);
  cmd.run(run_replay);
}

const cli::Registrar registrar{85, setup_replay};

}  // namespace
}  // namespace gyrogonio::bridge
