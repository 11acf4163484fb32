// SPDX-License-Identifier: MIT
// BridgeCore without LCM: pairing, sequence checks, reordering, timeouts, status and events, with
// exact counts. A fake estimator echoes the thigh's ax_g as the knee angle, so each estimate names
// the sample it came from.
#include "bridge/bridge_core.hpp"

#include <gyrogonio/knee.hpp>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>

#include <algorithm>

#include <cstdint>
#include <cmath>
#include <vector>

using namespace gyrogonio;
using namespace gyrogonio::bridge;
using Catch::Matchers::WithinRel;

namespace {

struct EchoEstimator {
  std::uint32_t thigh_flags{0}, shank_flags{0};
  double null_dps{0}, reset_deg{0};
  int resets{0};
  KneeOutput<double> update(const KneeSample<double>& s) noexcept {
    KneeOutput<double> o;
    o.t_s = s.t_s;
    o.knee_deg = s.thigh.ax_g;
    o.knee_vel_dps = s.shank.ax_g;
    o.thigh.flags = thigh_flags;
    o.shank.flags = shank_flags;
    o.thigh.null_dps = null_dps;
    o.thigh.reset_deg = reset_deg;
    o.flags = thigh_flags | (shank_flags << kShankShift);
    return o;
  }
  void reset() noexcept { ++resets; }
};

struct Recorder {
  std::vector<Estimate> estimates;
  std::vector<Event> events;
  std::vector<Status> statuses;
  void estimate(const Estimate& e) { estimates.push_back(e); }
  void event(const Event& e) { events.push_back(e); }
  void status(const Status& s) { statuses.push_back(s); }
  std::vector<double> ids() const {
    std::vector<double> v;
    for (const auto& e : estimates) v.push_back(e.knee_deg);
    return v;
  }
  int count(EventType t) const {
    int n = 0;
    for (const auto& e : events) n += e.type == t;
    return n;
  }
};

constexpr std::int64_t kPeriod = 10'000;  // 100 Hz
constexpr std::int64_t kT0 = 1'700'000'000'000'000;

RawSample sample(std::int64_t k, std::int64_t jitter_us = 0) {
  return RawSample{kT0 + k * kPeriod + jitter_us, k, ClusterSample<double>{static_cast<double>(k), 0.0, 0.0}};
}

BridgeParams params() {
  BridgeParams p;
  p.rate_hz = 100;  // tolerance 4 ms, reorder window 20 ms
  return p;
}

using Core = BridgeCore<EchoEstimator, 16>;

}  // namespace

TEST_CASE("BridgeCore pairs thigh and shank samples by utime", "[bridge]") {
  Core core(EchoEstimator{}, params());
  Recorder r;
  REQUIRE(core.pair_tolerance_us() == 4000);
  REQUIRE(core.reorder_window_us() == 20'000);

  SECTION("in order, alternating, with jitter inside the tolerance") {
    for (int k = 0; k < 10; ++k) {
      core.on_sample(Cluster::kThigh, sample(k), 0, r);
      core.on_sample(Cluster::kShank, sample(k, k % 2 ? 3000 : -3000), 0, r);
    }
    REQUIRE(r.ids() == std::vector<double>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9});
    REQUIRE(r.estimates[3].utime_us == kT0 + 3 * kPeriod);  // the thigh's utime
    REQUIRE(r.estimates[3].seq == 3);
    for (auto c : {Cluster::kThigh, Cluster::kShank}) {
      const auto& h = core.health(c);
      CHECK(h.received == 10);
      CHECK(h.dropped == 0);
      CHECK(h.duplicates == 0);
      CHECK(h.reordered == 0);
      CHECK(h.late == 0);
      CHECK(h.unpaired == 0);
    }
  }
  SECTION("one cluster running ahead is paired as its partner arrives") {
    for (int k = 0; k < 5; ++k) core.on_sample(Cluster::kThigh, sample(k), 0, r);
    REQUIRE(r.estimates.empty());
    for (int k = 0; k < 5; ++k) core.on_sample(Cluster::kShank, sample(k), 0, r);
    REQUIRE(r.ids() == std::vector<double>{0, 1, 2, 3, 4});
  }
  SECTION("a two-cluster message needs no partner") {
    for (int k = 0; k < 3; ++k) core.on_pair(kT0 + k * kPeriod, k, {double(k), 0, 0}, {0, 0, 0}, 0, r);
    REQUIRE(r.ids() == std::vector<double>{0, 1, 2});
  }
  SECTION("a time difference beyond the tolerance does not pair") {
    core.on_sample(Cluster::kThigh, sample(0), 0, r);
    core.on_sample(Cluster::kShank, sample(0, 4001), 0, r);
    REQUIRE(r.estimates.empty());
  }
}

