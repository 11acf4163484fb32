// SPDX-License-Identifier: MIT
// Evaluation maths (eval.hpp) against scipy (tests/golden/gen_golden.py) and analytic values.
#include <gyrogonio/eval.hpp>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <cmath>
#include <algorithm>
#include <iterator>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

#include "../golden/golden_vectors.hpp"

namespace {

using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

TEST_CASE("rms_difference", "[eval]") {
  SECTION("analytic value") {
    const std::vector<double> a{1.0, 2.0, 3.0}, b{1.0, 2.0, 5.0};
    CHECK_THAT(gyrogonio::rms_difference(a, b), WithinRel(std::sqrt(4.0 / 3.0), 1e-15));
  }
  SECTION("pairs with a NaN on either side are skipped") {
    const std::vector<double> a{1.0, kNaN, 3.0, 4.0}, b{0.0, 5.0, kNaN, 6.0};
    CHECK_THAT(gyrogonio::rms_difference(a, b), WithinRel(std::sqrt((1.0 + 4.0) / 2.0), 1e-15));
  }
  SECTION("no pair left gives NaN") {
    const std::vector<double> a{kNaN, 1.0}, b{2.0, kNaN};
    CHECK(std::isnan(gyrogonio::rms_difference(a, b)));
    CHECK(std::isnan(gyrogonio::rms_difference({}, {})));
  }
  SECTION("different lengths throw") {
    const std::vector<double> a{1.0, 2.0}, b{1.0};
    REQUIRE_THROWS_WITH(gyrogonio::rms_difference(a, b), ContainsSubstring("rms_difference") && ContainsSubstring("2"));
  }
}

TEST_CASE("mean_sd", "[eval]") {
  SECTION("sample SD (n - 1)") {
    const std::vector<double> x{2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0};
    const auto r = gyrogonio::mean_sd(x);
    CHECK(r.n == 8);
    CHECK_THAT(r.mean, WithinRel(5.0, 1e-15));
    CHECK_THAT(r.sd, WithinRel(std::sqrt(32.0 / 7.0), 1e-15));
  }
  SECTION("NaN values are skipped") {
    const std::vector<double> x{1.0, kNaN, 3.0};
    const auto r = gyrogonio::mean_sd(x);
    CHECK(r.n == 2);
    CHECK(r.mean == 2.0);
    CHECK_THAT(r.sd, WithinRel(std::sqrt(2.0), 1e-15));
  }
  SECTION("small offsets on a large mean keep their SD") {
    const std::vector<double> x{1e9 + 1.0, 1e9 + 2.0, 1e9 + 3.0};
    CHECK_THAT(gyrogonio::mean_sd(x).sd, WithinRel(1.0, 1e-12));
  }
  SECTION("too few values") {
    const std::vector<double> one{4.0};
    CHECK(gyrogonio::mean_sd(one).mean == 4.0);
    CHECK(std::isnan(gyrogonio::mean_sd(one).sd));
    CHECK(gyrogonio::mean_sd({}).n == 0);
    CHECK(std::isnan(gyrogonio::mean_sd({}).mean));
  }
}

TEST_CASE("Student's t from the regularized incomplete beta", "[eval][golden]") {
  SECTION("I_x(a, b) agrees with scipy.special.betainc") {
    for (const auto& g : golden::kBetaInc) {
      CAPTURE(g.a, g.b, g.x);
      CHECK_THAT(gyrogonio::regularized_incomplete_beta(g.a, g.b, g.x), WithinAbs(g.value, 1e-13 + 1e-12 * g.value));
    }
  }
  SECTION("I_x(a, b) analytic cases") {
    CHECK_THAT(gyrogonio::regularized_incomplete_beta(1.0, 1.0, 0.3), WithinRel(0.3, 1e-14));
    CHECK_THAT(gyrogonio::regularized_incomplete_beta(2.0, 1.0, 0.3), WithinRel(0.09, 1e-14));  // x^a for b = 1
    CHECK_THAT(gyrogonio::regularized_incomplete_beta(1.0, 3.0, 0.3), WithinRel(1.0 - 0.7 * 0.7 * 0.7, 1e-14));
    CHECK(std::isnan(gyrogonio::regularized_incomplete_beta(-1.0, 1.0, 0.5)));
    CHECK(std::isnan(gyrogonio::regularized_incomplete_beta(1.0, 1.0, 1.5)));
  }
  SECTION("two-sided p agrees with 2 * scipy.stats.t.sf(|t|, df)") {
    for (const auto& g : golden::kStudent) {
      CAPTURE(g.t, g.df);
      CHECK_THAT(gyrogonio::student_t_two_sided_p(g.t, g.df), WithinRel(g.p, 1e-11));
    }
  }
  SECTION("df = 1 is the Cauchy distribution") {
    // P(|T| >= t) = 1 - 2 atan(t) / pi
    for (double t : {0.1, 1.0, 3.0, 50.0})
      CHECK_THAT(gyrogonio::student_t_two_sided_p(t, 1.0), WithinRel(1.0 - 2.0 * std::atan(t) / std::numbers::pi, 1e-12));
  }
}

TEST_CASE("paired_ttest", "[eval][golden]") {
  SECTION("agrees with scipy.stats.ttest_rel") {
    for (const auto& g : golden::kTTests) {
      CAPTURE(g.n);
      const auto n = static_cast<std::size_t>(g.n);
      const auto r = gyrogonio::paired_ttest(std::span<const double>(g.a, n), std::span<const double>(g.b, n));
      CHECK(r.df == g.df);
      CHECK_THAT(r.t, WithinRel(g.t, 1e-11));
      CHECK_THAT(r.p, WithinRel(g.p, 1e-10));
      CHECK_THAT(r.mean_diff, WithinRel(g.mean_diff, 1e-12));
    }
  }
  SECTION("pairs with a NaN are dropped") {
    const auto& g = golden::kTTests[0];
    std::vector<double> a(g.a, g.a + g.n), b(g.b, g.b + g.n);
    a.push_back(kNaN);
    b.push_back(100.0);
    a.push_back(-50.0);
    b.push_back(kNaN);
    const auto r = gyrogonio::paired_ttest(a, b);
    CHECK(r.df == g.df);
    CHECK_THAT(r.p, WithinRel(g.p, 1e-10));
  }
  SECTION("degenerate inputs") {
    const std::vector<double> a{1.0, 2.0, 3.0};
    const std::vector<double> shifted{0.5, 1.5, 2.5};
    const auto constant = gyrogonio::paired_ttest(a, shifted);  // every difference is 0.5
    CHECK(std::isinf(constant.t));
    CHECK(constant.t > 0.0);
    CHECK(constant.p == 0.0);
    const auto same = gyrogonio::paired_ttest(a, a);
    CHECK(std::isnan(same.t));
    CHECK(std::isnan(same.p));
    const std::vector<double> one{1.0}, other{2.0};
    CHECK(std::isnan(gyrogonio::paired_ttest(one, other).p));
    CHECK(gyrogonio::paired_ttest(one, other).df == 0);
    CHECK(gyrogonio::paired_ttest({}, {}).df == 0);
    REQUIRE_THROWS_AS(gyrogonio::paired_ttest(a, one), std::invalid_argument);
  }
}

TEST_CASE("difference_velocity is eq. (10) with each sample's own dt", "[eval]") {
  const std::vector<double> t{0.0, 0.1, 0.3, 0.3, 0.4};
  const std::vector<double> ang{0.0, 1.0, 5.0, 6.0, kNaN};
  const auto v = gyrogonio::difference_velocity(t, ang);
  REQUIRE(v.size() == 5);
  CHECK(std::isnan(v[0]));  // no predecessor
  CHECK_THAT(v[1], WithinRel(10.0, 1e-12));
  CHECK_THAT(v[2], WithinRel(20.0, 1e-12));
  CHECK(std::isnan(v[3]));  // dt == 0
  CHECK(std::isnan(v[4]));  // NaN angle
  REQUIRE_THROWS_WITH(gyrogonio::difference_velocity(t, std::vector<double>{1.0}), ContainsSubstring("t_s"));
}

TEST_CASE("the central difference is exact on a quadratic where eq. (10) lags half a sample", "[eval]") {
  // a(t) = 3 t^2 at irregular but symmetric-enough steps: the central quotient over [t-h1, t+h2] of a
  // quadratic is exact at the midpoint of the interval; with equal steps that is the sample itself.
  std::vector<double> t, a;
  for (int k = 0; k <= 100; ++k) {
    t.push_back(0.01 * k);
    a.push_back(3.0 * t.back() * t.back());
  }
  const auto back = gyrogonio::difference_velocity(t, a);
  const auto cent = gyrogonio::difference_velocity(t, a, gyrogonio::VelocityDiff::kCentral);
  CHECK(std::isnan(cent[0]));
  for (int k = 1; k < 100; ++k) {
    const double truth = 6.0 * t[static_cast<std::size_t>(k)];
    CHECK_THAT(cent[static_cast<std::size_t>(k)], WithinAbs(truth, 1e-9));
    // backward: 6 t - 3 dt, i.e. the derivative half a sample earlier
    CHECK_THAT(back[static_cast<std::size_t>(k)], WithinAbs(truth - 3.0 * 0.01, 1e-9));
  }
  CHECK_THAT(cent[100], WithinAbs(back[100], 0.0));  // the last sample falls back to eq. (10)
  // The backward default is unchanged, bit for bit.
  const auto dflt = gyrogonio::difference_velocity(t, a, gyrogonio::VelocityDiff::kBackward);
  CHECK(std::equal(back.begin() + 1, back.end(), dflt.begin() + 1));
}

TEST_CASE("holm_adjust: Holm's step-down p-values", "[eval]") {
  // Sorted 0.005, 0.01, 0.03, 0.04 (m = 4): 0.02, max(0.02, 0.03), max(0.03, 0.06), max(0.06, 0.04).
  const std::vector<double> p{0.01, 0.04, 0.03, 0.005, kNaN};
  const auto q = gyrogonio::holm_adjust(p);
  REQUIRE(q.size() == 5);
  CHECK_THAT(q[0], WithinAbs(0.03, 1e-15));
  CHECK_THAT(q[1], WithinAbs(0.06, 1e-15));
  CHECK_THAT(q[2], WithinAbs(0.06, 1e-15));
  CHECK_THAT(q[3], WithinAbs(0.02, 1e-15));
  CHECK(std::isnan(q[4]));
  CHECK(gyrogonio::holm_adjust(std::vector<double>{0.6, 0.7})[0] == 1.0);  // capped at 1
  CHECK(gyrogonio::holm_adjust(std::vector<double>{}).empty());
}

TEST_CASE("process_reference: zero-phase 2nd-order 2.5 Hz, then eq. (10)", "[eval][golden]") {
  SECTION("agrees with scipy on a jittered record with a NaN gap") {
    const auto r = gyrogonio::process_reference(golden::kRefTime, golden::kRefAngle);
    const std::size_t n = std::size(golden::kRefTime);
    REQUIRE(r.angle_deg.size() == n);
    REQUIRE(r.velocity_dps.size() == n);
    double dev_angle = 0.0, dev_vel = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      CAPTURE(i);
      REQUIRE(std::isnan(r.angle_deg[i]) == std::isnan(golden::kRefFiltered[i]));
      REQUIRE(std::isnan(r.velocity_dps[i]) == std::isnan(golden::kRefVelocity[i]));
      if (!std::isnan(r.angle_deg[i])) dev_angle = std::max(dev_angle, std::abs(r.angle_deg[i] - golden::kRefFiltered[i]));
      if (!std::isnan(r.velocity_dps[i]))
        dev_vel = std::max(dev_vel, std::abs(r.velocity_dps[i] - golden::kRefVelocity[i]));
    }
    CHECK(dev_angle < 1e-10 * 30.0);
    CHECK(dev_vel < 1e-8 * 100.0);
  }
  SECTION("a constant angle stays constant with zero velocity") {
    std::vector<double> t, a;
    for (int k = 0; k < 50; ++k) {
      t.push_back(0.01 * k);
      a.push_back(42.0);
    }
    const auto r = gyrogonio::process_reference(t, a);
    for (std::size_t k = 0; k < a.size(); ++k) CHECK_THAT(r.angle_deg[k], WithinAbs(42.0, 1e-11));
    for (std::size_t k = 1; k < a.size(); ++k) CHECK_THAT(r.velocity_dps[k], WithinAbs(0.0, 1e-8));
  }
  SECTION("bad input throws") {
    const std::vector<double> t{0.0, 0.01, 0.02}, a{1.0, 2.0, 3.0};
    REQUIRE_THROWS_WITH(gyrogonio::process_reference(t, std::vector<double>{1.0}), ContainsSubstring("angle_deg"));
    REQUIRE_THROWS_WITH(gyrogonio::process_reference(std::vector<double>{0.0, 0.0}, std::vector<double>{1.0, 2.0}),
                        ContainsSubstring("t_s"));
    REQUIRE_THROWS_WITH(gyrogonio::process_reference(t, a, 60.0), ContainsSubstring("cutoff_hz"));
    REQUIRE_THROWS_WITH(gyrogonio::process_reference(t, a, 2.5, 0), ContainsSubstring("order"));
  }
}

