// SPDX-License-Identifier: MIT
// libFuzzer: the LCM bridge's message handlers (tools/bridge/lcm_bridge.hpp), end to end through
// LCM's own dispatch on memq://: arbitrary bytes on each subscribed channel, messages with the
// right fingerprint and a fuzzed body, messages of the wrong type (wrong fingerprint), well-formed
// messages with fuzzed fields (utime, seq and values, including NaN and Inf), and status polls.
// Checked: nothing crashes; every message of the wrong type counts as malformed; the received
// counters equal the messages that decode; the status the bridge publishes decodes. Either kind of
// bridge, chosen by the first byte: planar (raw_cluster_t, raw_pair_t) or 6-axis (raw_imu_t,
// raw_imu_pair_t, SixAxisStepper's 6-axis knee).
#include "bridge/lcm_bridge.hpp"

#include <gyrogonio/methods.hpp>
#include <gyrogonio/six_axis_stepper.hpp>

#include <fuzzer/FuzzedDataProvider.h>

#include <cstdint>
#include <cstdlib>
#include <limits>
#include <type_traits>
#include <vector>

using namespace gyrogonio;
using namespace gyrogonio::bridge;
using namespace gyrogonio_lcm;  // the LCM types (package gyrogonio_lcm)

namespace {

double value(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 7)) {
    case 0: return std::numeric_limits<double>::quiet_NaN();
    case 1: return std::numeric_limits<double>::infinity();
    case 2: return in.ConsumeFloatingPoint<double>();
    default: return in.ConsumeFloatingPointInRange<double>(-3.0, 3.0);
  }
}

template <class Msg>
std::vector<std::uint8_t> encode(const Msg& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  if (m.encode(b.data(), 0, static_cast<int>(b.size())) < 0) std::abort();
  return b;
}

template <class Msg>
bool decodes(const std::vector<std::uint8_t>& b) {
  Msg m;
  return m.decode(b.data(), 0, static_cast<int>(b.size())) >= 0;
}

struct StatusCatcher {
  int statuses{0};
  static void on(const lcm_recv_buf_t* rb, const char*, void* user) {
    gyrogonio_lcm::bridge_status_t s;
    if (s.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0) std::abort();
    ++static_cast<StatusCatcher*>(user)->statuses;
  }
};

/// The fields of a raw message: planar (ax, ay, gz) or 6-axis (all six), per cluster of a pair.
void fill(FuzzedDataProvider& in, raw_cluster_t& c) { c.ax_g = value(in); c.ay_g = value(in); c.gz_dps = value(in); }
void fill(FuzzedDataProvider& in, raw_imu_t& c) {
  c.ax_g = value(in); c.ay_g = value(in); c.az_g = value(in);
  c.gx_dps = value(in); c.gy_dps = value(in); c.gz_dps = value(in);
}
void fill(FuzzedDataProvider& in, raw_pair_t& p) {
  p.thigh_ax_g = value(in); p.thigh_ay_g = value(in); p.thigh_gz_dps = value(in);
  p.shank_ax_g = value(in); p.shank_ay_g = value(in); p.shank_gz_dps = value(in);
}
void fill(FuzzedDataProvider& in, raw_imu_pair_t& p) {
  p.thigh_ax_g = value(in); p.thigh_ay_g = value(in); p.thigh_az_g = value(in);
  p.thigh_gx_dps = value(in); p.thigh_gy_dps = value(in); p.thigh_gz_dps = value(in);
  p.shank_ax_g = value(in); p.shank_ay_g = value(in); p.shank_az_g = value(in);
  p.shank_gx_dps = value(in); p.shank_gy_dps = value(in); p.shank_gz_dps = value(in);
}