TEST_CASE("BridgeCore counts and handles dropped messages", "[bridge]") {
  Core core(EchoEstimator{}, params());
  Recorder r;
  // Thigh sample 3 and shank samples 6, 7 are lost.
  for (int k = 0; k < 12; ++k) {
    if (k != 3) core.on_sample(Cluster::kThigh, sample(k), 0, r);
    if (k != 6 && k != 7) core.on_sample(Cluster::kShank, sample(k), 0, r);
  }
  // Unpaired partners are released once the other stream is 4 + 20 ms past them: the last
  // pairs (10, 11) still come out in order, nothing stalls.
  REQUIRE(r.ids() == std::vector<double>{0, 1, 2, 4, 5, 8, 9, 10, 11});
  CHECK(core.health(Cluster::kThigh).dropped == 1);
  CHECK(core.health(Cluster::kShank).dropped == 2);
  CHECK(core.health(Cluster::kThigh).unpaired == 2);  // thigh 6, 7
  CHECK(core.health(Cluster::kShank).unpaired == 1);  // shank 3
  CHECK(core.health(Cluster::kThigh).received == 11);
  CHECK(core.health(Cluster::kShank).received == 10);
}

TEST_CASE("BridgeCore discards duplicates", "[bridge]") {
  Core core(EchoEstimator{}, params());
  Recorder r;
  for (int k = 0; k < 6; ++k) {
    core.on_sample(Cluster::kThigh, sample(k), 0, r);
    core.on_sample(Cluster::kShank, sample(k), 0, r);
    if (k == 2) core.on_sample(Cluster::kShank, sample(k), 0, r);  // after it was paired
    if (k == 4) core.on_sample(Cluster::kThigh, sample(k), 0, r);
  }
  core.on_sample(Cluster::kThigh, sample(6), 0, r);
  core.on_sample(Cluster::kThigh, sample(6), 0, r);  // while still waiting for its partner
  core.on_sample(Cluster::kShank, sample(6), 0, r);
  REQUIRE(r.ids() == std::vector<double>{0, 1, 2, 3, 4, 5, 6});
  CHECK(core.health(Cluster::kThigh).duplicates == 2);
  CHECK(core.health(Cluster::kShank).duplicates == 1);
  CHECK(core.health(Cluster::kThigh).dropped == 0);
  CHECK(core.health(Cluster::kShank).dropped == 0);
}

