// SPDX-License-Identifier: MIT
// Added latency of the LCM bridge: from the raw message that completes a thigh/shank pair being
// published to the knee estimate arriving at a subscriber (median, p99, max), and the loss, at a
// paced rate. A benchmark, not a test: it prints figures, it asserts nothing.
//
//   memq:// (default): one process, one LCM instance, one thread: publish, the bridge handles it
//     and publishes KNEE, the subscriber handles that. Measures the bridge's own cost plus LCM's
//     encode / dispatch / decode, no kernel.
//   udpm://...: publisher, bridge and subscriber on three LCM instances and threads, through the
//     kernel's loopback. ONLY inside a private network namespace: the program refuses to use udpm
//     when any network interface other than `lo` is visible. Make one with
//       unshare -n sh -c 'ip link set lo up; ip route add 224.0.0.0/4 dev lo; exec CMD'
//
// Usage: bridge_latency [URL] [--rate-hz R] [--seconds S]
// Built with the benchmarks (`bench` preset, target bridge_latency; docs/lcm.md, "Latency"): the
// bridge headers (tools/), the generated types, liblcm from the .venv wheel, -fno-strict-aliasing.
#include "bridge/lcm_bridge.hpp"

#include <gyrogonio/methods.hpp>

#include <algorithm>
#include <array>
#include <memory>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

using namespace gyrogonio;
using namespace gyrogonio::bridge;
using Clock = std::chrono::steady_clock;

namespace {

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

/// /proc/net/dev belongs to the caller's network namespace (unlike /sys/class/net, which shows the
/// namespace that mounted sysfs).
bool only_loopback_visible() {
  std::FILE* f = std::fopen("/proc/net/dev", "r");
  if (f == nullptr) return false;
  char line[512];
  int row = 0;
  bool ok = true;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    if (++row <= 2) continue;  // headers
    const char* p = line;
    while (*p == ' ') ++p;
    if (std::strncmp(p, "lo:", 3) != 0) ok = false;
  }
  std::fclose(f);
  return ok && row > 2;
}

ClusterSample<double> cluster(double tilt_deg, double rate_dps) {
  const double r = tilt_deg * M_PI / 180.0;
  return {std::cos(r), -std::sin(r), rate_dps + 0.5};
}

struct Subscriber {
  std::vector<std::atomic<std::int64_t>>* sent_ns;  // by sample index, written by the publisher
  std::vector<std::int64_t> latency_ns;
  std::int64_t utime0{0}, period_us{0};
  gyrogonio_lcm::knee_t msg{};
  std::atomic<long> received{0};
  static void on_knee(const lcm_recv_buf_t* rb, const char*, void* u) {
    const std::int64_t t = now_ns();
    auto* s = static_cast<Subscriber*>(u);
    if (s->msg.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0) return;
    const auto i = static_cast<std::size_t>((s->msg.utime - s->utime0) / s->period_us);
    if (i >= s->sent_ns->size()) return;
    const std::int64_t t0 = (*s->sent_ns)[i].load(std::memory_order_acquire);
    if (t0 > 0) s->latency_ns.push_back(t - t0);
    s->received.fetch_add(1, std::memory_order_relaxed);
  }
};

void report(const char* url, double rate, long n_sent, Subscriber& sub, long bridge_estimates,
            const ClusterHealth& th, const ClusterHealth& sh) {
  auto& v = sub.latency_ns;
  std::sort(v.begin(), v.end());
  auto pct = [&](double p) {
    if (v.empty()) return 0.0;
    const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size()))) - 1;
    return static_cast<double>(v[std::min(k, v.size() - 1)]) * 1e-3;
  };
  std::printf("%s at %.0f Hz: %ld pairs sent, %ld estimated by the bridge, %ld received "
              "(loss %.3f%%); raw drops thigh %lld shank %lld\n",
              url, rate, n_sent, bridge_estimates, sub.received.load(),
              100.0 * static_cast<double>(n_sent - sub.received.load()) / static_cast<double>(n_sent),
              static_cast<long long>(th.dropped), static_cast<long long>(sh.dropped));
  std::printf("  latency raw-in -> estimate-out: median %.1f us, p99 %.1f us, max %.1f us (n = %zu)\n", pct(0.5),
              pct(0.99), v.empty() ? 0.0 : static_cast<double>(v.back()) * 1e-3, v.size());
}

