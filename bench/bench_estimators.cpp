// SPDX-License-Identifier: MIT
// Per-sample cost of gyrogonio's estimators and their parts, against an in-run yardstick.
//
// Every benchmark streams a synthetic 100 Hz recording (2^20 knee samples: walking, standing,
// sitting, with gyro offsets and noise) through the estimator, one Google Benchmark iteration per
// block of kBlock samples, each block followed by a block of the yardstick (two naive
// complementary filters per knee sample) so that both see the same load on a shared machine:
//   ns_per_sample   median over blocks of the time per knee sample (per segment sample for the parts)
//   mean_ns         the mean over blocks (includes preemption by other processes)
//   yardstick_ns    the interleaved yardstick's median, per the same unit
//   x_yardstick     ns_per_sample / yardstick_ns: the figure issue 7's goals are about
//   block_p999_ns / block_max_ns   99.9th percentile and maximum over blocks of the per-sample time
//   one_p999_ns / one_max_ns       the same over single updates (x86: TSC-timed pass of 2^17 samples)
// Google Benchmark's own Time column includes the yardstick blocks: read the counters.
#include "gyrogonio/batch.hpp"
#include "gyrogonio/butterworth.hpp"
#include "gyrogonio/fast_math.hpp"
#include "gyrogonio/methods.hpp"
#include "gyrogonio/nuller.hpp"
#include "gyrogonio/resetter.hpp"
#include "gyrogonio/robust.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <x86intrin.h>
#define GYROGONIO_BENCH_TSC 1
#endif

using namespace gyrogonio;

namespace {

constexpr double kRate = 100.0;
constexpr std::size_t kSamples = std::size_t{1} << 20;
constexpr std::size_t kBlock = 100;  // 1 s of data: ten check periods
using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------------------------------------
// Data: a leg walking (1 Hz gait), standing and sitting, each segment with its own gyro offset.

template <class S>
struct Recording {
  std::vector<double> t;
  std::vector<ClusterSample<S>> thigh, shank;
};

struct Data {
  Recording<double> d;
  Recording<float> f;
  double duration_s{};
};

const Data& data() {
  static const Data dat = [] {
    Data x;
    std::mt19937 rng(2001);
    std::normal_distribution<double> n01(0.0, 1.0);
    double phase_left = 0.0;
    int activity = 0;  // 0 walking, 1 standing, 2 sitting
    for (std::size_t k = 0; k < kSamples; ++k) {
      const double t = static_cast<double>(k) / kRate;
      if (phase_left <= 0.0) {
        activity = (activity + 1) % 3;
        phase_left = activity == 0 ? 20.0 : 4.0;
      }
      phase_left -= 1.0 / kRate;
      double th = 0, sh = 0, thd = 0, shd = 0, lin = 0.003;
      const double w = 2 * std::numbers::pi * 1.0;
      if (activity == 0) {
        th = 20 * std::sin(w * t);
        thd = 20 * w * std::cos(w * t);
        sh = th - 30 * (1 - std::cos(w * t));
        shd = thd - 30 * w * std::sin(w * t);
        lin = 0.05;
      } else if (activity == 2) {
        th = 90;
        sh = 0;
      }
      auto cluster = [&](double tilt, double rate, double off) {
        const double r = tilt * std::numbers::pi / 180;
        return ClusterSample<double>{std::cos(r) + lin * n01(rng), -std::sin(r) + lin * n01(rng),
                                     rate + off + 0.2 * n01(rng)};
      };
      x.d.t.push_back(t);
      x.d.thigh.push_back(cluster(th, thd, 1.3));
      x.d.shank.push_back(cluster(sh, shd, -0.8));
    }
    x.f.t = x.d.t;
    for (std::size_t k = 0; k < kSamples; ++k) {
      const auto& a = x.d.thigh[k];
      const auto& b = x.d.shank[k];
      x.f.thigh.push_back({static_cast<float>(a.ax_g), static_cast<float>(a.ay_g), static_cast<float>(a.gz_dps)});
      x.f.shank.push_back({static_cast<float>(b.ax_g), static_cast<float>(b.ay_g), static_cast<float>(b.gz_dps)});
    }
    x.duration_s = static_cast<double>(kSamples) / kRate;
    return x;
  }();
  return dat;
}

template <class S>
const Recording<S>& recording() {
  if constexpr (std::is_same_v<S, float>) return data().f;
  else return data().d;
}

// ---------------------------------------------------------------------------------------------
// The yardstick: the naive complementary filter of issue 7, one per segment.

template <class S>
class Complementary {
 public:
  S update(double t, const ClusterSample<S>& s) noexcept {
    const S dt = have_ ? static_cast<S>(t - t_prev_) : S{0};
    t_prev_ = t;
    have_ = true;
    const S acc = std::atan2(-s.ay_g, s.ax_g) * static_cast<S>(180 / std::numbers::pi);
    tilt_ = kA * (tilt_ + s.gz_dps * dt) + (S{1} - kA) * acc;
    return tilt_;
  }