TEST_CASE("BridgeCore reorders within the window and discards what comes too late", "[bridge]") {
  Core core(EchoEstimator{}, params());
  Recorder r;
  SECTION("a swapped pair of thigh samples is put back in order") {
    core.on_sample(Cluster::kShank, sample(0), 0, r);
    core.on_sample(Cluster::kShank, sample(1), 0, r);
    core.on_sample(Cluster::kShank, sample(2), 0, r);
    core.on_sample(Cluster::kThigh, sample(0), 0, r);
    core.on_sample(Cluster::kThigh, sample(2), 0, r);  // 1 is overtaken
    REQUIRE(r.ids() == std::vector<double>{0});
    CHECK(core.health(Cluster::kThigh).dropped == 1);
    core.on_sample(Cluster::kThigh, sample(1), 0, r);
    REQUIRE(r.ids() == std::vector<double>{0, 1, 2});
    CHECK(core.health(Cluster::kThigh).dropped == 0);  // the gap was filled
    CHECK(core.health(Cluster::kThigh).reordered == 1);
    CHECK(core.health(Cluster::kThigh).late == 0);
  }
  SECTION("a swapped pair of shank samples is put back in order") {
    for (int k = 0; k < 3; ++k) core.on_sample(Cluster::kThigh, sample(k), 0, r);
    core.on_sample(Cluster::kShank, sample(0), 0, r);
    core.on_sample(Cluster::kShank, sample(2), 0, r);
    core.on_sample(Cluster::kShank, sample(1), 0, r);
    REQUIRE(r.ids() == std::vector<double>{0, 1, 2});
    CHECK(core.health(Cluster::kShank).reordered == 1);
    CHECK(core.health(Cluster::kThigh).unpaired == 0);
  }
  SECTION("a sample arriving after its partner was given up is late") {
    for (int k = 0; k < 6; ++k) core.on_sample(Cluster::kShank, sample(k), 0, r);
    core.on_sample(Cluster::kThigh, sample(0), 0, r);
    for (int k = 2; k < 6; ++k) core.on_sample(Cluster::kThigh, sample(k), 0, r);
    // thigh 4 is 30 ms past shank 1 (> 4 + 20 ms): shank 1 was released unpaired.
    REQUIRE(r.ids() == std::vector<double>{0, 2, 3, 4, 5});
    core.on_sample(Cluster::kThigh, sample(1), 0, r);
    REQUIRE(r.estimates.size() == 5);
    CHECK(core.health(Cluster::kThigh).late == 1);
    CHECK(core.health(Cluster::kThigh).reordered == 0);
    CHECK(core.health(Cluster::kThigh).dropped == 0);  // it did arrive
    CHECK(core.health(Cluster::kShank).unpaired == 1);
  }
  SECTION("a sequence restart (sensor reboot) is followed, not dropped") {
    for (int k = 0; k < 100; ++k) {
      core.on_sample(Cluster::kThigh, sample(k), 0, r);
      core.on_sample(Cluster::kShank, sample(k), 0, r);
    }
    for (int k = 100; k < 103; ++k) {
      RawSample s = sample(k);
      s.seq = k - 100;  // numbering starts again
      core.on_sample(Cluster::kThigh, s, 0, r);
      core.on_sample(Cluster::kShank, s, 0, r);
    }
    REQUIRE(r.estimates.size() == 103);
    CHECK(core.health(Cluster::kThigh).late == 0);
    CHECK(core.health(Cluster::kThigh).dropped == 0);
  }
}

TEST_CASE("BridgeCore never stalls when one cluster is silent", "[bridge]") {
  Core core(EchoEstimator{}, params());  // queue capacity 16
  Recorder r;
  for (int k = 0; k < 40; ++k) core.on_sample(Cluster::kThigh, sample(k), 0, r);
  CHECK(core.health(Cluster::kThigh).unpaired == 24);  // the queue keeps the newest 16
  for (int k = 40; k < 45; ++k) {
    core.on_sample(Cluster::kThigh, sample(k), 0, r);
    core.on_sample(Cluster::kShank, sample(k), 0, r);
  }
  REQUIRE(r.ids() == std::vector<double>{40, 41, 42, 43, 44});
  CHECK(core.health(Cluster::kThigh).unpaired == 24 + 16);
}

