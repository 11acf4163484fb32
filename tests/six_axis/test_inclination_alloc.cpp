// SPDX-License-Identifier: MIT
// InclinationEstimator::update() allocates nothing: a counting global operator new around the hot
// loop, over a trial that takes every branch (start, rest, motion, saturation, NaN, a gap, time
// going back). smooth_inclination() writes into the caller's span and allocates nothing either;
// nor do HingeAxisEstimator::update() (first solve and refinements), identify_hinge_axes() and
// SixAxisKnee::update().
#include "sim6.hpp"
#include "../lcm/alloc_counter.hpp"

#include "gyrogonio/hinge.hpp"
#include "gyrogonio/inclination.hpp"
#include "gyrogonio/six_axis_knee.hpp"

#include <catch2/catch_template_test_macros.hpp>
#include <catch2/catch_test_macros.hpp>

#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

// The counting operator new shared with the bridge tests: tests/lcm/alloc_counter.{hpp,cpp}.

TEMPLATE_TEST_CASE("inclination update() and smooth_inclination() allocate nothing", "[six_axis][alloc]", float,
                   double) {
  using namespace gyrogonio;
  six_axis_test::SimSpec s;
  s.duration_s = 30;
  s.omega_dps = [](double t) {
    return detail::Vec3{t < 5 ? 0.0 : 80 * std::sin(t), t < 5 ? 0.0 : 40 * std::cos(0.7 * t), 0.0};
  };
  const auto tr = six_axis_test::simulate6(s);
  InclinationParams p;
  p.gyro_range_dps = 70;
  InclinationEstimator<TestType> e(p, 200.0);
  std::vector<ImuSample<TestType>> in(tr.t.size());
  std::vector<double> t(tr.t.size());
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    const auto& x = tr.imu[i];
    in[i] = {TestType(x[0]), TestType(x[1]), TestType(x[2]), TestType(x[3]), TestType(x[4]), TestType(x[5])};
    t[i] = tr.t[i] + (i > 4000 ? 1.0 : 0.0);
  }
  in[3000].ax_g = std::numeric_limits<TestType>::quiet_NaN();
  std::vector<InclinationOutput<TestType>> out(in.size());
  std::uint32_t seen = 0;
  g_allocations = 0;
  g_counting = true;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const auto o = e.update(i == 2000 ? 0.0 : t[i], in[i]);
    seen |= o.flags;
  }
  smooth_inclination<TestType>(p, 200.0, t, in, out);
  g_counting = false;
  CHECK(g_allocations == 0);
  CHECK((seen & kAtRest) != 0);
  CHECK((seen & kGyroSaturated) != 0);
  CHECK((seen & kInputNonFinite) != 0);
  CHECK((seen & kTimeGap) != 0);
  CHECK((seen & kTimeNonIncreasing) != 0);
}

TEST_CASE("hinge axes and SixAxisKnee allocate nothing", "[six_axis][alloc]") {
  using namespace gyrogonio;
  std::vector<std::array<double, 3>> w1, w2;
  for (int i = 0; i < 3000; ++i) {
    const double t = i / 100.0;
    w1.push_back({20 * std::sin(0.45 * 6.28 * t), 15 * std::sin(0.6 * 6.28 * t), 60 * std::sin(0.9 * 6.28 * t)});
    w2.push_back({w1.back()[0], w1.back()[1], w1.back()[2] + 100 * std::cos(0.9 * 6.28 * t)});
  }
  HingeAxisEstimator<512> est;
  SixAxisKneeParams kp;
  kp.align_at_start = true;
  SixAxisKnee<double, 512> knee(kp, 100.0);
  int changes = 0;
  g_allocations = 0;
  g_counting = true;
  for (std::size_t i = 0; i < w1.size(); ++i) {
    changes += est.update(w1[i], w2[i]) ? 1 : 0;
    const ImuSample<double> a{0, 0, 1, w1[i][0], w1[i][1], w1[i][2]}, b{0, 0, 1, w2[i][0], w2[i][1], w2[i][2]};
    knee.update(static_cast<double>(i) / 100.0, a, b);
  }
  const HingeAxes h = identify_hinge_axes(w1, w2);
  g_counting = false;
  CHECK(g_allocations == 0);
  CHECK(changes > 5);  // the first solve and refinements ran inside the counted loop
  CHECK(h.valid);
  CHECK(knee.hinge().axes().valid);
}

TEST_CASE("the allocation counter of these tests counts (a control)", "[six_axis][alloc]") {
  g_allocations = 0;
  g_counting = true;
  {
    std::vector<double> v(100);  // its storage comes through ::operator new (not elidable)
    v[7] = 1.0;
  }
  g_counting = false;
  CHECK(g_allocations >= 1);
}
