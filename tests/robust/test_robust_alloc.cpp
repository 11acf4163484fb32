// SPDX-License-Identifier: MIT
// RobustKneeEstimator::update() allocates nothing: a counting global operator new around the hot
// loop (drake's LimitMalloc technique), over a trial that takes every branch (initialisation, rest,
// motion, saturation, a gap, NaN, time going back).
#include "chain_sim.hpp"

#include "gyrogonio/gyrogonio.hpp"

#include <catch2/catch_template_test_macros.hpp>
#include <catch2/catch_test_macros.hpp>

#include <atomic>
#include <cstdlib>
#include <limits>
#include <new>

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
// The nothrow forms too (std::stable_sort's temporary buffer uses them): every allocation that
// reaches the replaced operator delete must come from malloc.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }

TEMPLATE_TEST_CASE("robust update() allocates nothing", "[robust][alloc]", float, double) {
  using namespace gyrogonio;
  namespace rt = gyrogonio::robust_test;
  rt::Errors err;
  err.gyro_range_dps = 100.0;
  const rt::Trial tr = rt::simulate(rt::walking(0.9, 20.0), rt::Body{}, err, 100.0, 3);
  KneeParams kp;
  kp.thigh.gyro_range_dps = kp.shank.gyro_range_dps = 100.0;
  kp.velocity_lowpass_hz = 10.0;
  RobustParams rp;
  rp.align_at_start = true;
  AnyKneeEstimator<TestType> e(Method::Robust, kp, 100.0, {}, rp);
  auto cs = [](const ClusterSample<double>& s) {
    return ClusterSample<TestType>{static_cast<TestType>(s.ax_g), static_cast<TestType>(s.ay_g),
                                   static_cast<TestType>(s.gz_dps)};
  };
  g_allocations = 0;
  g_counting = true;
  std::uint32_t seen = 0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    double t = tr.t[k] + (k > 1500 ? 1.0 : 0.0);  // a gap
    if (k == 1700) t -= 0.5;                       // time going back
    auto th = cs(tr.thigh[k]);
    if (k > 1000 && k % 97 == 0) th.gz_dps = std::numeric_limits<TestType>::quiet_NaN();
    if (k > 1000 && k % 89 == 0) th.ax_g = std::numeric_limits<TestType>::infinity();
    seen |= e.update(t, th, cs(tr.shank[k])).flags;
  }
  g_counting = false;
  CHECK(g_allocations.load() == 0);
  // the branches were taken
  CHECK((seen & kAtRest) != 0);
  CHECK((seen & (kGyroSaturated << kShankShift)) != 0);
  CHECK((seen & kTimeGap) != 0);
  CHECK((seen & kTimeNonIncreasing) != 0);
  CHECK((seen & kInputNonFinite) != 0);
  // the counter itself works
  g_allocations = 0;
  g_counting = true;
  auto* v = new std::vector<int>(10);
  g_counting = false;
  delete v;
  CHECK(g_allocations.load() >= 2);
}
