// SPDX-License-Identifier: MIT
// The robust rest test's O(1) screen (detail::RestWindow::certainly_moving, issue 18): whenever it
// says "moving", the two-pass statistics fail the rest test too, on seeded hostile streams and with
// thresholds placed within a few ulps of the two-pass SDs; it fires on most checks of a moving window
// (it is not a no-op); it trusts no sums after set_state.
#include "gyrogonio/detail/robust_rest.hpp"

#include <catch2/catch_test_macros.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <string_view>
#include <vector>

namespace gd = gyrogonio::detail;

namespace {

struct Stream {
  const char* name;
  double g0, g_sd, a0, a_sd;  ///< gyro level and noise (deg/s), accelerometer level and noise (g)
  double drift;               ///< per-sample ramp of both
};

// Quiet, moving, large offsets with tiny noise (cancellation-prone about a far anchor), ramps.
const std::vector<Stream> kStreams{
    {"rest, measured noise", 0.3, 0.063, 0.98, 0.0034, 0.0},
    {"moving", 0.0, 50.0, 0.9, 0.2, 0.0},
    {"offset 1e3 deg/s, noise 1e-9", 1e3, 1e-9, 1.0, 1e-12, 0.0},
    {"offset 1e6, noise 1e-3", 1e6, 1e-3, 2.0, 1e-9, 0.0},
    {"ramp", 0.0, 0.01, 0.5, 0.001, 1e-3},
    {"spikes", 0.0, 0.001, 1.0, 0.0001, 0.0},
};

std::vector<double> thresholds_near(double sd) {
  std::vector<double> v{sd * (1.0 - 1e-6), sd * (1.0 - 1e-12), sd, sd * (1.0 + 1e-12), sd * (1.0 + 1e-6), 0.0, 1e300};
  double up = sd, down = sd;
  for (int i = 0; i < 4; ++i) {
    up = std::nextafter(up, 1e308);
    down = std::nextafter(down, 0.0);
    v.push_back(up);
    v.push_back(down);
  }
  return v;
}

}  // namespace

TEST_CASE("rest screen: 'moving' only where the two passes fail the rest test", "[robust][rest_screen]") {
  constexpr std::size_t n = 100;
  long screened = 0, checks = 0;
  for (const Stream& s : kStreams) {
    CAPTURE(s.name);
    std::mt19937_64 rng(0x5EED0000u + static_cast<std::uint64_t>(s.g0));
    std::normal_distribution<double> z(0.0, 1.0);
    gd::RestWindow w(n);
    for (int i = 0; i < 3000; ++i) {
      double gz = s.g0 + s.g_sd * z(rng) + s.drift * i, ax = s.a0 + s.a_sd * z(rng) + s.drift * i, ay = s.a_sd * z(rng);
      if (std::string_view(s.name) == "spikes" && i % 97 == 0) {
        gz += 1e4;
        ax += 3.0;
      }
      w.push(0.01 * i, gz, ax, ay, 0.0);
      if (!w.full() || i % 10 != 0) continue;
      gd::RestWindow exact_w = w;  // a copy: stats() re-sums the copy's screen, not w's
      const gd::RestStats exact = exact_w.stats();
      for (const double tg : thresholds_near(exact.gyro_sd_dps)) {
        for (const double ta : thresholds_near(exact.accel_sd_g)) {
          const bool rest_by_two_passes = exact.gyro_sd_dps < tg && exact.accel_sd_g < ta;
          if (w.certainly_moving(tg, ta)) {
            CAPTURE(i, tg, ta, exact.gyro_sd_dps, exact.accel_sd_g);
            CHECK_FALSE(rest_by_two_passes);
            ++screened;
          }
          ++checks;
        }
      }
      // As in check_rest(): the two passes run when the screen cannot tell (at the default thresholds).
      if (!w.certainly_moving(0.5, 0.01)) (void)w.stats();
    }
  }
  INFO(screened << " of " << checks << " screened");
  CHECK(screened > 0);
}

TEST_CASE("rest screen: decides most checks of a moving window, none of a still one", "[robust][rest_screen]") {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> z(0.0, 1.0);
  for (const bool moving : {true, false}) {
    gd::RestWindow w(100);
    int screened = 0, checks = 0;
    for (int i = 0; i < 20000; ++i) {
      const double gz = moving ? 60.0 * std::sin(0.05 * i) + z(rng) : 0.06 * z(rng);
      const double ax = moving ? 1.0 + 0.3 * std::sin(0.05 * i) : 1.0 + 0.0034 * z(rng);
      w.push(0.01 * i, gz, ax, 0.0034 * z(rng), 0.0);
      if (!w.full() || i % 10 != 0) continue;
      ++checks;
      if (w.certainly_moving(0.5, 0.02)) ++screened;
      else (void)w.stats();
    }
    CAPTURE(moving, screened, checks);
    if (moving) CHECK(screened >= 0.9 * checks);  // one check in 20 re-sums (kMaxUpdates), the rest are screened
    else CHECK(screened == 0);
  }
}

TEST_CASE("rest screen: no screen from the sums of a state until stats() re-sums them", "[robust][rest_screen]") {
  gd::RestWindow a(50), b(50);
  for (int i = 0; i < 150; ++i) a.push(0.01 * i, 100.0 * std::sin(0.1 * i), 1.0, 0.0, 0.0);  // < kMaxUpdates
  REQUIRE(a.certainly_moving(0.5, 0.02));
  b.set_state(a.get_state());
  CHECK_FALSE(b.certainly_moving(0.5, 0.02));  // cannot tell: the two passes run
  (void)b.stats();
  CHECK(b.certainly_moving(0.5, 0.02));
}