 private:
  static constexpr S kA = static_cast<S>(0.98);
  double t_prev_{0.0};
  bool have_{false};
  S tilt_{0};
};

template <class S>
struct YardstickKnee {
  Complementary<S> thigh, shank;
  S update(double t, const ClusterSample<S>& a, const ClusterSample<S>& b) noexcept {
    return shank.update(t, b) - thigh.update(t, a);
  }
};

// ---------------------------------------------------------------------------------------------
// The harness.

/// A stream over the recording that wraps around with time still increasing.
struct Cursor {
  std::size_t i{0};
  double offset_s{0.0};
  void next() noexcept {
    if (++i == kSamples) {
      i = 0;
      offset_s += data().duration_s;
    }
  }
  double t() const noexcept { return data().d.t[i] + offset_s; }
};

/// The yardstick over one block of `n` knee samples, interleaved with the subject so that both
/// see the same machine load; returns ns per knee sample.
struct Yardstick {
  YardstickKnee<double> y;
  Cursor c;
  double sink{0};
  double block(std::size_t n) {
    const auto& r = recording<double>();
    const auto t0 = Clock::now();
    for (std::size_t k = 0; k < n; ++k, c.next()) sink += y.update(c.t(), r.thigh[c.i], r.shank[c.i]);
    const auto t1 = Clock::now();
    benchmark::DoNotOptimize(sink);
    return std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(n);
  }
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

#ifdef GYROGONIO_BENCH_TSC
double tsc_ns_per_tick() {
  static const double v = [] {
    const auto t0 = Clock::now();
    const auto c0 = __rdtsc();
    while (Clock::now() - t0 < std::chrono::milliseconds(20)) {
    }
    const auto c1 = __rdtsc();
    const auto t1 = Clock::now();
    return std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(c1 - c0);
  }();
  return v;
}
#endif

/// Runs `step(cursor)` (one sample) over blocks; `per_sample_units` is the number of yardstick
/// units one step is compared with (1 = a knee sample, 0.5 = one segment).
double median(std::vector<double> v) { return quantile(std::move(v), 0.5); }

/// Counters from the subject's per-sample block times and the interleaved yardstick's.
/// `units` converts a subject sample into yardstick knee samples (0.5 for one segment).
void report(benchmark::State& state, const std::vector<double>& blocks, const std::vector<double>& yard,
            double units) {
  double mean = 0;
  for (double b : blocks) mean += b;
  mean = blocks.empty() ? 0.0 : mean / static_cast<double>(blocks.size());
  const double med = median(blocks), ymed = median(yard) * units;
  state.counters["ns_per_sample"] = med;
  state.counters["mean_ns"] = mean;
  state.counters["yardstick_ns"] = ymed;
  state.counters["x_yardstick"] = ymed > 0 ? med / ymed : 0.0;
  state.counters["block_p999_ns"] = quantile(blocks, 0.999);
  state.counters["block_max_ns"] = blocks.empty() ? 0.0 : *std::max_element(blocks.begin(), blocks.end());
}

/// Runs `step(cursor)` (one sample) over blocks of kBlock samples, each followed by a yardstick
/// block; `units` as in report().
template <class Step>
void run_blocks(benchmark::State& state, Step&& step, double units) {
  Yardstick ys;
  Cursor c;
  for (std::size_t k = 0; k < 2000; ++k, c.next()) step(c);  // past the initialisation
  std::vector<double> blocks, yard;
  blocks.reserve(1 << 21);
  yard.reserve(1 << 21);
  for (auto _ : state) {
    const auto t0 = Clock::now();
    for (std::size_t k = 0; k < kBlock; ++k, c.next()) step(c);
    const auto t1 = Clock::now();
    if (blocks.size() < blocks.capacity()) {
      blocks.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / kBlock);
      yard.push_back(ys.block(kBlock));
    }
  }
  double one_p999 = 0.0, one_max = 0.0;
#ifdef GYROGONIO_BENCH_TSC
  {
    std::vector<double> one;
    const std::size_t n = 1 << 17;
    one.reserve(n);
    const double tick = tsc_ns_per_tick();
    std::uint64_t overhead = ~std::uint64_t{0};
    for (int i = 0; i < 1000; ++i) {
      const auto a = __rdtsc();
      const auto b = __rdtsc();
      overhead = std::min<std::uint64_t>(overhead, b - a);
    }
    for (std::size_t k = 0; k < n; ++k, c.next()) {
      const auto a = __rdtsc();
      step(c);
      const auto b = __rdtsc();
      const auto d = b - a > overhead ? b - a - overhead : 0;
      one.push_back(static_cast<double>(d) * tick);
    }
    one_p999 = quantile(one, 0.999);
    one_max = *std::max_element(one.begin(), one.end());
  }
#endif
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kBlock));
  report(state, blocks, yard, units);
  state.counters["one_p999_ns"] = one_p999;
  state.counters["one_max_ns"] = one_max;
}

