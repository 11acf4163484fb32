// SPDX-License-Identifier: MIT
// ".lcmlog" trials: an LCM event log (read by io::LcmLogReader, not liblcm) of raw messages read as a
// trial, so `estimate` and `eval` take what a rig recorded with lcm-logger. Registered with
// io::register_trial_loader; the pairing is the bridge's own (BridgeCore), so a log gives the
// estimator exactly the samples the live bridge would have.
//
// Reads raw_cluster_t on <P>_RAW_THIGH / <P>_RAW_SHANK and raw_pair_t on <P>_RAW for a single
// prefix <P> (found in the log; several prefixes are an error), or, as a 6-axis trial, raw_imu_t on
// <P>_RAW6_THIGH / <P>_RAW6_SHANK and raw_imu_pair_t on <P>_RAW6: the kind of the log's first raw
// message, as the bridge's --imu auto decides (messages of the other kind are skipped and counted). t_s counts from the whole second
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
#include <gyrogonio_lcm/raw_imu_pair_t.hpp>
#include <gyrogonio_lcm/raw_imu_t.hpp>
#include <gyrogonio_lcm/raw_pair_t.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace gyrogonio::bridge {
namespace {

/// Not an estimator: records each pair BridgeCore forms, in order, and where BridgeCore restarted
/// the estimator (a cluster that timed out and resumed: the live bridge's REINIT). `Sample`: planar
/// (ClusterSample, into Trial::thigh/shank) or 6-axis (ImuSample, into Trial::thigh6/shank6).
template <class Sample>
struct PairRecorder {
  io::Trial* trial;
  std::vector<std::uint64_t>* offsets;
  const std::uint64_t* current;
  bool restart_pending{false};
  KneeOutput<double> update(const BasicKneeSample<Sample>& s) {
    if (restart_pending) trial->restarts.push_back(trial->t_s.size());
    restart_pending = false;
    offsets->push_back(*current);
    trial->t_s.push_back(s.t_s);
    if constexpr (std::is_same_v<Sample, ImuSample<double>>) {
      trial->thigh6.push_back(s.thigh);
      trial->shank6.push_back(s.shank);
    } else {
      trial->thigh.push_back(s.thigh);
      trial->shank.push_back(s.shank);
    }
    return {};
  }
  void reset() noexcept { restart_pending = true; }
};

/// The raw channels of one kind: planar (raw_cluster_t, raw_pair_t) or 6-axis (raw_imu_t, raw_imu_pair_t).
struct RawKind {
  bool six;
  const char* thigh;
  const char* shank;
  const char* pair;
};
constexpr RawKind kPlanar{false, "_RAW_THIGH", "_RAW_SHANK", "_RAW"};
constexpr RawKind kSixAxis{true, "_RAW6_THIGH", "_RAW6_SHANK", "_RAW6"};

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

/// The prefix and kind of a raw channel's name; false when it is none.
bool raw_channel(std::string_view channel, std::string_view& prefix, bool& six, bool& thigh, bool& pair) {
  for (const RawKind& k : {kPlanar, kSixAxis}) {
    for (const char* suffix : {k.thigh, k.shank, k.pair}) {
      if (ends_with(channel, suffix, prefix)) {
        six = k.six;
        thigh = suffix == k.thigh;
        pair = suffix == k.pair;
        return true;
      }
    }
  }
  return false;
}

std::string describe_damage(const io::LcmLogDamage& d) {
  if (d.regions == 0) return {};
  return fmt::format("; {} of its bytes are not LCM events, first at byte {} ({})", d.bytes, d.first_offset,
                     d.first_reason);
}

struct Channels3 {
  std::string thigh, shank, pair;
};

/// What pass 2 counted besides the trial itself.
struct LoadCounts {
  std::size_t malformed{0};
  std::uint64_t first_malformed{0};
  ClusterHealth health[2]{};
};

/// Non-finite, out-of-range (flagged as saturated) and implausible values of one sample, `n` values of
/// which the first `n_accel` are accelerometer axes: counted as the CSV reader counts them.
template <class Where>
void check_values(const double* v, int n, int n_accel, const io::TrialOptions& opts, io::InputStats& st,
                  const Where& at) {
  for (int k = 0; k < n; ++k) {
    if (!std::isfinite(v[k])) {
      if (st.nonfinite++ == 0) st.first_nonfinite = at();
      continue;
    }
    if (std::abs(v[k]) >= (k < n_accel ? opts.accel_range_g : opts.gyro_range_dps) && st.out_of_range++ == 0)
      st.first_out_of_range = at();
    if (std::abs(v[k]) > (k < n_accel ? 50.0 : 20000.0) && st.implausible++ == 0) st.first_implausible = at();
  }
}

/// Pass 2: every raw message of one kind through the bridge's own BridgeCore, clocked by the logged
/// receive times, into `trial` (raw values: the input options are applied after). Returns the damage.
template <class Sample>
io::LcmLogDamage read_pairs(const std::string& path, const Channels3& ch, bool cal, const BridgeParams& bp,
                            io::Trial& trial, std::vector<std::uint64_t>& offsets, LoadCounts& counts) {
  constexpr bool kSix = std::is_same_v<Sample, ImuSample<double>>;
  std::uint64_t current = 0;
  BridgeCore<PairRecorder<Sample>, 256, Sample> core(PairRecorder<Sample>{&trial, &offsets, &current}, bp);
  NullSink sink;
  std::conditional_t<kSix, gyrogonio_lcm::raw_imu_t, gyrogonio_lcm::raw_cluster_t> cm{};
  std::conditional_t<kSix, gyrogonio_lcm::raw_imu_pair_t, gyrogonio_lcm::raw_pair_t> pm{};
  io::LcmLogReader log(path);
  io::LcmLogEvent ev;
  auto malformed = [&] {
    if (counts.malformed++ == 0) counts.first_malformed = ev.offset;
  };
  while (log.next(ev)) {
    current = ev.offset;
    // The live bridge's clock: the event's timestamp is the host receive time lcm-logger recorded,
    // and the bridge checks its timeouts at least every 100 ms of it; checking them at every event,
    // before it is handled, times out the same silences (all but those within 100 ms of
    // --timeout-s), so a publisher restart after a silence restarts the estimator here too.
    core.poll(ev.timestamp, sink);
    const int n = static_cast<int>(ev.data.size());
    if (ev.channel == ch.thigh || ev.channel == ch.shank) {
      std::optional<Sample> src;
      if (cm.decode(ev.data.data(), 0, n) >= 0) {
        if constexpr (kSix) {
          src = InputMap::source6(cal, cm.has_raw, cm.raw_counts,
                                  {cm.ax_g, cm.ay_g, cm.az_g, cm.gx_dps, cm.gy_dps, cm.gz_dps});
        } else {
          src = InputMap::source(cal, cm.has_raw, cm.raw_counts, cm.ax_g, cm.ay_g, cm.gz_dps);
        }
      }
      if (!src) {  // undecodable, or no raw counts to calibrate
        malformed();
        continue;
      }
      const Cluster c = ev.channel == ch.thigh ? Cluster::kThigh : Cluster::kShank;
      core.on_sample(c, BasicRawSample<Sample>{cm.utime, cm.seq, *src}, ev.timestamp, sink);
    } else if (ev.channel == ch.pair) {
      std::optional<Sample> th, sh;
      if (pm.decode(ev.data.data(), 0, n) >= 0) {
        if constexpr (kSix) {
          th = InputMap::source6(cal, pm.has_raw, &pm.raw_counts[0],
                                 {pm.thigh_ax_g, pm.thigh_ay_g, pm.thigh_az_g, pm.thigh_gx_dps, pm.thigh_gy_dps,
                                  pm.thigh_gz_dps});
          sh = InputMap::source6(cal, pm.has_raw, &pm.raw_counts[6],
                                 {pm.shank_ax_g, pm.shank_ay_g, pm.shank_az_g, pm.shank_gx_dps, pm.shank_gy_dps,
                                  pm.shank_gz_dps});
        } else {
          th = InputMap::source(cal, pm.has_raw, &pm.raw_counts[0], pm.thigh_ax_g, pm.thigh_ay_g, pm.thigh_gz_dps);
          sh = InputMap::source(cal, pm.has_raw, &pm.raw_counts[3], pm.shank_ax_g, pm.shank_ay_g, pm.shank_gz_dps);
        }
      }
      if (!th || !sh) {
        malformed();
        continue;
      }
      core.on_pair(pm.utime, pm.seq, *th, *sh, ev.timestamp, sink);
    }
  }
  counts.health[0] = core.health(Cluster::kThigh);
  counts.health[1] = core.health(Cluster::kShank);
  return log.damage();
}

io::Trial load_lcmlog_trial(const std::string& path, const io::TrialOptions& opts) {
  if (!opts.column_map.empty())
    throw io::InputError(path, 1, 1, "an .lcmlog holds raw messages (raw_cluster_t, raw_pair_t, raw_imu_t, raw_imu_pair_t), "
                                     "not columns: --map does not apply");
  const InputMap map(opts);
  const bool cal = map.calibrated();
  // The log is read by io::LcmLogReader, never by liblcm (which trusts the declared lengths).
  // Pass 1: which prefix, and the sample rate (from the first 1000 thigh or pair utimes), which
  // sets the pairing tolerances as in the bridge.
  std::set<std::string> prefixes;
  std::vector<double> first_t_s[2];  // planar, 6-axis
  std::optional<bool> six;           // the kind of the first raw message
  std::size_t other_kind = 0;        // raw messages of the other kind: skipped
  io::LcmLogEvent ev;
  io::LcmLogDamage pass1_damage;
  {
    io::LcmLogReader log(path);
    gyrogonio_lcm::raw_cluster_t cm{};
    gyrogonio_lcm::raw_pair_t pm{};
    gyrogonio_lcm::raw_imu_t im{};
    gyrogonio_lcm::raw_imu_pair_t ipm{};
    while (log.next(ev)) {
      std::string_view p;
      bool is_six = false, thigh = false, pair = false;
      if (!raw_channel(ev.channel, p, is_six, thigh, pair)) continue;
      prefixes.emplace(p);
      if (!six) six = is_six;
      other_kind += is_six != *six;
      auto& ts = first_t_s[is_six ? 1 : 0];
      if (ts.size() >= 1000 || !(thigh || pair)) continue;
      const int n = static_cast<int>(ev.data.size());
      const std::uint8_t* d = ev.data.data();
      std::optional<std::int64_t> u;
      if (!is_six && thigh && cm.decode(d, 0, n) >= 0) u = cm.utime;
      if (!is_six && pair && pm.decode(d, 0, n) >= 0) u = pm.utime;
      if (is_six && thigh && im.decode(d, 0, n) >= 0) u = im.utime;
      if (is_six && pair && ipm.decode(d, 0, n) >= 0) u = ipm.utime;
      if (u) ts.push_back(static_cast<double>(*u) * 1e-6);
    }
    pass1_damage = log.damage();
  }
  if (prefixes.empty()) {
    throw io::InputError(path, 1, 1, "no raw channels (<PREFIX>_RAW_THIGH, <PREFIX>_RAW_SHANK or <PREFIX>_RAW; "
                                     "<PREFIX>_RAW6_THIGH, <PREFIX>_RAW6_SHANK or <PREFIX>_RAW6) in the log" +
                                         describe_damage(pass1_damage));
  }
  if (prefixes.size() > 1) {
    std::string list;
    for (const auto& p : prefixes) list += (list.empty() ? "" : ", ") + p;
    throw io::InputError(path, 1, 1, "raw channels of several prefixes in one log (" + list + "): split it with lcm-logfilter");
  }
  const std::string prefix = *prefixes.begin();
  const RawKind& kind = *six ? kSixAxis : kPlanar;
  const std::string map_error = map.map_error(kind.six);
  if (!map_error.empty())
    throw std::invalid_argument(fmt::format("{}: {} log: {}", path, kind.six ? "a 6-axis" : "a planar", map_error));

  io::Trial trial;
  trial.path = path;
  BridgeParams bp;
  auto& ts = first_t_s[kind.six ? 1 : 0];
  std::sort(ts.begin(), ts.end());
  const double rate = io::median_rate_hz(ts);
  bp.rate_hz = std::isfinite(rate) && rate > 0 && rate <= 1e6 ? rate : 100.0;
  // A log has no deadline: wait as long as the queue allows for a late partner.
  bp.reorder_window_us = std::llround(100e6 / bp.rate_hz);
  std::vector<std::uint64_t> offsets;  // byte offset of the event that completed each pair
  LoadCounts counts;
  const Channels3 ch{prefix + kind.thigh, prefix + kind.shank, prefix + kind.pair};
  const io::LcmLogDamage dmg = kind.six ? read_pairs<ImuSample<double>>(path, ch, cal, bp, trial, offsets, counts)
                                        : read_pairs<ClusterSample<double>>(path, ch, cal, bp, trial, offsets, counts);
  if (trial.t_s.empty())
    throw io::InputError(path, 1, 1, counts.malformed == 0
                                         ? std::string("no thigh/shank pairs in the log")
                                         : fmt::format("no thigh/shank pairs in the log; {} raw message(s) did not "
                                                       "decode, the first at byte {}", counts.malformed,
                                                       counts.first_malformed));

  auto& st = trial.stats;
  // As the bridge does: a raw message that does not decode as its channel's type is skipped and
  // counted (the bridge's STATUS.malformed).
  if (counts.malformed > 0)
    st.notes.push_back(fmt::format("{}: {} raw message(s) did not decode as their channel's type (wrong type on the "
                                   "channel?){}, first here: skipped, as the bridge skips them",
                                   where(path, counts.first_malformed), counts.malformed,
                                   cal ? " or carried no raw counts for --calibration" : ""));
  if (other_kind > 0)
    st.notes.push_back(fmt::format("{}: {} message(s) on the {} raw channels skipped: the log's first raw message "
                                   "makes it a {} trial (as the bridge's --imu auto decides)", path, other_kind,
                                   kind.six ? "planar" : "6-axis", kind.six ? "6-axis" : "planar"));
  if (!trial.restarts.empty())
    st.notes.push_back(fmt::format("{}: {} publisher restart(s) after a silence of --timeout-s (0.5 s of receive time): "
                                   "the estimator restarts there, as the live bridge re-initialises (REINIT), first at "
                                   "t_s = {}", path, trial.restarts.size(), trial.t_s[trial.restarts.front()]));
  if (dmg.regions > 0) {
    st.notes.push_back(fmt::format(
        "{}: {} byte(s) in {} damaged region(s) are not LCM events and were skipped, first here ({}){}: the samples "
        "they held are lost", where(path, dmg.first_offset), dmg.bytes, dmg.regions, dmg.first_reason,
        dmg.truncated ? "; the log is cut short" : ""));
  }
  for (const Cluster c : {Cluster::kThigh, Cluster::kShank}) {
    const ClusterHealth& h = counts.health[c == Cluster::kThigh ? 0 : 1];
    if (h.dropped > 0 || h.unpaired > 0)
      st.notes.push_back(fmt::format("{}: {}: {} sample(s) missing by sequence number, {} without a partner: not in "
                                     "the trial", path, c == Cluster::kThigh ? "thigh" : "shank", h.dropped, h.unpaired));
  }
  st.rows = trial.t_s.size();
  if (kind.six) {
    trial.thigh.resize(trial.size());
    trial.shank.resize(trial.size());
  }
  for (std::size_t i = 0; i < trial.t_s.size(); ++i) {
    if (kind.six) {
      // As the CSV reader reads a 6-axis row: all six axes converted, the planar columns their ax, ay, gz.
      trial.thigh6[i] = map.apply6(Cluster::kThigh, trial.thigh6[i]);
      trial.shank6[i] = map.apply6(Cluster::kShank, trial.shank6[i]);
      for (const auto* s : {&trial.thigh6[i], &trial.shank6[i]}) {
        const double v[6] = {s->ax_g, s->ay_g, s->az_g, s->gx_dps, s->gy_dps, s->gz_dps};
        const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        if (std::isfinite(norm) && norm < kMinPlausibleAccelNormG && st.no_direction++ == 0)
          st.first_no_direction = where(path, offsets[i]);
        check_values(v, 6, 3, opts, st, [&] { return where(path, offsets[i]); });
      }
      trial.thigh[i] = {trial.thigh6[i].ax_g, trial.thigh6[i].ay_g, trial.thigh6[i].gz_dps};
      trial.shank[i] = {trial.shank6[i].ax_g, trial.shank6[i].ay_g, trial.shank6[i].gz_dps};
    } else {
      trial.thigh[i] = map.apply(Cluster::kThigh, trial.thigh[i]);
      trial.shank[i] = map.apply(Cluster::kShank, trial.shank[i]);
      for (const auto* s : {&trial.thigh[i], &trial.shank[i]}) {
        const double v[3] = {s->ax_g, s->ay_g, s->gz_dps};
        if (std::isfinite(s->ax_g) && std::isfinite(s->ay_g) && std::hypot(s->ax_g, s->ay_g) < kMinPlausibleAccelNormG &&
            st.no_direction++ == 0)
          st.first_no_direction = where(path, offsets[i]);
        check_values(v, 3, 2, opts, st, [&] { return where(path, offsets[i]); });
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