TEST_CASE("hf_residual_rms reproduces Table 5's residual", "[eval][golden]") {
  SECTION("agrees with scipy for unfiltered and 2nd-order-filtered signals") {
    for (const auto& g : golden::kResidual) {
      CAPTURE(g.cutoff_hz);
      CHECK_THAT(gyrogonio::hf_residual_rms(golden::kResidualSignal, golden::kResidualRate, g.cutoff_hz),
                 WithinRel(g.rms, 1e-10));
    }
  }
  SECTION("lower pre-filter cutoffs leave less residual") {
    double last = std::numeric_limits<double>::infinity();
    for (double fc : {0.0, 30.0, 10.0, 5.0, 2.5}) {
      const double r = gyrogonio::hf_residual_rms(golden::kResidualSignal, golden::kResidualRate, fc);
      CHECK(r < last);
      last = r;
    }
  }
  SECTION("a constant signal has no residual, including the start") {
    const std::vector<double> x(100, -12.5);
    CHECK_THAT(gyrogonio::hf_residual_rms(x, 100.0, 10.0), WithinAbs(0.0, 1e-12));
    CHECK_THAT(gyrogonio::hf_residual_rms(x, 100.0, 0.0), WithinAbs(0.0, 1e-12));
  }
  SECTION("NaN samples split the signal into runs handled separately") {
    const std::span<const double> sig{golden::kResidualSignal};
    const auto first = sig.subspan(0, 120), second = sig.subspan(130);
    std::vector<double> gapped(sig.begin(), sig.end());
    for (std::size_t i = 120; i < 130; ++i) gapped[i] = kNaN;
    const double r1 = gyrogonio::hf_residual_rms(first, 100.0, 5.0);
    const double r2 = gyrogonio::hf_residual_rms(second, 100.0, 5.0);
    const double n1 = static_cast<double>(first.size()), n2 = static_cast<double>(second.size());
    CHECK_THAT(gyrogonio::hf_residual_rms(gapped, 100.0, 5.0),
               WithinRel(std::sqrt((n1 * r1 * r1 + n2 * r2 * r2) / (n1 + n2)), 1e-12));
    CHECK(std::isnan(gyrogonio::hf_residual_rms(std::vector<double>(5, kNaN), 100.0, 5.0)));
  }
  SECTION("bad cutoffs throw") {
    REQUIRE_THROWS_WITH(gyrogonio::hf_residual_rms(golden::kResidualSignal, 100.0, -1.0), ContainsSubstring("cutoff_hz"));
    REQUIRE_THROWS_WITH(gyrogonio::hf_residual_rms(golden::kResidualSignal, 100.0, 50.0), ContainsSubstring("cutoff_hz"));
  }
}