// ---------------------------------------------------------------------------------------------
// Benchmarks.

template <class S>
void BM_Yardstick(benchmark::State& state) {
  const auto& r = recording<S>();
  YardstickKnee<S> y;
  run_blocks(state, [&](const Cursor& c) { benchmark::DoNotOptimize(y.update(c.t(), r.thigh[c.i], r.shank[c.i])); },
             1.0);
}

void BM_Atan2Std(benchmark::State& state) {
  const auto& r = recording<double>();
  run_blocks(state, [&](const Cursor& c) {
    benchmark::DoNotOptimize(std::atan2(-r.thigh[c.i].ay_g, r.thigh[c.i].ax_g));
  }, 0.5);
}

void BM_Atan2Fast(benchmark::State& state) {
  const auto& r = recording<double>();
  run_blocks(state, [&](const Cursor& c) {
    benchmark::DoNotOptimize(fast_atan2(-r.thigh[c.i].ay_g, r.thigh[c.i].ax_g));
  }, 0.5);
}

void BM_Filter(benchmark::State& state) {
  const auto& r = recording<double>();
  SosFilter<double> f(butterworth_lowpass(4, 2.5, kRate));
  f.reset(0.0);
  run_blocks(state, [&](const Cursor& c) { benchmark::DoNotOptimize(f.update(r.thigh[c.i].gz_dps)); }, 0.5);
}