TEST_CASE("BridgeCore times out a silent cluster, then re-initialises", "[bridge]") {
  Core core(EchoEstimator{}, params());  // timeout 0.5 s, status every 1 s
  Recorder r;
  const std::int64_t host0 = 5'000'000;
  std::int64_t host = host0;
  int k = 0;
  for (; k < 20; ++k, host += kPeriod) {
    core.on_sample(Cluster::kThigh, sample(k), host, r);
    core.on_sample(Cluster::kShank, sample(k), host, r);
    core.poll(host, r);
  }
  REQUIRE(core.state() == State::kRunning);
  // The shank stops; the thigh goes on.
  for (; k < 80; ++k, host += kPeriod) {
    core.on_sample(Cluster::kThigh, sample(k), host, r);
    core.poll(host, r);
  }
  REQUIRE(r.count(EventType::kTimeout) == 1);
  CHECK(core.health(Cluster::kShank).timed_out);
  CHECK_FALSE(core.health(Cluster::kThigh).timed_out);
  CHECK(core.state() == State::kTimeout);
  const auto it = std::find_if(r.events.begin(), r.events.end(), [](const Event& e) { return e.type == EventType::kTimeout; });
  CHECK(it->cluster == EventCluster::kShank);
  CHECK(it->value >= 0.5);
  // The shank comes back.
  for (; k < 90; ++k, host += kPeriod) {
    core.on_sample(Cluster::kThigh, sample(k), host, r);
    core.on_sample(Cluster::kShank, sample(k), host, r);
    core.poll(host, r);
  }
  CHECK(r.count(EventType::kResumed) == 1);
  CHECK(r.count(EventType::kReinit) == 1);
  CHECK(core.reinits() == 1);
  CHECK(core.state() == State::kRunning);
  CHECK(r.estimates.size() == 30);
  // Status once per second of host time: 0.9 s elapsed -> none yet; run on to 2.05 s.
  const auto statuses_before = r.statuses.size();
  for (; k < 205; ++k, host += kPeriod) {
    core.on_sample(Cluster::kThigh, sample(k), host, r);
    core.on_sample(Cluster::kShank, sample(k), host, r);
    core.poll(host, r);
  }
  CHECK(statuses_before == 0);
  REQUIRE(r.statuses.size() == 2);
  const Status& s = r.statuses[1];
  CHECK(s.utime_us == host0 + 2'000'000);
  CHECK(s.state == State::kRunning);
  CHECK(s.estimates == 30 + 111);  // k = 90..200: the status follows the pair of its own sample
  CHECK_THAT(s.thigh.rate_hz, WithinRel(100.0, 1e-12));
  CHECK_THAT(s.estimate_rate_hz, WithinRel(100.0, 1e-12));
  CHECK(s.shank.last_seen_age_s == 0.0);
}

TEST_CASE("BridgeCore reports a cluster that never appears", "[bridge]") {
  Core core(EchoEstimator{}, params());
  Recorder r;
  for (int k = 0; k < 60; ++k) {
    core.on_sample(Cluster::kThigh, sample(k), k * kPeriod, r);
    core.poll(k * kPeriod, r);
  }
  REQUIRE(r.count(EventType::kTimeout) == 1);
  CHECK(core.health(Cluster::kShank).timed_out);
  CHECK(core.state() == State::kTimeout);
  CHECK(r.estimates.empty());
}

TEST_CASE("BridgeCore turns estimator flags into events on their edges", "[bridge]") {
  Recorder r;
  Core nulling(EchoEstimator{kNullUpdated | kGyroSaturated, kResetApplied, 0.25, 1.5, 0}, params());
  for (int k = 0; k < 3; ++k) {
    nulling.on_sample(Cluster::kThigh, sample(k), 0, r);
    nulling.on_sample(Cluster::kShank, sample(k), 0, r);
  }
  CHECK(r.count(EventType::kAutoNull) == 3);
  CHECK(r.count(EventType::kAutoReset) == 3);
  CHECK(r.count(EventType::kGyroSaturation) == 1);  // an edge, not every saturated sample
  CHECK(r.count(EventType::kGap) == 0);
  for (const auto& ev : r.events) {
    if (ev.type == EventType::kAutoNull) { CHECK(ev.cluster == EventCluster::kThigh); CHECK(ev.value == 0.25); }
    if (ev.type == EventType::kAutoReset) { CHECK(ev.cluster == EventCluster::kShank); }
  }
  Recorder g;
  Core gaps(EchoEstimator{kTimeGap, 0, 0, 0, 0}, params());
  gaps.on_sample(Cluster::kThigh, sample(0), 0, g);
  gaps.on_sample(Cluster::kShank, sample(0), 0, g);
  gaps.on_sample(Cluster::kThigh, sample(50), 0, g);
  gaps.on_sample(Cluster::kShank, sample(50), 0, g);
  REQUIRE(g.count(EventType::kGap) == 2);
  CHECK(g.events[1].value == 0.5);
  CHECK(g.events[1].cluster == EventCluster::kBoth);
}

