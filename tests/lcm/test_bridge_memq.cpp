// SPDX-License-Identifier: MIT
// The LCM transport over memq:// (in-process, no network): raw messages published into the bus,
// the bridge's KNEE / EVENT / STATUS decoded back, with exact counts, the library's estimates
// bit for bit, and no allocation per message after warm-up.
#include "bridge/lcm_bridge.hpp"
#include "bridge/lcm_url.hpp"

#include <gyrogonio/methods.hpp>

#include <catch2/catch_test_macros.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <new>
#include <string>
#include <vector>

#include "alloc_counter.hpp"

using namespace gyrogonio;
using namespace gyrogonio::bridge;

namespace {

constexpr std::int64_t kT0 = 1'700'000'000'000'000;  // a whole second
constexpr std::int64_t kPeriod = 10'000;             // 100 Hz

struct Motion {
  ClusterSample<double> thigh, shank;
};
/// A leg swinging after a still start, gyro offsets on both clusters.
Motion motion(std::int64_t k) {
  const double t = static_cast<double>(k) / 100.0;
  const double moving = t > 1.0 ? 1.0 : 0.0;
  const double th = 10.0 + moving * 20.0 * std::sin(2.0 * M_PI * 0.8 * (t - 1.0));
  const double sh = th + 30.0 + moving * 25.0 * std::sin(2.0 * M_PI * 0.8 * (t - 1.0) - 0.7);
  const double dth = moving * 20.0 * 2.0 * M_PI * 0.8 * std::cos(2.0 * M_PI * 0.8 * (t - 1.0));
  const double dsh = dth + moving * 25.0 * 2.0 * M_PI * 0.8 * std::cos(2.0 * M_PI * 0.8 * (t - 1.0) - 0.7);
  auto cl = [](double tilt_deg, double rate_dps, double offset) {
    const double r = tilt_deg * M_PI / 180.0;
    return ClusterSample<double>{std::cos(r), -std::sin(r), rate_dps + offset};
  };
  return {cl(th, dth, 0.7), cl(sh, dsh, -0.4)};
}

/// A memq bus with the bridge on it and decoders for what it publishes.
struct Rig {
  LcmHandle lcm{"memq://"};
  Channels ch;
  LcmBridge<AnyKneeEstimator<double>> bridge;
  std::vector<gyrogonio_lcm::knee_t> knees;
  std::vector<gyrogonio_lcm::knee_event_t> events;
  std::vector<gyrogonio_lcm::bridge_status_t> statuses;
  bool keep{true};    // false: decode and count only (allocation test)
  bool ok{true};      // no REQUIRE in the loops: Catch2's bookkeeping is not the bridge's
  long knee_count{0};
  gyrogonio_lcm::knee_t last_knee{};
  std::array<std::uint8_t, 512> buf{};