void BM_Nuller(benchmark::State& state) {
  const auto& r = recording<double>();
  const SegmentParams p;
  const SegmentCoefficients co(p, kRate);
  AutoNuller n(p, co);
  std::size_t k = 0;
  run_blocks(state, [&](const Cursor& c) {
    n.push(r.thigh[c.i].ax_g * 10.0, r.thigh[c.i].gz_dps, true, true);
    double null = 0.0;
    if (++k % 10 == 0) benchmark::DoNotOptimize(n.check(null));
    benchmark::DoNotOptimize(null);
  }, 0.5);
}

void BM_Resetter(benchmark::State& state) {
  const auto& r = recording<double>();
  const SegmentParams p;
  const SegmentCoefficients co(p, kRate);
  AutoResetter rs(p, co);
  std::size_t k = 0;
  run_blocks(state, [&](const Cursor& c) {
    const double a = r.thigh[c.i].ax_g * 10.0;
    rs.push(a, true, a + 0.5);
    double corr = 0.0;
    if (++k % 10 == 0 && rs.check(corr)) rs.apply(corr);
    benchmark::DoNotOptimize(corr);
  }, 0.5);
}

template <class Estimator, class S>
void run_knee(benchmark::State& state, Estimator& e) {
  const auto& r = recording<S>();
  run_blocks(state, [&](const Cursor& c) {
    const auto o = e.update(c.t(), r.thigh[c.i], r.shank[c.i]);
    benchmark::DoNotOptimize(o.knee_deg);
    benchmark::DoNotOptimize(o.flags);
  }, 1.0);
}

/// A method through its static type (what a controller compiles), range(0): 1 = fast_atan2.
template <template <class> class M, class S>
void BM_Method(benchmark::State& state) {
  KneeParams p;
  p.thigh.fast_atan2 = p.shank.fast_atan2 = state.range(0) != 0;
  M<S> e(p, kRate);
  run_knee<M<S>, S>(state, e);
}

template <class S>
void BM_Acc(benchmark::State& state) {
  AccelOnlyParams a;
  a.fast_atan2 = state.range(0) != 0;
  AccelOnlyKneeEstimator<S> e(a, kRate);
  run_knee<AccelOnlyKneeEstimator<S>, S>(state, e);
}

/// `robust` (robust/knee.hpp) through its static type, default parameters.
template <class S>
void BM_Robust(benchmark::State& state) {
  RobustKneeEstimator<S> e(KneeParams{}, kRate);
  run_knee<RobustKneeEstimator<S>, S>(state, e);
}

/// Method F through AnyKneeEstimator (the CLI's runtime choice): the cost of the variant.
template <class S>
void BM_AnyF(benchmark::State& state) {
  KneeParams p;
  p.thigh.fast_atan2 = p.shank.fast_atan2 = state.range(0) != 0;
  AnyKneeEstimator<S> e(Method::F, p, kRate);
  run_knee<AnyKneeEstimator<S>, S>(state, e);
}

/// The lock-step batch path: one iteration estimates one group of lanes (batch_lane_width trials)
/// of 2^10 samples (10 s each) held in memory; time per knee sample. range(0): method index A..F,
/// range(1): 1 = fast_atan2, range(2): 1 = BatchIsa::kBaseline (the build's own lanes, no AVX2 dispatch).
template <class S>
void BM_Batch(benchmark::State& state) {
  constexpr std::size_t kTrials = 128, kLen = std::size_t{1} << 10;
  const auto& r = recording<S>();
  std::vector<BatchTrial<S>> trials;
  std::vector<std::vector<S>> knee(kTrials, std::vector<S>(kLen)), vel(kTrials, std::vector<S>(kLen));
  std::vector<std::vector<std::uint32_t>> flags(kTrials, std::vector<std::uint32_t>(kLen));
  std::vector<BatchOutput<S>> outs;
  for (std::size_t i = 0; i < kTrials; ++i) {
    const std::size_t o = i * kLen;
    trials.push_back({std::span(r.t).subspan(o, kLen), std::span(r.thigh).subspan(o, kLen),
                      std::span(r.shank).subspan(o, kLen)});
    outs.push_back({knee[i], vel[i], flags[i]});
  }
  KneeParams p;
  p.thigh.fast_atan2 = p.shank.fast_atan2 = state.range(1) != 0;
  const Method m = static_cast<Method>(state.range(0));
  const BatchIsa isa = state.range(2) != 0 ? BatchIsa::kBaseline : BatchIsa::kBest;
  const std::size_t w = batch_lane_width(isa);
  state.counters["lanes"] = static_cast<double>(w);
  Yardstick ys;
  std::vector<double> calls, yard;
  std::size_t g = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const auto st = estimate_batch<S>(isa, m, p, kRate, std::span(trials).subspan(g, w),
                                      std::span<const BatchOutput<S>>(outs).subspan(g, w));
    const auto t1 = Clock::now();
    benchmark::DoNotOptimize(st);
    benchmark::ClobberMemory();
    calls.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(w * kLen));
    yard.push_back(ys.block(w * kLen / 4));
    g = (g + w) % kTrials;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * w * kLen));
  report(state, calls, yard, 1.0);
}

}  // namespace

