// SPDX-License-Identifier: MIT
// Bridge faults, through the real LCM transport (lcm_bridge.hpp) with no network: the input is a
// file:// log written here (replayed at full speed, exact counts) or, where a fault needs host
// time to pass (timeouts), a memq:// bus the script publishes on with real pauses; the bridge's
// output is decoded back from memq://.
// Faults: a publisher restart (sequence numbers from 0 again, with and without a pause longer
// than the timeout), one cluster silent, a burst at 10× the nominal rate, malformed and
// wrong-type messages on every input channel, and LCM URLs that cannot be opened. In each the
// bridge keeps running, its status message reports the state, and it recovers.
#include "bridge/lcm_bridge.hpp"
#include "bridge/lcm_url.hpp"

#include <gyrogonio/methods.hpp>
#include <lcm/eventlog.h>

#include <catch2/catch_test_macros.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

using namespace gyrogonio;
using namespace gyrogonio::bridge;
namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kT0 = 1'700'000'000'000'000;  // µs, a whole second
constexpr std::int64_t kPeriod = 10'000;             // 100 Hz

ClusterSample<double> cluster(double tilt_deg, double rate_dps) {
  const double r = tilt_deg * M_PI / 180.0;
  return {std::cos(r), -std::sin(r), rate_dps};
}

