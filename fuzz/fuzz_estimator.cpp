// SPDX-License-Identifier: MIT
// libFuzzer: the estimators themselves, every method (A–F, acc, robust when present) in float or
// double, on arbitrary finite and non-finite sample streams and time stamps. Invariants checked
// at every sample (a violation aborts, which libFuzzer reports as a crash):
//  - every output number is finite, whatever the values (implausible finite values such as a
//    flipped exponent are treated as invalid, finding 4 in docs/reliability.md);
//  - knee_deg in [-180, 180]; flags == thigh | shank << 16;
//  - a time stamp that is not finite or not above the last accepted one is flagged
//    kTimeNonIncreasing on both segments and the tilt is held;
//  - a non-finite sensor value is flagged kInputNonFinite on its own segment.
#include "support.hpp"

#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <type_traits>

using namespace gyrogonio;

namespace {

/// Names the broken invariant (and the method), then aborts: libFuzzer saves the input.
[[noreturn]] void fail(const std::string& method, const char* what, double t) {
  std::fprintf(stderr, "fuzz_estimator: method %s: %s (t = %.17g)\n", method.c_str(), what, t);
  std::abort();
}

double value(FuzzedDataProvider& in, double typical) {
  switch (in.ConsumeIntegralInRange<int>(0, 15)) {
    case 0: return std::numeric_limits<double>::quiet_NaN();
    case 1: return std::numeric_limits<double>::infinity();
    case 2: return -std::numeric_limits<double>::infinity();
    case 3: return in.ConsumeFloatingPoint<double>();  // anything, including absurd sizes
    case 4: return 0.0;
    case 5: return std::numeric_limits<double>::denorm_min();
    default: return in.ConsumeFloatingPointInRange<double>(-typical, typical);
  }
}

/// Out-of-range double → float is undefined behaviour in C++: saturate to ±inf as a sensor
/// driver would have to.
template <class S>
S to(double v) {
  if constexpr (std::is_same_v<S, float>) {
    if (std::isfinite(v) && std::abs(v) > std::numeric_limits<float>::max()) return v > 0 ? INFINITY : -INFINITY;
  }
  return static_cast<S>(v);
}

template <class S>
void run(FuzzedDataProvider& in, const std::string& method, double rate_hz, const KneeParams& p) {
  auto ests = rel::methods_under_test<S>(p, rate_hz, method);
  if (ests.empty()) return;
  auto& e = ests.front();
  const bool acc = e.name == "acc";
  double t = in.ConsumeFloatingPointInRange<double>(-1e6, 1e9);
  double last_accepted = -std::numeric_limits<double>::infinity();
  KneeOutput<S> prev{};
  bool have_prev = false;
  while (in.remaining_bytes() > 0) {
    const int kind = in.ConsumeIntegralInRange<int>(0, 15);
    double ti;
    switch (kind) {
      case 0: ti = t; break;                                                       // repeat
      case 1: ti = t - in.ConsumeFloatingPointInRange<double>(0.0, 100.0); break;  // backwards
      case 2: ti = t + in.ConsumeFloatingPointInRange<double>(0.0, 1e6); break;    // jump
      case 3: ti = value(in, 1e12); break;                                         // anything
      default: ti = t + (1.0 + in.ConsumeFloatingPointInRange<double>(-0.5, 0.5)) / rate_hz; break;
    }
    if (std::isfinite(ti)) t = ti;
    ClusterSample<double> th{value(in, 4.0), value(in, 4.0), value(in, 2000.0)};
    ClusterSample<double> sh{value(in, 4.0), value(in, 4.0), value(in, 2000.0)};
    const ClusterSample<S> a{to<S>(th.ax_g), to<S>(th.ay_g), to<S>(th.gz_dps)};
    const ClusterSample<S> b{to<S>(sh.ax_g), to<S>(sh.ay_g), to<S>(sh.gz_dps)};
    const KneeOutput<S> o = e.update(ti, a, b);
    if (!rel::all_finite(o)) fail(e.name, "non-finite output", ti);
    if (!(o.knee_deg >= S(-180) && o.knee_deg <= S(180))) fail(e.name, "knee_deg outside [-180, 180]", ti);
    if (o.flags != (o.thigh.flags | (o.shank.flags << kShankShift))) fail(e.name, "knee flags != thigh | shank << 16", ti);
    if (acc) {
      // Method acc keeps a time check per segment (finding 5 in docs/reliability.md, fixed);
      // checked per segment, from the flags it reports.
      const SegmentOutput<S>* seg[2] = {&o.thigh, &o.shank};
      const SegmentOutput<S>* was[2] = {&prev.thigh, &prev.shank};
      const ClusterSample<S>* in[2] = {&a, &b};
      for (int k = 0; k < 2; ++k) {
        if (seg[k]->flags & kTimeNonIncreasing) {
          if (have_prev && seg[k]->tilt_deg != was[k]->tilt_deg) fail(e.name, "tilt changed on a dropped sample", ti);
        } else if ((!std::isfinite(double(in[k]->ax_g)) || !std::isfinite(double(in[k]->ay_g))) &&
                   !(seg[k]->flags & kInputNonFinite)) {
          fail(e.name, "non-finite accelerometer input not flagged", ti);
        }
      }
      prev = o;
      have_prev = true;
      continue;
    }
    const bool accepted = std::isfinite(ti) && ti > last_accepted;
    if (!accepted) {
      if (!(o.thigh.flags & kTimeNonIncreasing) || !(o.shank.flags & kTimeNonIncreasing))
        fail(e.name, "dropped time stamp not flagged kTimeNonIncreasing", ti);
      if (have_prev && (o.thigh.tilt_deg != prev.thigh.tilt_deg || o.shank.tilt_deg != prev.shank.tilt_deg))
        fail(e.name, "tilt changed on a dropped sample", ti);
      continue;
    }
    last_accepted = ti;
    auto bad = [&](const ClusterSample<S>& c) {
      const bool acc_bad = !std::isfinite(double(c.ax_g)) || !std::isfinite(double(c.ay_g));
      return acc ? acc_bad : acc_bad || !std::isfinite(double(c.gz_dps));
    };
    if (bad(a) && !(o.thigh.flags & kInputNonFinite)) fail(e.name, "non-finite thigh input not flagged", ti);
    if (bad(b) && !(o.shank.flags & kInputNonFinite)) fail(e.name, "non-finite shank input not flagged", ti);
    prev = o;
    have_prev = true;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  static const char* kMethods[] = {"A", "B", "C", "D", "E", "F", "acc", "robust"};
  const std::string method = kMethods[in.ConsumeIntegralInRange<int>(0, 7)];
  const bool use_float = in.ConsumeBool();
  const double rates[] = {50.0, 100.0, 250.0, 1000.0};
  const double rate_hz = rates[in.ConsumeIntegralInRange<int>(0, 3)];
  KneeParams p;
  if (in.ConsumeBool()) {
    for (SegmentParams* s : {&p.thigh, &p.shank}) {
      s->gyro_range_dps = 300.0;
      s->accel_range_g = 2.0;
    }
  }
  if (in.ConsumeBool()) p.velocity_lowpass_hz = 10.0;
  if (in.ConsumeBool()) p.thigh.reset_rule = p.shank.reset_rule = ResetRule::kLiteral;
  if (in.ConsumeBool()) p.thigh.fast_atan2 = p.shank.fast_atan2 = true;
  if (use_float) run<float>(in, method, rate_hz, p);
  else run<double>(in, method, rate_hz, p);
  return 0;
}