BENCHMARK(BM_Yardstick<double>)->Name("yardstick/double");
BENCHMARK(BM_Yardstick<float>)->Name("yardstick/float");
BENCHMARK(BM_Atan2Std)->Name("part/atan2_std");
BENCHMARK(BM_Atan2Fast)->Name("part/atan2_fast");
BENCHMARK(BM_Filter)->Name("part/butterworth4");
BENCHMARK(BM_Nuller)->Name("part/auto_nuller");
BENCHMARK(BM_Resetter)->Name("part/auto_resetter");

#define GYROGONIO_METHOD_BENCH(M, letter)                                                    \
  BENCHMARK(BM_Method<M, double>)->Name("method/" letter "/double")->ArgName("fast")->Arg(0); \
  BENCHMARK(BM_Method<M, float>)->Name("method/" letter "/float")->ArgName("fast")->Arg(0)
GYROGONIO_METHOD_BENCH(MethodA, "A");
GYROGONIO_METHOD_BENCH(MethodB, "B");
GYROGONIO_METHOD_BENCH(MethodC, "C");
GYROGONIO_METHOD_BENCH(MethodD, "D");
GYROGONIO_METHOD_BENCH(MethodE, "E");
GYROGONIO_METHOD_BENCH(MethodF, "F");
#undef GYROGONIO_METHOD_BENCH
BENCHMARK(BM_Method<MethodF, double>)->Name("method/F/double")->ArgName("fast")->Arg(1);
BENCHMARK(BM_Method<MethodF, float>)->Name("method/F/float")->ArgName("fast")->Arg(1);
BENCHMARK(BM_Acc<double>)->Name("method/acc/double")->ArgName("fast")->Arg(0)->Arg(1);
BENCHMARK(BM_Acc<float>)->Name("method/acc/float")->ArgName("fast")->Arg(0);
BENCHMARK(BM_AnyF<double>)->Name("any/F/double")->ArgName("fast")->Arg(0)->Arg(1);
BENCHMARK(BM_Robust<double>)->Name("method/robust/double");
BENCHMARK(BM_Batch<double>)
    ->Name("batch/double")
    ->ArgNames({"method", "fast", "baseline"})
    ->Args({static_cast<int>(Method::B), 1, 0})
    ->Args({static_cast<int>(Method::C), 1, 0})
    ->Args({static_cast<int>(Method::E), 1, 0})
    ->Args({static_cast<int>(Method::F), 1, 0})
    ->Args({static_cast<int>(Method::F), 1, 1})
    ->Args({static_cast<int>(Method::F), 0, 0});
BENCHMARK(BM_Batch<float>)
    ->Name("batch/float")
    ->ArgNames({"method", "fast", "baseline"})
    ->Args({static_cast<int>(Method::F), 1, 0});

BENCHMARK_MAIN();
