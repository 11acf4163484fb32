// SPDX-License-Identifier: MIT
// Accelerometer tilt, wrapping, calibration and axis mapping.
#include "support.hpp"

#include "gyrogonio/calibration.hpp"
#include "gyrogonio/tilt.hpp"

#include <catch2/catch_approx.hpp>
#include <catch2/catch_template_test_macros.hpp>
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

using namespace gyrogonio;

TEMPLATE_TEST_CASE("accel_tilt_deg inverts the still-segment reading over the full circle", "[tilt]", float, double) {
  for (int d = -179; d < 180; d += 7) {
    const auto s = gyrogonio::test::reading<TestType>(d, 0.0);
    CHECK(static_cast<double>(accel_tilt_deg(s.ax_g, s.ay_g)) == Catch::Approx(d).margin(1e-4));
    // scale-free: a cluster under 1.5 g of specific force along the same direction reads the same tilt
    CHECK(static_cast<double>(accel_tilt_deg(TestType(1.5) * s.ax_g, TestType(1.5) * s.ay_g)) ==
          Catch::Approx(d).margin(1e-4));
  }
}

TEST_CASE("wrap_deg maps into the half-open interval -180 to 180 deg", "[tilt]") {
  CHECK(wrap_deg(180.0) == -180.0);
  CHECK(wrap_deg(-180.0) == -180.0);
  CHECK(wrap_deg(540.0 + 10.0) == Catch::Approx(-170.0));
  CHECK(wrap_deg(-725.0) == Catch::Approx(-5.0));
  CHECK(unwrap_near_deg(-179.0, 179.0) == Catch::Approx(181.0));
}

TEST_CASE("±1 g calibration recovers offset and scale", "[calibration]") {
  // raw = offset + scale * g: an ADXL202-like axis at 1.5 V bias, 0.312 V/g
  const auto c = AxisCalibration::from_plus_minus_1g(1.5 + 0.312, 1.5 - 0.312);
  CHECK(c.offset == Catch::Approx(1.5));
  CHECK(c.scale == Catch::Approx(0.312));
  CHECK(c.apply(1.5 + 0.5 * 0.312) == Catch::Approx(0.5));
  CHECK_THROWS_WITH(AxisCalibration::from_plus_minus_1g(2.0, 2.0), Catch::Matchers::ContainsSubstring("equal"));
  const auto m = AccelCalibration::from_axes(c, AxisCalibration::from_plus_minus_1g(-1.0, 3.0));
  double ax = 1.5 + 0.312, ay = 1.0;
  m.apply(ax, ay);
  CHECK(ax == Catch::Approx(1.0));
  CHECK(ay == Catch::Approx(0.0).margin(1e-12));
}

TEST_CASE("axis maps are parsed and applied", "[axes]") {
  const auto m = AxisMap::parse("x=-ay, y=ax, z=-gz");
  const auto s = m.apply(ClusterSample<double>{0.1, 0.9, 5.0});
  CHECK(s.ax_g == Catch::Approx(-0.9));
  CHECK(s.ay_g == Catch::Approx(0.1));
  CHECK(s.gz_dps == Catch::Approx(-5.0));
  const auto id = AxisMap::parse("");
  CHECK(id.apply(ClusterSample<double>{0.1, 0.9, 5.0}).ax_g == 0.1);
  using Catch::Matchers::ContainsSubstring;
  CHECK_THROWS_WITH(AxisMap::parse("x=ax,y=ax"), ContainsSubstring("same sensor axis"));
  CHECK_THROWS_WITH(AxisMap::parse("x=gz"), ContainsSubstring("ax or ay"));
  CHECK_THROWS_WITH(AxisMap::parse("w=ax"), ContainsSubstring("unknown axis"));
  CHECK_THROWS_WITH(AxisMap::parse("x-ax"), ContainsSubstring("no '='"));
}