  explicit Rig(const std::string& prefix = "GYROGONIO", Method m = Method::F)
      : ch(Channels::from_prefix(prefix)),
        bridge(lcm.get(), lcm.get(), ch, std::string(method_name(m)), AnyKneeEstimator<double>(m, KneeParams{}, 100.0),
               BridgeParams{}, ClockMode::kWall) {
    auto* s1 = lcm_subscribe(lcm.get(), ch.knee.c_str(), &Rig::on_knee, this);
    auto* s2 = lcm_subscribe(lcm.get(), ch.event.c_str(), &Rig::on_event, this);
    auto* s3 = lcm_subscribe(lcm.get(), ch.status.c_str(), &Rig::on_status, this);
    for (auto* s : {s1, s2, s3}) lcm_subscription_set_queue_capacity(s, 10000);
    knees.reserve(5000);
    events.reserve(5000);
  }
  static void on_knee(const lcm_recv_buf_t* rb, const char*, void* u) {
    auto* r = static_cast<Rig*>(u);
    r->ok = r->ok && r->last_knee.decode(rb->data, 0, static_cast<int>(rb->data_size)) >= 0;
    ++r->knee_count;
    if (r->keep) r->knees.push_back(r->last_knee);
  }
  static void on_event(const lcm_recv_buf_t* rb, const char*, void* u) {
    auto* r = static_cast<Rig*>(u);
    gyrogonio_lcm::knee_event_t e;
    r->ok = r->ok && e.decode(rb->data, 0, static_cast<int>(rb->data_size)) >= 0;
    if (r->keep) r->events.push_back(e);
  }
  static void on_status(const lcm_recv_buf_t* rb, const char*, void* u) {
    auto* r = static_cast<Rig*>(u);
    gyrogonio_lcm::bridge_status_t s;
    r->ok = r->ok && s.decode(rb->data, 0, static_cast<int>(rb->data_size)) >= 0;
    r->statuses.push_back(s);
  }
  void drain() {
    while (bridge.step(0) > 0) {
    }
  }
  void cluster(Cluster c, std::int64_t k) {
    const Motion mo = motion(k);
    gyrogonio_lcm::raw_cluster_t m{};
    m.utime = kT0 + k * kPeriod;
    m.seq = k;
    const auto& s = c == Cluster::kThigh ? mo.thigh : mo.shank;
    m.ax_g = s.ax_g;
    m.ay_g = s.ay_g;
    m.gz_dps = s.gz_dps;
    const int n = m.encode(buf.data(), 0, static_cast<int>(buf.size()));
    ok = ok && n > 0 &&
         lcm_publish(lcm.get(), (c == Cluster::kThigh ? ch.raw_thigh : ch.raw_shank).c_str(), buf.data(),
                     static_cast<unsigned>(n)) == 0;
    drain();
  }
  void pair(std::int64_t k) {
    const Motion mo = motion(k);
    gyrogonio_lcm::raw_pair_t m{};
    m.utime = kT0 + k * kPeriod;
    m.seq = k;
    m.thigh_ax_g = mo.thigh.ax_g;
    m.thigh_ay_g = mo.thigh.ay_g;
    m.thigh_gz_dps = mo.thigh.gz_dps;
    m.shank_ax_g = mo.shank.ax_g;
    m.shank_ay_g = mo.shank.ay_g;
    m.shank_gz_dps = mo.shank.gz_dps;
    const int n = m.encode(buf.data(), 0, static_cast<int>(buf.size()));
    ok = ok && n > 0 && lcm_publish(lcm.get(), ch.raw_pair.c_str(), buf.data(), static_cast<unsigned>(n)) == 0;
    drain();
  }
};

/// The library on the same pairs, in the same order, at the bridge's times.
std::vector<KneeOutput<double>> reference(const std::vector<std::int64_t>& ks, Method m = Method::F) {
  AnyKneeEstimator<double> est(m, KneeParams{}, 100.0);
  std::vector<KneeOutput<double>> out;
  for (auto k : ks) {
    const Motion mo = motion(k);
    out.push_back(est.update(static_cast<double>(k * kPeriod) / 1e6, mo.thigh, mo.shank));
  }
  return out;
}

}  // namespace