template <class Msg>
void publish(lcm_t* l, const std::string& ch, const Msg& m, std::array<std::uint8_t, 256>& buf) {
  const int n = m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  if (n < 0 || lcm_publish(l, ch.c_str(), buf.data(), static_cast<unsigned>(n)) != 0) {
    std::fprintf(stderr, "bridge_latency: publish failed\n");
    std::exit(1);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string url = "memq://";
  double rate = 100.0, seconds = 10.0;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--rate-hz") && i + 1 < argc) rate = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--seconds") && i + 1 < argc) seconds = std::atof(argv[++i]);
    else url = argv[i];
  }
  const bool memq = url.rfind("memq://", 0) == 0;
  if (!memq && url.rfind("udpm://", 0) == 0 && !only_loopback_visible()) {
    std::fprintf(stderr, "bridge_latency: refusing udpm: interfaces other than lo are visible. Run inside "
                         "unshare -n with lo up and 224.0.0.0/4 routed to it.\n");
    return 2;
  }
  if (!memq && url.rfind("udpm://", 0) != 0) {
    std::fprintf(stderr, "bridge_latency: URL must be memq:// or udpm://... (inside a namespace)\n");
    return 2;
  }
  const auto n = static_cast<long>(rate * seconds);
  const auto period_us = static_cast<std::int64_t>(std::llround(1e6 / rate));
  const Channels ch = Channels::from_prefix("BENCH");
  std::vector<std::atomic<std::int64_t>> sent_ns(static_cast<std::size_t>(n));
  Subscriber sub;
  sub.sent_ns = &sent_ns;
  sub.latency_ns.reserve(static_cast<std::size_t>(n));
  sub.utime0 = wall_utime_us() / 1'000'000 * 1'000'000;
  sub.period_us = period_us;
  BridgeParams bp;
  bp.rate_hz = rate;

  lcm_t* pub = lcm_create(url.c_str());
  lcm_t* bus_b = memq ? pub : lcm_create(url.c_str());
  lcm_t* bus_s = memq ? pub : lcm_create(url.c_str());
  if (pub == nullptr || bus_b == nullptr || bus_s == nullptr) {
    std::fprintf(stderr, "bridge_latency: cannot open %s\n", url.c_str());
    return 1;
  }
  lcm_subscription_t* ks = lcm_subscribe(bus_s, ch.knee.c_str(), &Subscriber::on_knee, &sub);
  lcm_subscription_set_queue_capacity(ks, 100000);
  auto bridge = std::make_unique<LcmBridge<AnyKneeEstimator<double>>>(
      bus_b, bus_b, ch, "F", AnyKneeEstimator<double>(Method::F, KneeParams{}, rate), bp, ClockMode::kWall);

  std::atomic<bool> stop{false};
  std::thread tb, ts;
  if (!memq) {
    tb = std::thread([&] { while (!stop.load()) bridge->step(20); });
    ts = std::thread([&] { while (!stop.load()) lcm_handle_timeout(bus_s, 20); });
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  std::array<std::uint8_t, 256> buf{};
  gyrogonio_lcm::raw_cluster_t m{};
  const auto start = Clock::now();
  for (long i = 0; i < n; ++i) {
    std::this_thread::sleep_until(start + std::chrono::microseconds(i * period_us));
    const double t = static_cast<double>(i) / rate;
    const double th = 20.0 * std::sin(2 * M_PI * 0.5 * t), sh = th + 40.0 + 30.0 * std::sin(2 * M_PI * t);
    const auto a = cluster(th, 20.0 * M_PI * std::cos(2 * M_PI * 0.5 * t));
    const auto b = cluster(sh, 20.0 * M_PI * std::cos(2 * M_PI * 0.5 * t) + 60.0 * M_PI * std::cos(2 * M_PI * t));
    m.utime = sub.utime0 + i * period_us;
    m.seq = i;
    m.ax_g = a.ax_g; m.ay_g = a.ay_g; m.gz_dps = a.gz_dps;
    publish(pub, ch.raw_thigh, m, buf);
    m.ax_g = b.ax_g; m.ay_g = b.ay_g; m.gz_dps = b.gz_dps;
    sent_ns[static_cast<std::size_t>(i)].store(now_ns(), std::memory_order_release);  // the shank completes the pair
    publish(pub, ch.raw_shank, m, buf);
    if (memq)
      while (lcm_handle_timeout(pub, 0) > 0) {
      }
  }
  if (!memq) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    stop = true;
    tb.join();
    ts.join();
  }
  report(url.c_str(), rate, n, sub, bridge->core().estimates(), bridge->core().health(Cluster::kThigh),
         bridge->core().health(Cluster::kShank));
  bridge.reset();
  lcm_unsubscribe(bus_s, ks);
  if (!memq) {
    lcm_destroy(bus_s);
    lcm_destroy(bus_b);
  }
  lcm_destroy(pub);
  return 0;
}
