// SPDX-License-Identifier: MIT
// Regression tests of the bridge findings (see test_regressions.cpp).
#include "bridge/bridge_core.hpp"
#include "bridge/lcm_bridge.hpp"

#include <gyrogonio/methods.hpp>
#include <lcm/eventlog.h>

#include <gyrogonio/knee.hpp>

#include <catch2/catch_test_macros.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <limits>
#include <vector>

using namespace gyrogonio;
using namespace gyrogonio::bridge;

namespace {
struct Fake {
  KneeOutput<double> update(const KneeSample<double>& s) noexcept {
    KneeOutput<double> o;
    o.t_s = s.t_s;
    return o;
  }
  void reset() noexcept {}
};
struct Sink {
  std::vector<Estimate> est;
  void estimate(const Estimate& e) { est.push_back(e); }
  void event(const Event&) {}
  int statuses = 0;
  void status(const Status&) { ++statuses; }
};
constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();
}  // namespace

TEST_CASE("regression: seq numbers far apart overflow BridgeCore's int64 arithmetic", "[regression][bridge]") {
  // bridge_core.hpp SeqWindow::check: `seq - newest_` (and `bits_ << d` with the wrapped d) is
  // undefined behaviour for seqs more than 2^63 apart (UBSan: signed integer overflow at
  // bridge_core.hpp:167, found by fuzz_lcm_bridge); `dropped += gap` overflows likewise.
  BridgeCore<Fake> core(Fake{}, BridgeParams{});
  Sink sink;
  core.on_sample(Cluster::kThigh, RawSample{1'000'000, kMin + 1, {1, 0, 0}}, 1, sink);
  core.on_sample(Cluster::kThigh, RawSample{1'010'000, kMax, {1, 0, 0}}, 2, sink);
  CHECK(core.health(Cluster::kThigh).dropped >= 0);
}

TEST_CASE("regression: a clock stuck at the end of int64 publishes one status, not one per poll",
          "[regression][bridge]") {
  // fuzz_lcm_bridge (timeout): a raw utime of INT64_MAX drives the file:// log clock to INT64_MAX,
  // the next status time saturates there, and every poll published another status; on a bus
  // where the bridge hears its own STATUS (memq) that was a livelock. Rule: at most one periodic
  // status per clock value.
  BridgeCore<Fake> core(Fake{}, BridgeParams{});
  Sink sink;
  core.on_sample(Cluster::kThigh, RawSample{1'000'000, 0, {1, 0, 0}}, kMax - 5, sink);
  for (int i = 0; i < 100; ++i) core.poll(kMax, sink);
  CHECK(sink.statuses == 1);
  core.poll(kMax, sink);
  CHECK(sink.statuses == 1);
}

TEST_CASE("regression: utimes far apart wrap around and pair samples 2^64 us apart", "[regression][bridge]") {
  // bridge_core.hpp pair(): `ta - tb <= tol_us_ && tb - ta <= tol_us_` wraps (undefined
  // behaviour) for utimes more than 2^63 apart and can pair a thigh and a shank sample that are
  // nowhere near each other in time.
  BridgeCore<Fake> core(Fake{}, BridgeParams{});
  Sink sink;
  core.on_sample(Cluster::kThigh, RawSample{kMin + 10, 0, {1, 0, 0}}, 1, sink);
  core.on_sample(Cluster::kShank, RawSample{kMax - 10, 0, {1, 0, 0}}, 2, sink);
  CHECK(sink.est.empty());
}

TEST_CASE("regression: ClockMode::kLog runs on the wall clock, so a replayed log never times out",
          "[regression][bridge]") {
  // lcm_bridge.hpp takes "log time" from lcm_recv_buf_t::recv_utime, but LCM 1.5.3's file://
  // provider stamps every message with the wall clock at dispatch, not the logged timestamp
  // (at any ?speed). A log in which the shank is silent for 3 s, replayed with ?speed=0, gives no
  // TIMEOUT event and no periodic status: `gyrogonio bridge --lcm-url file://...` cannot report
  // the faults a log contains.
  const std::filesystem::path p = std::filesystem::path(GYROGONIO_BINARY_DIR) / "regression-kLog.lcmlog";
  const Channels ch = Channels::from_prefix("KB");
  {
    lcm_eventlog_t* log = lcm_eventlog_create(p.c_str(), "w");
    REQUIRE(log != nullptr);
    std::int64_t n = 0;
    for (std::int64_t k = 0; k < 1000; ++k) {
      const std::int64_t u = 1'700'000'000'000'000 + k * 10'000;
      for (int c = 0; c < 2; ++c) {
        if (c == 1 && k >= 300 && k < 600) continue;  // shank silent for 3 s of log time
        gyrogonio_lcm::raw_cluster_t m{};
        m.utime = u;
        m.seq = k;
        m.ax_g = 1.0;
        std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
        m.encode(b.data(), 0, static_cast<int>(b.size()));
        const std::string& name = c == 0 ? ch.raw_thigh : ch.raw_shank;
        lcm_eventlog_event_t e{};
        e.eventnum = n++;
        e.timestamp = u + 100;
        e.channellen = static_cast<std::int32_t>(name.size());
        e.datalen = static_cast<std::int32_t>(b.size());
        e.channel = const_cast<char*>(name.c_str());
        e.data = b.data();
        REQUIRE(lcm_eventlog_write_event(log, &e) == 0);
      }
    }
    lcm_eventlog_destroy(log);
  }
  lcm_t* in = lcm_create(("file://" + p.string() + "?speed=0").c_str());
  lcm_t* out = lcm_create("memq://");
  REQUIRE(in != nullptr);
  REQUIRE(out != nullptr);
  int timeouts = 0;
  lcm_subscribe(
      out, ch.event.c_str(),
      [](const lcm_recv_buf_t* rb, const char*, void* u) {
        gyrogonio_lcm::knee_event_t e;
        if (e.decode(rb->data, 0, static_cast<int>(rb->data_size)) >= 0 && e.type == gyrogonio_lcm::knee_event_t::TIMEOUT)
          ++*static_cast<int*>(u);
      },
      &timeouts);
  {
    LcmBridge<AnyKneeEstimator<double>> bridge(in, out, ch, "F", AnyKneeEstimator<double>(Method::F, KneeParams{}, 100.0),
                                               BridgeParams{}, ClockMode::kLog);
    while (bridge.step(0) >= 0) {
      while (lcm_handle_timeout(out, 0) > 0) {
      }
    }
  }
  while (lcm_handle_timeout(out, 0) > 0) {
  }
  lcm_destroy(in);
  lcm_destroy(out);
  std::filesystem::remove(p);
  CHECK(timeouts == 1);
}