template <bool kSix>
void run(FuzzedDataProvider& in, lcm_t* lcm) {
  using ClusterMsg = std::conditional_t<kSix, raw_imu_t, raw_cluster_t>;
  using PairMsg = std::conditional_t<kSix, raw_imu_pair_t, raw_pair_t>;
  using OtherCluster = std::conditional_t<kSix, raw_cluster_t, raw_imu_t>;  // the other kind's type
  {
    static const char* kMethods[] = {"A", "C", "F", "acc"};
    const Method m = parse_method(kMethods[in.ConsumeIntegralInRange<int>(0, 3)]);
    BridgeParams bp;
    bp.rate_hz = in.ConsumeBool() ? 100.0 : 1000.0;
    bp.timeout_s = in.ConsumeBool() ? 0.5 : 1e-6;
    bp.status_period_s = in.ConsumeBool() ? 1.0 : 1e-6;
    const Channels ch = Channels::from_prefix("GYROGONIO");
    auto make = [&] {
      if constexpr (kSix) {
        // The 6-axis knee (hinge axes found online), or a planar method on the projections.
        if (in.ConsumeBool()) return SixAxisStepper(SixAxisKneeParams{}, bp.rate_hz);
        return SixAxisStepper(AnyKneeEstimator<double>(m, KneeParams{}, bp.rate_hz), {0.1, 0.2, 1.0}, {0.0, -0.3, 1.0});
      } else {
        return AnyKneeEstimator<double>(m, KneeParams{}, bp.rate_hz);
      }
    };
    using Sample = std::conditional_t<kSix, ImuSample<double>, ClusterSample<double>>;
    LcmBridge<decltype(make()), Sample> bridge(lcm, lcm, ch, "F", make(), bp, ClockMode::kLog);
    const std::string& raw_thigh = kSix ? ch.raw6_thigh : ch.raw_thigh;
    const std::string& raw_shank = kSix ? ch.raw6_shank : ch.raw_shank;
    const std::string& raw_pair = kSix ? ch.raw6_pair : ch.raw_pair;
    StatusCatcher catcher;
    lcm_subscription_t* st = lcm_subscribe(lcm, ch.status.c_str(), &StatusCatcher::on, &catcher);
    std::int64_t wrong_type = 0, thigh_ok = 0, shank_ok = 0;
    int n = 0;
    while (in.remaining_bytes() > 0 && n++ < 2000) {
      const int op = in.ConsumeIntegralInRange<int>(0, 15);
      const int chan = op & 3;  // thigh, shank, pair, an unsubscribed channel
      const int mode = (op >> 2) & 3;
      std::vector<std::uint8_t> msg;
      bool is_wrong_type = false;
      if (mode == 0) {  // arbitrary bytes
        msg = in.ConsumeBytes<std::uint8_t>(in.ConsumeIntegralInRange<std::size_t>(0, 200));
      } else if (mode == 1) {  // the right fingerprint, a fuzzed body
        msg = chan == 2 ? encode(PairMsg{}) : encode(ClusterMsg{});
        const auto body = in.ConsumeBytes<std::uint8_t>(in.ConsumeIntegralInRange<std::size_t>(0, 120));
        msg.resize(8);
        msg.insert(msg.end(), body.begin(), body.end());
      } else if (mode == 2) {  // well-formed, fuzzed fields
        if (chan == 2) {
          PairMsg p{};
          p.utime = in.ConsumeIntegral<std::int64_t>();
          p.seq = in.ConsumeIntegral<std::int64_t>();
          fill(in, p);
          p.has_raw = in.ConsumeBool();
          msg = encode(p);
        } else {
          ClusterMsg c{};
          c.utime = in.ConsumeBool() ? in.ConsumeIntegral<std::int64_t>()
                                     : in.ConsumeIntegralInRange<std::int64_t>(0, 100'000'000);
          c.seq = in.ConsumeBool() ? in.ConsumeIntegral<std::int64_t>() : in.ConsumeIntegralInRange<std::int64_t>(0, 10'000);
          fill(in, c);
          msg = encode(c);
        }
      } else {  // the other raw types, or an output type, on a raw channel: wrong fingerprint
        if (chan == 2) msg = encode(ClusterMsg{});
        else if (in.ConsumeBool()) msg = in.ConsumeBool() ? encode(PairMsg{}) : encode(OtherCluster{});
        else msg = encode(knee_t{});
        is_wrong_type = chan != 3;
      }
      const std::string& name = chan == 0 ? raw_thigh : chan == 1 ? raw_shank : chan == 2 ? raw_pair : ch.knee;
      if (chan == 0 || chan == 1) {
        if (decodes<ClusterMsg>(msg)) ++(chan == 0 ? thigh_ok : shank_ok);
        else if (!is_wrong_type && mode != 2) is_wrong_type = true;  // undecodable: counted as malformed too
      } else if (chan == 2) {
        if (decodes<PairMsg>(msg)) { ++thigh_ok; ++shank_ok; }
        else is_wrong_type = true;
      }
      wrong_type += is_wrong_type;
      if (lcm_publish(lcm, name.c_str(), msg.data(), static_cast<unsigned>(msg.size())) != 0) std::abort();
      while (bridge.step(0) > 0) {
      }
      if (bridge.counters().malformed != wrong_type) std::abort();
    }
    bridge.publish_status();
    while (lcm_handle_timeout(lcm, 0) > 0) {
    }
    const auto& core = bridge.core();
    if (core.health(Cluster::kThigh).received != thigh_ok || core.health(Cluster::kShank).received != shank_ok)
      std::abort();
    if (catcher.statuses < 1) std::abort();
    lcm_unsubscribe(lcm, st);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  lcm_t* lcm = lcm_create("memq://");
  if (lcm == nullptr) std::abort();
  if (in.ConsumeBool()) {
    run<true>(in, lcm);
  } else {
    run<false>(in, lcm);
  }
  lcm_destroy(lcm);
  return 0;
}
