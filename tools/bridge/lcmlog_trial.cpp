// SPDX-License-Identifier: MIT
// ".lcmlog" trials: an LCM event log (read by io::LcmLogReader, not liblcm) of raw messages read as a
// trial, so `estimate` and `eval` take what a rig recorded with lcm-logger. Registered with
// io::register_trial_loader; the pairing is the bridge's own (BridgeCore), so a log gives the
// estimator exactly the samples the live bridge would have.
//
// Reads raw_cluster_t on <P>_RAW_THIGH / <P>_RAW_SHANK and raw_pair_t on <P>_RAW for a single
// prefix <P> (found in the log; several prefixes are an error). t_s counts from the whole second
// at or before the first paired utime. The input options apply as in the live bridge
// (bridge/input_map.hpp: units, --calibration on the raw counts, axis maps, tilt offsets); a column
// map does not (a log has no columns). As in the live
// bridge, undecodable raw messages are skipped and counted, and a cluster that times out (by the
// logged receive times) and resumes restarts the estimator (io::Trial::restarts).
#include "bridge/bridge_core.hpp"
#include "bridge/input_map.hpp"
#include "io/errors.hpp"
#include "io/lcmlog.hpp"
#include "io/trial.hpp"

#include <gyrogonio/knee.hpp>
#include <gyrogonio_lcm/raw_cluster_t.hpp>
#include <gyrogonio_lcm/raw_pair_t.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace gyrogonio::bridge {
namespace {

/// Not an estimator: records each pair BridgeCore forms, in order, and where BridgeCore restarted
/// the estimator (a cluster that timed out and resumed: the live bridge's REINIT).
struct PairRecorder {
  io::Trial* trial;
  std::vector<std::uint64_t>* offsets;
  const std::uint64_t* current;
  bool restart_pending{false};
  KneeOutput<double> update(double t_s, const ClusterSample<double>& th, const ClusterSample<double>& sh) {
    if (restart_pending) trial->restarts.push_back(trial->t_s.size());
    restart_pending = false;
    offsets->push_back(*current);
    trial->t_s.push_back(t_s);
    trial->thigh.push_back(th);
    trial->shank.push_back(sh);
    return {};
  }
  void reset() noexcept { restart_pending = true; }
};

struct NullSink {
  void estimate(const Estimate&) noexcept {}
  void event(const Event&) noexcept {}
  void status(const Status&) noexcept {}
};

bool ends_with(std::string_view s, std::string_view suffix, std::string_view& prefix) {
  if (s.size() <= suffix.size() || !s.ends_with(suffix)) return false;
  prefix = s.substr(0, s.size() - suffix.size());
  return true;
}

std::string where(const std::string& path, std::uint64_t offset) {
  return fmt::format("{}:byte {}", path, offset);
}

std::string describe_damage(const io::LcmLogDamage& d) {
  if (d.regions == 0) return {};
  return fmt::format("; {} of its bytes are not LCM events, first at byte {} ({})", d.bytes, d.first_offset,
                     d.first_reason);
}

io::Trial load_lcmlog_trial(const std::string& path, const io::TrialOptions& opts) {
  if (!opts.column_map.empty())
    throw io::InputError(path, 1, 1, "an .lcmlog holds raw_cluster_t/raw_pair_t messages, not columns: --map does not apply");
  const InputMap map(opts);
  const bool cal = map.calibrated();
  // The log is read by io::LcmLogReader, never by liblcm (which trusts the declared lengths).
  // Pass 1: which prefix, and the sample rate (from the first 1000 thigh or pair utimes), which
  // sets the pairing tolerances as in the bridge.
  std::set<std::string> prefixes;
  std::vector<double> first_t_s;
  io::LcmLogEvent ev;
  io::LcmLogDamage pass1_damage;
  {
    io::LcmLogReader log(path);
    gyrogonio_lcm::raw_cluster_t cm{};
    gyrogonio_lcm::raw_pair_t pm{};
    while (log.next(ev)) {
      std::string_view p;
      const int n = static_cast<int>(ev.data.size());
      const bool thigh = ends_with(ev.channel, "_RAW_THIGH", p);
      const bool pair = !thigh && ends_with(ev.channel, "_RAW", p);
      if (thigh || pair || ends_with(ev.channel, "_RAW_SHANK", p)) prefixes.emplace(p);
      if (first_t_s.size() >= 1000) continue;
      if (thigh && cm.decode(ev.data.data(), 0, n) >= 0) first_t_s.push_back(static_cast<double>(cm.utime) * 1e-6);
      if (pair && pm.decode(ev.data.data(), 0, n) >= 0) first_t_s.push_back(static_cast<double>(pm.utime) * 1e-6);
    }
    pass1_damage = log.damage();
  }
  if (prefixes.empty()) {
    throw io::InputError(path, 1, 1, "no raw channels (<PREFIX>_RAW_THIGH, <PREFIX>_RAW_SHANK or <PREFIX>_RAW) in the log" +
                                         describe_damage(pass1_damage));
  }
  if (prefixes.size() > 1) {
    std::string list;
    for (const auto& p : prefixes) list += (list.empty() ? "" : ", ") + p;
    throw io::InputError(path, 1, 1, "raw channels of several prefixes in one log (" + list + "): split it with lcm-logfilter");
  }
  const std::string prefix = *prefixes.begin();
  const std::string ch_thigh = prefix + "_RAW_THIGH", ch_shank = prefix + "_RAW_SHANK", ch_pair = prefix + "_RAW";

  io::Trial trial;
  trial.path = path;
  BridgeParams bp;
  std::sort(first_t_s.begin(), first_t_s.end());
  const double rate = io::median_rate_hz(first_t_s);
  bp.rate_hz = std::isfinite(rate) && rate > 0 && rate <= 1e6 ? rate : 100.0;
  // A log has no deadline: wait as long as the queue allows for a late partner.
  bp.reorder_window_us = std::llround(100e6 / bp.rate_hz);
  std::vector<std::uint64_t> offsets;  // byte offset of the event that completed each pair
  std::uint64_t current = 0;
  BridgeCore<PairRecorder> core(PairRecorder{&trial, &offsets, &current}, bp);
  NullSink sink;
  gyrogonio_lcm::raw_cluster_t cm{};
  gyrogonio_lcm::raw_pair_t pm{};
  io::LcmLogReader log(path);
  std::size_t malformed = 0;
  std::uint64_t first_malformed = 0;
  while (log.next(ev)) {
    current = ev.offset;
    // The live bridge's clock: the event's timestamp is the host receive time lcm-logger recorded,
    // and the bridge checks its timeouts at least every 100 ms of it; checking them at every event,
    // before it is handled, times out the same silences (all but those within 100 ms of
    // --timeout-s), so a publisher restart after a silence restarts the estimator here too.
    core.poll(ev.timestamp, sink);
    const int n = static_cast<int>(ev.data.size());
    if (ev.channel == ch_thigh || ev.channel == ch_shank) {
      const auto src = cm.decode(ev.data.data(), 0, n) < 0
                           ? std::nullopt
                           : InputMap::source(cal, cm.has_raw, cm.raw_counts, cm.ax_g, cm.ay_g, cm.gz_dps);
      if (!src) {  // undecodable, or no raw counts to calibrate
        if (malformed++ == 0) first_malformed = ev.offset;
        continue;
      }
      const Cluster c = ev.channel == ch_thigh ? Cluster::kThigh : Cluster::kShank;
      core.on_sample(c, RawSample{cm.utime, cm.seq, *src}, ev.timestamp, sink);
    } else if (ev.channel == ch_pair) {
      const bool ok = pm.decode(ev.data.data(), 0, n) >= 0;
      const auto th = ok ? InputMap::source(cal, pm.has_raw, &pm.raw_counts[0], pm.thigh_ax_g, pm.thigh_ay_g, pm.thigh_gz_dps)
                         : std::nullopt;
      const auto sh = ok ? InputMap::source(cal, pm.has_raw, &pm.raw_counts[3], pm.shank_ax_g, pm.shank_ay_g, pm.shank_gz_dps)
                         : std::nullopt;
      if (!th || !sh) {
        if (malformed++ == 0) first_malformed = ev.offset;
        continue;
      }
      core.on_pair(pm.utime, pm.seq, *th, *sh, ev.timestamp, sink);
    }
  }
  if (trial.t_s.empty())
    throw io::InputError(path, 1, 1, malformed == 0 ? std::string("no thigh/shank pairs in the log")
                                                    : fmt::format("no thigh/shank pairs in the log; {} raw message(s) did "
                                                                  "not decode, the first at byte {}", malformed,
                                                                  first_malformed));

  auto& st = trial.stats;
  // As the bridge does: a raw message that does not decode as its channel's type is skipped and
  // counted (the bridge's STATUS.malformed).
  if (malformed > 0)
    st.notes.push_back(fmt::format("{}: {} raw message(s) did not decode as their channel's type (wrong type on the "
                                   "channel?){}, first here: skipped, as the bridge skips them",
                                   where(path, first_malformed), malformed,
                                   cal ? " or carried no raw counts for --calibration" : ""));
  if (!trial.restarts.empty())
    st.notes.push_back(fmt::format("{}: {} publisher restart(s) after a silence of --timeout-s (0.5 s of receive time): "
                                   "the estimator restarts there, as the live bridge re-initialises (REINIT), first at "
                                   "t_s = {}", path, trial.restarts.size(), trial.t_s[trial.restarts.front()]));
  const io::LcmLogDamage& dmg = log.damage();
  if (dmg.regions > 0) {
    st.notes.push_back(fmt::format(
        "{}: {} byte(s) in {} damaged region(s) are not LCM events and were skipped, first here ({}){}: the samples "
        "they held are lost", where(path, dmg.first_offset), dmg.bytes, dmg.regions, dmg.first_reason,
        dmg.truncated ? "; the log is cut short" : ""));
  }
  for (const Cluster c : {Cluster::kThigh, Cluster::kShank}) {
    const ClusterHealth& h = core.health(c);
    if (h.dropped > 0 || h.unpaired > 0)
      st.notes.push_back(fmt::format("{}: {}: {} sample(s) missing by sequence number, {} without a partner: not in "
                                     "the trial", path, c == Cluster::kThigh ? "thigh" : "shank", h.dropped, h.unpaired));
  }
  st.rows = trial.t_s.size();
  for (std::size_t i = 0; i < trial.t_s.size(); ++i) {
    trial.thigh[i] = map.apply(Cluster::kThigh, trial.thigh[i]);
    trial.shank[i] = map.apply(Cluster::kShank, trial.shank[i]);
    for (const auto* s : {&trial.thigh[i], &trial.shank[i]}) {
      const double v[3] = {s->ax_g, s->ay_g, s->gz_dps};
      if (std::isfinite(s->ax_g) && std::isfinite(s->ay_g) && std::hypot(s->ax_g, s->ay_g) < kMinPlausibleAccelNormG &&
          st.no_direction++ == 0)
        st.first_no_direction = where(path, offsets[i]);
      for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(v[k])) {
          if (st.nonfinite++ == 0) st.first_nonfinite = where(path, offsets[i]);
          continue;
        }
        if (std::abs(v[k]) >= (k < 2 ? opts.accel_range_g : opts.gyro_range_dps) && st.out_of_range++ == 0)
          st.first_out_of_range = where(path, offsets[i]);
        if (std::abs(v[k]) > (k < 2 ? 50.0 : 20000.0) && st.implausible++ == 0)
          st.first_implausible = where(path, offsets[i]);
      }
    }
    if (i > 0) {
      const double dt = trial.t_s[i] - trial.t_s[i - 1];
      st.min_dt_s = std::min(st.min_dt_s, dt);
      if (dt > opts.max_gap_s) {
        if (st.gaps++ == 0) st.first_gap = where(path, offsets[i]);
        st.max_gap_s = std::max(st.max_gap_s, dt);
      }
    }
  }
  return trial;  // load_trial itself reports a required reference as missing
}

const bool registered = [] {
  io::register_trial_loader(".lcmlog", &load_lcmlog_trial);
  return true;
}();

}  // namespace
}  // namespace gyrogonio::bridge
