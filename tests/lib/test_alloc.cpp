// SPDX-License-Identifier: MIT
// update() never allocates: a counting global operator new around the hot loop
// (the technique of drake's LimitMalloc).
#include "support.hpp"

#include "gyrogonio/gyrogonio.hpp"

#include <catch2/catch_template_test_macros.hpp>
#include <catch2/catch_test_macros.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

// GCC 12 pairs the inlined replacement operator new with std::free and warns; the pairing is ours.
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

TEMPLATE_TEST_CASE("update() allocates nothing, for every method", "[alloc]", float, double) {
  using namespace gyrogonio;
  KneeParams p;
  p.velocity_lowpass_hz = 10.0;
  for (Method m : kAllMethods) {
    CAPTURE(method_name(m));
    AnyKneeEstimator<TestType> e(m, p, 100.0, AccelOnlyParams{2.5});
    // a sweep with faults: every branch (init, null, reset, gap, NaN, time going back) is taken
    g_allocations = 0;
    g_counting = true;
    double t = 0.0;
    for (int k = 0; k < 3000; ++k) {
      t += (k == 1500) ? 1.0 : 0.01;
      const double th = 40.0 * std::sin(0.01 * k) + (k > 2000 ? 3.0 : 0.0);
      auto a = gyrogonio::test::reading<TestType>(th, 0.4 * std::cos(0.01 * k), 0.7);
      if (k % 97 == 0) a.gz_dps = std::numeric_limits<TestType>::quiet_NaN();
      const auto o = e.update(k == 1700 ? t - 0.5 : t, a, gyrogonio::test::reading<TestType>(2 * th, 0.0, -0.3));
      (void)o;
    }
    g_counting = false;
    CHECK(g_allocations.load() == 0);
  }
  // the counter itself works: a vector allocates
  g_allocations = 0;
  g_counting = true;
  std::vector<int>* v = new std::vector<int>(10);
  g_counting = false;
  delete v;
  CHECK(g_allocations.load() >= 2);
}