TEST_CASE("BridgeParams rejects bad values naming them", "[bridge]") {
  BridgeParams p;
  p.timeout_s = 0;
  REQUIRE_THROWS_WITH(p.validate(), "timeout_s = 0 is out of range: 1e-06 <= timeout_s <= 3600");
  // Below 1 µs the period rounds to 0 µs, which was divided by (SIGFPE: issue 12, class 2).
  p = BridgeParams{};
  p.status_period_s = 1e-7;
  REQUIRE_THROWS_WITH(p.validate(), "status_period_s = 1e-07 is out of range: 1e-06 <= status_period_s <= 3600");
  p.status_period_s = 1e-6;  // what fuzz_lcm_bridge uses
  REQUIRE_NOTHROW(p.validate());
  p = BridgeParams{};
  p.rate_hz = -1;
  REQUIRE_THROWS_AS(p.validate(), std::invalid_argument);
}

TEST_CASE("BridgeCore: a sequence jump the time cannot hold is a re-synchronisation, not drops", "[bridge][diag]") {
  // Rule: more than 2 × (sample periods elapsed) + 16 skipped numbers is implausible.
  auto run = [](std::int64_t jump) {
    Core core(EchoEstimator{}, params());
    Recorder r;
    for (int k = 0; k < 10; ++k) core.on_sample(Cluster::kThigh, sample(k), 0, r);
    RawSample s = sample(20);  // 10 periods later, seq 9 + 1 + jump
    s.seq = 10 + jump;
    core.on_sample(Cluster::kThigh, s, 0, r);
    return core.health(Cluster::kThigh);
  };
  SECTION("36 skipped over 11 periods: plausible (2 x 11 + 16 = 38), drops") {
    const auto h = run(36);
    CHECK(h.dropped == 36);
    CHECK(h.resyncs == 0);
  }
  SECTION("39 skipped over 11 periods: a re-synchronisation") {
    const auto h = run(39);
    CHECK(h.dropped == 0);
    CHECK(h.resyncs == 1);
  }
  SECTION("10^15 skipped: one re-synchronisation") {
    const auto h = run(1'000'000'000'000'000);
    CHECK(h.dropped == 0);
    CHECK(h.resyncs == 1);
  }
}

TEST_CASE("BridgeCore: per-period counters and the rate warning", "[bridge][diag]") {
  BridgeParams p = params();
  p.status_period_s = 1.0;
  Core core(EchoEstimator{}, p);
  Recorder r;
  // 3 s at 100 Hz, samples 120..124 lost; host time = sample time. Then 2 s at 200 Hz (twice nominal).
  std::int64_t k = 0;
  auto both = [&](std::int64_t u, std::int64_t seq) {
    core.on_sample(Cluster::kThigh, RawSample{u, seq, {1, 0, 0}}, u, r);
    core.on_sample(Cluster::kShank, RawSample{u, seq, {1, 0, 0}}, u, r);
    core.poll(u, r);
  };
  for (; k < 300; ++k)
    if (k < 120 || k >= 125) both(kT0 + k * kPeriod, k);
  for (std::int64_t j = 0; j < 400; ++j) both(kT0 + 300 * kPeriod + j * kPeriod / 2, 300 + j);
  REQUIRE(r.statuses.size() >= 4);
  std::int64_t drops = 0, received = 0;
  for (const auto& st : r.statuses) {
    drops += st.thigh.dropped_period;
    received += st.thigh.received_period;
    CHECK(st.nominal_rate_hz == 100.0);
  }
  CHECK(drops == 5);
  CHECK(received == r.statuses.back().thigh.received);
  CHECK(r.statuses[1].thigh.dropped_period == 5);  // the second second: samples 100..199
  CHECK(r.statuses[0].thigh.dropped_period == 0);
  CHECK(!r.statuses[1].rate_warning);              // 95 Hz: within 10 %
  CHECK(r.statuses[3].rate_warning);               // 200 Hz
  CHECK(r.statuses[3].thigh.rate_off);
  CHECK(std::abs(r.statuses[3].thigh.rate_hz - 200.0) < 1.0);
}