/// A log of raw messages with chosen receive times.
class LogWriter {
 public:
  explicit LogWriter(const fs::path& p) : path_(p), log_(lcm_eventlog_create(p.c_str(), "w")) { REQUIRE(log_); }
  ~LogWriter() { close(); }
  void close() {
    if (log_) lcm_eventlog_destroy(log_);
    log_ = nullptr;
  }
  void bytes(const std::string& channel, std::int64_t recv_us, const std::vector<std::uint8_t>& data) {
    lcm_eventlog_event_t e{};
    e.eventnum = n_++;
    e.timestamp = recv_us;
    e.channellen = static_cast<std::int32_t>(channel.size());
    e.datalen = static_cast<std::int32_t>(data.size());
    e.channel = const_cast<char*>(channel.c_str());
    e.data = const_cast<std::uint8_t*>(data.data());
    REQUIRE(lcm_eventlog_write_event(log_, &e) == 0);
  }
  template <class Msg>
  void msg(const std::string& channel, std::int64_t recv_us, const Msg& m) {
    std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
    REQUIRE(m.encode(b.data(), 0, static_cast<int>(b.size())) == static_cast<int>(b.size()));
    bytes(channel, recv_us, b);
  }
  void sample(const std::string& channel, std::int64_t utime, std::int64_t seq, const ClusterSample<double>& s,
              std::int64_t recv_us) {
    gyrogonio_lcm::raw_cluster_t m{};
    m.utime = utime;
    m.seq = seq;
    m.ax_g = s.ax_g;
    m.ay_g = s.ay_g;
    m.gz_dps = s.gz_dps;
    msg(channel, recv_us, m);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
  lcm_eventlog_t* log_;
  std::int64_t n_{0};
};

/// The bridge reading a log, publishing on memq, with what it published decoded.
struct Result {
  std::vector<gyrogonio_lcm::knee_t> knees;
  std::vector<gyrogonio_lcm::knee_event_t> events;
  std::vector<gyrogonio_lcm::bridge_status_t> statuses;
  TransportCounters counters{};
  int count(std::int8_t type, std::int8_t cluster = -1) const {
    int n = 0;
    for (const auto& e : events) n += e.type == type && (cluster < 0 || e.cluster == cluster);
    return n;
  }
};

Result run_bridge(const fs::path& log, const Channels& ch, Method m = Method::F) {
  Result r;
  LcmHandle in("file://" + log.string() + "?speed=0");
  LcmHandle out("memq://");
  auto sub = [&](const std::string& c, auto* vec) {
    using V = std::remove_pointer_t<decltype(vec)>;
    auto* s = lcm_subscribe(
        out.get(), c.c_str(),
        [](const lcm_recv_buf_t* rb, const char*, void* u) {
          typename V::value_type v;
          if (v.decode(rb->data, 0, static_cast<int>(rb->data_size)) >= 0) static_cast<V*>(u)->push_back(v);
        },
        vec);
    lcm_subscription_set_queue_capacity(s, 100000);
  };
  sub(ch.knee, &r.knees);
  sub(ch.event, &r.events);
  sub(ch.status, &r.statuses);
  {
    LcmBridge<AnyKneeEstimator<double>> bridge(in.get(), out.get(), ch, std::string(method_name(m)),
                                               AnyKneeEstimator<double>(m, KneeParams{}, 100.0), BridgeParams{},
                                               ClockMode::kLog);
    long steps = 0;
    while (bridge.step(0) >= 0) {
      while (lcm_handle_timeout(out.get(), 0) > 0) {
      }
      REQUIRE(++steps < 10'000'000);
    }
    bridge.publish_status();
    r.counters = bridge.counters();
  }
  while (lcm_handle_timeout(out.get(), 0) > 0) {
  }
  return r;
}

/// The same bridge live on memq:// (host clock): messages are published with real pauses where
/// the script says so, so that timeouts and status periods elapse in host time.
struct Paced {
  std::string channel;
  std::vector<std::uint8_t> data;
  std::int64_t sleep_us_before{0};
};

template <class Msg>
std::vector<std::uint8_t> encoded(const Msg& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

std::vector<std::uint8_t> raw(std::int64_t utime, std::int64_t seq, const ClusterSample<double>& s) {
  gyrogonio_lcm::raw_cluster_t m{};
  m.utime = utime;
  m.seq = seq;
  m.ax_g = s.ax_g;
  m.ay_g = s.ay_g;
  m.gz_dps = s.gz_dps;
  return encoded(m);
}

Result run_live(const std::vector<Paced>& script, const Channels& ch) {
  Result r;
  LcmHandle bus("memq://");
  auto sub = [&](const std::string& c, auto* vec) {
    using V = std::remove_pointer_t<decltype(vec)>;
    auto* s = lcm_subscribe(
        bus.get(), c.c_str(),
        [](const lcm_recv_buf_t* rb, const char*, void* u) {
          typename V::value_type v;
          if (v.decode(rb->data, 0, static_cast<int>(rb->data_size)) >= 0) static_cast<V*>(u)->push_back(v);
        },
        vec);
    lcm_subscription_set_queue_capacity(s, 100000);
  };
  sub(ch.knee, &r.knees);
  sub(ch.event, &r.events);
  sub(ch.status, &r.statuses);
  BridgeParams bp;
  bp.timeout_s = 0.2;
  bp.status_period_s = 0.05;
  LcmBridge<AnyKneeEstimator<double>> bridge(bus.get(), bus.get(), ch, "F", AnyKneeEstimator<double>(Method::F, KneeParams{}, 100.0),
                                             bp, ClockMode::kWall);
  for (const Paced& p : script) {
    const std::int64_t until = wall_utime_us() + p.sleep_us_before;
    do {
      while (bridge.step(0) > 0) {
      }
    } while (wall_utime_us() < until);
    REQUIRE(lcm_publish(bus.get(), p.channel.c_str(), p.data.data(), static_cast<unsigned>(p.data.size())) == 0);
    while (bridge.step(0) > 0) {
    }
  }
  while (bridge.step(0) > 0) {
  }
  bridge.publish_status();
  while (lcm_handle_timeout(bus.get(), 0) > 0) {
  }
  r.counters = bridge.counters();
  return r;
}

struct Scratch {
  fs::path dir;
  explicit Scratch(const std::string& name) : dir(fs::path(GYROGONIO_BINARY_DIR) / "reliability-bridge" / name) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() { fs::remove_all(dir); }
};

const Channels kCh = Channels::from_prefix("REL");

/// A still leg at thigh 10°, shank 40°: knee 30°, gyro offsets nulled by method F.
void still_pair(LogWriter& w, std::int64_t k, std::int64_t seq, std::int64_t recv_offset_us = 0,
                bool thigh = true, bool shank = true) {
  const std::int64_t u = kT0 + k * kPeriod;
  if (thigh) w.sample(kCh.raw_thigh, u, seq, cluster(10.0, 0.5), u + recv_offset_us + 300);
  if (shank) w.sample(kCh.raw_shank, u, seq, cluster(40.0, -0.3), u + recv_offset_us + 500);
}

const gyrogonio_lcm::bridge_status_t& last_status(const Result& r) {
  REQUIRE(!r.statuses.empty());
  return r.statuses.back();
}

}  // namespace

TEST_CASE("bridge: a publisher restart is followed through", "[reliability][bridge]") {
  Scratch s("restart");
  SECTION("seq from 0 again without a pause: the window restarts, nothing is lost") {
    LogWriter w(s.dir / "in.lcmlog");
    for (std::int64_t k = 0; k < 300; ++k) still_pair(w, k, 1000 + k);
    for (std::int64_t k = 300; k < 600; ++k) still_pair(w, k, k - 300);  // the sensor rebooted its counter
    w.close();
    const Result r = run_bridge(w.path(), kCh);
    CHECK(r.knees.size() == 600);
    const auto& st = last_status(r);
    CHECK(st.thigh.received == 600);
    CHECK(st.shank.received == 600);
    CHECK(st.thigh.late == 0);
    CHECK(st.state == gyrogonio_lcm::bridge_status_t::RUNNING);
    CHECK(std::abs(r.knees.back().knee_deg - 30.0) < 0.5);
  }
  SECTION("restart after a silence longer than the timeout: TIMEOUT, RESUMED, REINIT, then RUNNING") {
    // Live on memq: the timeout is host time (0.2 s here), so the silence is a real 0.4 s pause.
    std::vector<Paced> script;
    for (std::int64_t k = 0; k < 300; ++k) {
      const std::int64_t u = kT0 + k * kPeriod;
      script.push_back({kCh.raw_thigh, raw(u, k, cluster(10.0, 0.5)), 0});
      script.push_back({kCh.raw_shank, raw(u, k, cluster(40.0, -0.3)), 0});
    }
    for (std::int64_t k = 500; k < 800; ++k) {  // counter from 0 again after the pause
      const std::int64_t u = kT0 + k * kPeriod;
      script.push_back({kCh.raw_thigh, raw(u, k - 500, cluster(10.0, 0.5)), k == 500 ? 400'000 : 0});
      script.push_back({kCh.raw_shank, raw(u, k - 500, cluster(40.0, -0.3)), 0});
    }
    const Result r = run_live(script, kCh);
    CHECK(r.knees.size() == 600);
    CHECK(r.count(gyrogonio_lcm::knee_event_t::TIMEOUT) == 2);
    CHECK(r.count(gyrogonio_lcm::knee_event_t::RESUMED) == 2);
    CHECK(r.count(gyrogonio_lcm::knee_event_t::REINIT) == 1);
    bool saw_timeout_state = false;
    for (const auto& st : r.statuses) saw_timeout_state = saw_timeout_state || st.state == gyrogonio_lcm::bridge_status_t::TIMEOUT;
    CHECK(saw_timeout_state);
    const auto& st = last_status(r);
    CHECK(st.reinits == 1);
    CHECK(st.state == gyrogonio_lcm::bridge_status_t::RUNNING);
    CHECK(!st.thigh.timed_out);
    CHECK(!st.shank.timed_out);
    CHECK(std::abs(r.knees.back().knee_deg - 30.0) < 0.5);
  }
}

TEST_CASE("bridge: one cluster silent is reported and recovered from", "[reliability][bridge]") {
  // Live on memq (host-time timeout 0.2 s): the thigh goes on in real time (10 ms apart) while the
  // shank is silent for 0.5 s.
  std::vector<Paced> script;
  for (std::int64_t k = 0; k < 400; ++k) {
    const std::int64_t u = kT0 + k * kPeriod;
    const bool silent = k >= 200 && k < 250;
    script.push_back({kCh.raw_thigh, raw(u, k, cluster(10.0, 0.5)), silent ? 10'000 : 0});
    if (!silent) script.push_back({kCh.raw_shank, raw(u, k, cluster(40.0, -0.3)), 0});
  }
  const Result r = run_live(script, kCh);
  CHECK(r.count(gyrogonio_lcm::knee_event_t::TIMEOUT, gyrogonio_lcm::knee_event_t::CLUSTER_SHANK) == 1);
  CHECK(r.count(gyrogonio_lcm::knee_event_t::TIMEOUT, gyrogonio_lcm::knee_event_t::CLUSTER_THIGH) == 0);
  CHECK(r.count(gyrogonio_lcm::knee_event_t::RESUMED, gyrogonio_lcm::knee_event_t::CLUSTER_SHANK) == 1);
  CHECK(r.count(gyrogonio_lcm::knee_event_t::REINIT) == 1);
  bool reported = false;
  for (const auto& st : r.statuses)
    reported = reported || (st.state == gyrogonio_lcm::bridge_status_t::TIMEOUT && st.shank.timed_out && !st.thigh.timed_out &&
                            st.shank.last_seen_age_s >= 0.2);
  CHECK(reported);
  const auto& st = last_status(r);
  CHECK(st.thigh.received == 400);
  CHECK(st.shank.received == 350);
  CHECK(st.thigh.unpaired == 50);  // the thigh samples of the silence found no partner
  CHECK(r.knees.size() == 350);
  CHECK(st.state == gyrogonio_lcm::bridge_status_t::RUNNING);
  CHECK(std::abs(r.knees.back().knee_deg - 30.0) < 0.5);
}

TEST_CASE("bridge: a burst at 10x the nominal rate is absorbed", "[reliability][bridge]") {
  Scratch s("burst");
  LogWriter w(s.dir / "in.lcmlog");
  std::int64_t seq = 0, u = kT0;
  auto put = [&](std::int64_t step) {
    w.sample(kCh.raw_thigh, u, seq, cluster(10.0, 0.5), u + 200);
    w.sample(kCh.raw_shank, u, seq, cluster(40.0, -0.3), u + 400);
    ++seq;
    u += step;
  };
  for (int k = 0; k < 300; ++k) put(kPeriod);       // 3 s at 100 Hz
  for (int k = 0; k < 3000; ++k) put(kPeriod / 10);  // 3 s at 1 kHz
  for (int k = 0; k < 300; ++k) put(kPeriod);       // 3 s at 100 Hz
  w.close();
  const Result r = run_bridge(w.path(), kCh);
  CHECK(r.knees.size() == 3600);
  const auto& st = last_status(r);
  CHECK(st.thigh.received == 3600);
  CHECK(st.thigh.dropped == 0);
  CHECK(st.thigh.unpaired == 0);
  CHECK(st.state == gyrogonio_lcm::bridge_status_t::RUNNING);
  double peak = 0;
  for (const auto& x : r.statuses) peak = std::max(peak, x.thigh.rate_hz);
  CHECK(peak > 500.0);  // the status saw the burst
  for (const auto& k : r.knees) REQUIRE(std::isfinite(k.knee_deg));
  CHECK(std::abs(r.knees.back().knee_deg - 30.0) < 0.5);
}

TEST_CASE("bridge: malformed and wrong-type messages are counted and change nothing else", "[reliability][bridge]") {
  Scratch s("malformed");
  auto make = [&](const fs::path& p, bool garbage) {
    LogWriter w(p);
    int bad = 0;
    for (std::int64_t k = 0; k < 400; ++k) {
      still_pair(w, k, k);
      if (garbage && k % 7 == 3) {
        const std::int64_t u = kT0 + k * kPeriod + 700;
        const std::string& c = k % 3 == 0 ? kCh.raw_thigh : k % 3 == 1 ? kCh.raw_shank : kCh.raw_pair;
        switch (k % 4) {
          case 0: w.bytes(c, u, {}); break;                                   // empty
          case 1: w.bytes(c, u, std::vector<std::uint8_t>(37, 0xA5)); break;  // junk
          case 2: w.msg(c, u, gyrogonio_lcm::knee_t{}); break;                    // another type
          default: {                                                          // truncated
            gyrogonio_lcm::raw_cluster_t m{};
            std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
            m.encode(b.data(), 0, static_cast<int>(b.size()));
            b.resize(b.size() / 2);
            w.bytes(c, u, b);
          }
        }
        ++bad;
      }
    }
    return bad;
  };
  const int bad = make(s.dir / "bad.lcmlog", true);
  make(s.dir / "clean.lcmlog", false);
  const Result r = run_bridge(s.dir / "bad.lcmlog", kCh);
  const Result clean = run_bridge(s.dir / "clean.lcmlog", kCh);
  CHECK(bad > 50);
  CHECK(r.counters.malformed == bad);
  CHECK(last_status(r).malformed == bad);
  REQUIRE(r.knees.size() == clean.knees.size());
  for (std::size_t i = 0; i < r.knees.size(); ++i) {
    REQUIRE(r.knees[i].utime == clean.knees[i].utime);
    REQUIRE(r.knees[i].knee_deg == clean.knees[i].knee_deg);  // bit for bit
  }
  CHECK(last_status(r).state == gyrogonio_lcm::bridge_status_t::RUNNING);
}

TEST_CASE("bridge: an LCM URL that cannot be opened is a usage error naming it", "[reliability][bridge]") {
  // Never udpm here (host network namespace): a provider that does not exist and a log that cannot
  // be read are the unreachable URLs.
  for (const std::string url : {"nosuchprovider://x", "file:///nonexistent-dir/none.lcmlog?mode=r"}) {
    CAPTURE(url);
    try {
      LcmHandle h(url);
      FAIL("opened");
    } catch (const options::Error& e) {
      CHECK(e.code == options::kUsage);
      CHECK(e.message.find(url) != std::string::npos);
    }
  }
}