TEST_CASE("bridge over memq: drops, duplicates, reordering and late messages, exact counts", "[lcm][memq]") {
  Rig rig;
  constexpr int N = 300;
  for (int k = 0; k < N; ++k) {
    if (k == 150) { rig.cluster(Cluster::kShank, 150); continue; }  // thigh 150 overtaken by 151
    if (k == 151) {
      rig.cluster(Cluster::kThigh, 151);
      rig.cluster(Cluster::kThigh, 150);
      rig.cluster(Cluster::kShank, 151);
      continue;
    }
    if (k != 50) rig.cluster(Cluster::kThigh, k);  // thigh 50 lost
    if (k != 200) rig.cluster(Cluster::kShank, k);  // shank 200 held back ...
    if (k == 100) rig.cluster(Cluster::kShank, 100);  // shank 100 sent twice
    if (k == 205) rig.cluster(Cluster::kShank, 200);  // ... until 50 ms later: too late
  }
  rig.bridge.publish_status();
  rig.drain();
  REQUIRE(rig.ok);

  std::vector<std::int64_t> paired;
  for (int k = 0; k < N; ++k)
    if (k != 50 && k != 200) paired.push_back(k);
  REQUIRE(rig.knees.size() == paired.size());
  const auto ref = reference(paired);
  for (std::size_t i = 0; i < paired.size(); ++i) {
    INFO("estimate " << i << ", sample " << paired[i]);
    REQUIRE(rig.knees[i].utime == kT0 + paired[i] * kPeriod);
    REQUIRE(rig.knees[i].seq == static_cast<std::int64_t>(i));
    REQUIRE(rig.knees[i].knee_deg == ref[i].knee_deg);
    REQUIRE(rig.knees[i].knee_vel_dps == ref[i].knee_vel_dps);
    REQUIRE(rig.knees[i].thigh_tilt_deg == ref[i].thigh.tilt_deg);
    REQUIRE(rig.knees[i].shank_null_dps == ref[i].shank.null_dps);
    REQUIRE(rig.knees[i].flags == static_cast<std::int64_t>(ref[i].flags));
    REQUIRE(rig.knees[i].method == "F");
  }
  // The estimator actually worked: after its start-up the knee follows the 30° offset and swing.
  CHECK(std::abs(rig.knees[80].knee_deg - 30.0) < 1.0);

  REQUIRE(rig.statuses.size() == 1);
  const auto& s = rig.statuses.back();
  CHECK(s.method == "F");
  CHECK(s.estimates == static_cast<std::int64_t>(paired.size()));
  CHECK(s.state == gyrogonio_lcm::bridge_status_t::RUNNING);
  CHECK(s.malformed == 0);
  CHECK(s.thigh.received == N - 1);
  CHECK(s.thigh.dropped == 1);
  CHECK(s.thigh.duplicates == 0);
  CHECK(s.thigh.reordered == 1);
  CHECK(s.thigh.late == 0);
  CHECK(s.thigh.unpaired == 1);  // thigh 200
  CHECK(s.shank.received == N + 1);
  CHECK(s.shank.dropped == 0);   // shank 200 arrived, if late
  CHECK(s.shank.duplicates == 1);
  CHECK(s.shank.reordered == 0);
  CHECK(s.shank.late == 1);
  CHECK(s.shank.unpaired == 1);  // shank 50
  CHECK(s.thigh.utime == kT0 + (N - 1) * kPeriod);
  CHECK_FALSE(s.thigh.timed_out);

  // Method F auto-nulls during the still first second: its events carry the new null.
  int nulls = 0;
  for (const auto& e : rig.events) {
    if (e.type != gyrogonio_lcm::knee_event_t::AUTO_NULL) continue;
    ++nulls;
    const auto it = std::find_if(rig.knees.begin(), rig.knees.end(), [&](const auto& kn) { return kn.utime == e.utime; });
    REQUIRE(it != rig.knees.end());
    CHECK(e.value == (e.cluster == gyrogonio_lcm::knee_event_t::CLUSTER_THIGH ? it->thigh_null_dps : it->shank_null_dps));
  }
  std::int64_t null_flags = 0;
  for (const auto& kn : rig.knees) null_flags += (kn.flags & kNullUpdated) != 0;
  for (const auto& kn : rig.knees) null_flags += (kn.flags & (std::int64_t{kNullUpdated} << kShankShift)) != 0;
  CHECK(nulls == null_flags);
}

TEST_CASE("bridge over memq: two-cluster messages, prefix, malformed input", "[lcm][memq]") {
  Rig rig("RIG_2", Method::C);
  for (int k = 0; k < 120; ++k) rig.pair(k);
  const std::array<std::uint8_t, 5> junk{1, 2, 3, 4, 5};
  REQUIRE(lcm_publish(rig.lcm.get(), "RIG_2_RAW_THIGH", junk.data(), junk.size()) == 0);
  REQUIRE(lcm_publish(rig.lcm.get(), "GYROGONIO_RAW", junk.data(), junk.size()) == 0);  // another prefix: ignored
  rig.drain();
  rig.bridge.publish_status();
  rig.drain();
  REQUIRE(rig.ok);
  std::vector<std::int64_t> ks;
  for (int k = 0; k < 120; ++k) ks.push_back(k);
  const auto ref = reference(ks, Method::C);
  REQUIRE(rig.knees.size() == 120);
  for (std::size_t i = 0; i < ks.size(); ++i) REQUIRE(rig.knees[i].knee_deg == ref[i].knee_deg);
  REQUIRE(rig.statuses.size() == 1);
  CHECK(rig.statuses[0].malformed == 1);
  CHECK(rig.statuses[0].method == "C");
  CHECK(rig.statuses[0].thigh.received == 120);
  CHECK(rig.statuses[0].shank.received == 120);
}

TEST_CASE("bridge over memq allocates nothing per message after warm-up", "[lcm][memq][alloc]") {
  Rig rig;
  rig.keep = false;  // the collector only decodes into a member
  for (int k = 0; k < 200; ++k) {
    rig.cluster(Cluster::kThigh, k);
    rig.cluster(Cluster::kShank, k);
  }
  g_allocations = 0;
  g_counting = true;
  for (int k = 200; k < 1200; ++k) {
    if (k % 97 != 0) rig.cluster(Cluster::kThigh, k);  // drops, duplicates and events on the way
    rig.cluster(Cluster::kShank, k);
    if (k % 89 == 0) rig.cluster(Cluster::kShank, k);
  }
  g_counting = false;
  REQUIRE(rig.ok);
  CHECK(rig.knee_count == 1200 - 10);  // thigh 291, 388, ..., 1164 lost
  CHECK(rig.bridge.core().health(Cluster::kShank).duplicates == 11);  // 267, 356, ..., 1157
  CHECK(g_allocations == 0);
  // The counter does count: a std::vector growing is seen.
  g_allocations = 0;
  g_counting = true;
  std::vector<int> v(100);
  g_counting = false;
  CHECK(g_allocations == 1);
  CHECK(v.size() == 100);
}

TEST_CASE("the C++ types keep the pinned wire fingerprints", "[lcm][compat]") {
  // tests/lcm/fingerprints.txt: what clients built from earlier .lcm files decode.
  std::FILE* f = std::fopen(GYROGONIO_FINGERPRINTS, "r");
  REQUIRE(f != nullptr);
  std::map<std::string, std::uint64_t> pinned;
  char line[256];
  while (std::fgets(line, sizeof line, f) != nullptr) {
    char name[64];
    unsigned long long fp = 0;
    if (line[0] != '#' && std::sscanf(line, "%63s %llx", name, &fp) == 2) pinned[name] = fp;
  }
  std::fclose(f);
  REQUIRE(pinned.size() == 8);
  auto hash = [](std::int64_t h) { return static_cast<std::uint64_t>(h); };
  CHECK(hash(gyrogonio_lcm::raw_cluster_t::getHash()) == pinned.at("raw_cluster_t"));
  CHECK(hash(gyrogonio_lcm::raw_pair_t::getHash()) == pinned.at("raw_pair_t"));
  CHECK(hash(gyrogonio_lcm::knee_t::getHash()) == pinned.at("knee_t"));
  CHECK(hash(gyrogonio_lcm::knee_event_t::getHash()) == pinned.at("knee_event_t"));
  CHECK(hash(gyrogonio_lcm::bridge_status_t::getHash()) == pinned.at("bridge_status_t"));
  CHECK(hash(gyrogonio_lcm::cluster_health_t::getHash()) == pinned.at("cluster_health_t"));
  // The 6-axis input types (issue 14), pinned when they were added.
  CHECK(hash(gyrogonio_lcm::raw_imu_t::getHash()) == pinned.at("raw_imu_t"));
  CHECK(hash(gyrogonio_lcm::raw_imu_pair_t::getHash()) == pinned.at("raw_imu_pair_t"));
}
