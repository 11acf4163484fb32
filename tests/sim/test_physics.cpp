// SPDX-License-Identifier: MIT
// Physics of the simulator: statics, integration, knee = shank − thigh, the pin-joint specific
// force derived independently here, finite differences of the chain, and anti-aliasing.
#include "sim.hpp"

#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>

namespace gs = gyrogonio::sim;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.80665;

double accel_tilt_deg(double ax, double ay) { return std::atan2(-ay, ax) * 180.0 / kPi; }

gs::SimConfig ideal_config(const std::string& scenario, std::uint64_t seed = 7) {
  gs::SimConfig c;
  c.scenario = scenario;
  c.seed = seed;
  return gs::ideal(c);
}

}  // namespace

TEST_CASE("a still segment reads 1 g and its accelerometer tilt is the true tilt", "[sim][physics]") {
  SECTION("any tilt, any mounting, either anchor") {
    for (double tilt_deg = -170.0; tilt_deg <= 170.0; tilt_deg += 17.0) {
      for (const auto anchor : {gs::Anchor::kAnkle, gs::Anchor::kHip}) {
        gs::Motion m;
        m.anchor = anchor;
        m.thigh_tilt.add_const(tilt_deg * kPi / 180.0);
        m.shank_tilt.add_const(0.3 * tilt_deg * kPi / 180.0);
        gs::Body b;
        b.thigh_offset_m = -0.07;
        const auto k = gs::evaluate(m, b, 1.234);
        for (const auto& s : {k.thigh, k.shank}) {
          CHECK(std::hypot(s.fx_g, s.fy_g) == Catch::Approx(1.0).margin(1e-12));
          CHECK(accel_tilt_deg(s.fx_g, s.fy_g) == Catch::Approx(s.tilt_rad * 180.0 / kPi).margin(1e-9));
        }
        CHECK(k.thigh.fx_g == Catch::Approx(std::cos(tilt_deg * kPi / 180.0)).margin(1e-12));
        CHECK(k.thigh.fy_g == Catch::Approx(-std::sin(tilt_deg * kPi / 180.0)).margin(1e-12));
      }
    }
  }
  SECTION("the rests of a simulated sit-stand-sit with sway off") {
    auto c = ideal_config("sit-stand-sit");
    c.sway_deg = 0.0;
    const auto tr = gs::simulate(c);
    int still = 0;
    for (std::size_t i = 1; i + 1 < tr.rows.size(); ++i) {
      const auto& r = tr.rows[i];
      const bool at_rest = r.thigh_gz_dps == 0.0 && r.shank_gz_dps == 0.0 && tr.rows[i - 1].thigh_gz_dps == 0.0 &&
                           tr.rows[i + 1].shank_gz_dps == 0.0;
      if (!at_rest) continue;
      ++still;
      CHECK(std::hypot(r.thigh_ax_g, r.thigh_ay_g) == Catch::Approx(1.0).margin(1e-9));
      CHECK(std::hypot(r.shank_ax_g, r.shank_ay_g) == Catch::Approx(1.0).margin(1e-9));
      CHECK(accel_tilt_deg(r.thigh_ax_g, r.thigh_ay_g) == Catch::Approx(r.true_thigh_tilt_deg).margin(1e-7));
      CHECK(accel_tilt_deg(r.shank_ax_g, r.shank_ay_g) == Catch::Approx(r.true_shank_tilt_deg).margin(1e-7));
    }
    CHECK(still > 500);
  }
}

TEST_CASE("integrating an error-free gyro gives the true tilt", "[sim][physics]") {
  const auto scenario = GENERATE(as<std::string>{}, "sit-stand-sit", "model-sit-stand", "pendulum", "walking", "sweep");
  CAPTURE(scenario);
  const auto tr = gs::simulate(ideal_config(scenario));
  double thigh = tr.rows.front().true_thigh_tilt_deg, shank = tr.rows.front().true_shank_tilt_deg;
  double worst = 0.0;
  for (std::size_t i = 1; i < tr.rows.size(); ++i) {
    const auto &a = tr.rows[i - 1], &b = tr.rows[i];
    const double dt = b.t_s - a.t_s;
    thigh += 0.5 * (a.thigh_gz_dps + b.thigh_gz_dps) * dt;  // trapezoid
    shank += 0.5 * (a.shank_gz_dps + b.shank_gz_dps) * dt;
    worst = std::max({worst, std::abs(thigh - b.true_thigh_tilt_deg), std::abs(shank - b.true_shank_tilt_deg)});
  }
  CHECK(worst < 0.05);
}

TEST_CASE("knee truth is shank minus thigh, its velocity the difference of the rates", "[sim][physics]") {
  const auto scenario = GENERATE(as<std::string>{}, "sit-stand-sit", "walking", "pendulum", "long");
  CAPTURE(scenario);
  auto c = ideal_config(scenario);
  if (scenario == "long") c.duration_s = 120.0;
  const auto tr = gs::simulate(c);
  const auto& R = tr.rows;
  for (std::size_t i = 2; i + 2 < R.size(); ++i) {
    const auto& r = R[i];
    REQUIRE(r.true_knee_deg == Catch::Approx(r.true_shank_tilt_deg - r.true_thigh_tilt_deg).margin(1e-9));
    REQUIRE(r.true_knee_vel_dps == Catch::Approx(r.shank_gz_dps - r.thigh_gz_dps).margin(1e-9));
    // The velocity column is the derivative of the angle column (fourth-order central difference).
    const double h = R[i + 1].t_s - R[i].t_s;
    const double fd = (8.0 * (R[i + 1].true_knee_deg - R[i - 1].true_knee_deg) -
                       (R[i + 2].true_knee_deg - R[i - 2].true_knee_deg)) / (12.0 * h);
    REQUIRE(fd == Catch::Approx(r.true_knee_vel_dps).margin(0.01 + 1e-4 * std::abs(r.true_knee_vel_dps)));
  }
}

TEST_CASE("pin joint: accelerometer tilt error in a fast sweep matches the analytic value", "[sim][physics]") {
  // A point at distance r from a fixed pin on a segment at tilt θ (θ', θ''): in the segment's
  // own axes the centripetal acceleration r θ'² points at the pin (−x) and the tangential r θ''
  // along the direction of rotation (+y, since z = x × y is the rotation axis). So the specific
  // force, in g, is ax = cos θ − r θ'²/g, ay = −sin θ + r θ''/g.
  auto c = ideal_config("sweep", GENERATE(101u, 102u, 103u));
  c.sweep_s = 1.2;  // faster than the paper's, so the error is large
  const double r = GENERATE(0.15, 0.35);
  c.body.thigh_cluster_m = r;
  c.body.thigh_offset_m = 0.0;
  const auto m = gs::make_motion(c);
  const auto tr = gs::simulate(c);
  double worst_err = 0.0, worst_dev = 0.0;
  for (const auto& row : tr.rows) {
    const auto th = m.thigh_tilt.eval(row.t_s);
    const double ax = std::cos(th.p) - r * th.v * th.v / kG;
    const double ay = -std::sin(th.p) + r * th.a / kG;
    const double expected = accel_tilt_deg(ax, ay) - th.p * 180.0 / kPi;
    const double got = accel_tilt_deg(row.thigh_ax_g, row.thigh_ay_g) - row.true_thigh_tilt_deg;
    worst_dev = std::max(worst_dev, std::abs(got - expected));
    worst_err = std::max(worst_err, std::abs(expected));
    REQUIRE(row.thigh_ax_g == Catch::Approx(ax).margin(1e-12));
    REQUIRE(row.thigh_ay_g == Catch::Approx(ay).margin(1e-12));
  }
  CHECK(worst_dev < 1e-8);
  CHECK(worst_err > 1.0);  // the accelerometer is *not* a tilt meter during the sweep
  // The fixed lower segment reads exactly its tilt throughout.
  for (const auto& row : tr.rows)
    REQUIRE(accel_tilt_deg(row.shank_ax_g, row.shank_ay_g) == Catch::Approx(row.true_shank_tilt_deg).margin(1e-9));
}

TEST_CASE("specific force equals the second difference of the cluster position minus gravity", "[sim][physics]") {
  // Independent of the analytic chain formulas: differentiate the cluster's world position
  // numerically and project onto the cluster axes of the conventions (x proximal, z = x × y).
  const auto scenario = GENERATE(as<std::string>{}, "model-sit-stand", "sit-stand-sit", "walking", "pendulum");
  CAPTURE(scenario);
  auto c = ideal_config(scenario);
  c.body.thigh_offset_m = 0.06;
  c.body.shank_offset_m = -0.04;
  const auto m = gs::make_motion(c);
  const double h = 1e-3;
  double worst = 0.0, peak_dyn = 0.0;
  for (double t = 0.5; t < m.duration_s - 0.5; t += 0.0371) {
    const auto k0 = gs::evaluate(m, c.body, t - h), k1 = gs::evaluate(m, c.body, t), k2 = gs::evaluate(m, c.body, t + h);
    const auto check = [&](const gs::SegmentKinematics& a, const gs::SegmentKinematics& b, const gs::SegmentKinematics& d) {
      const double accx = (a.cluster_pos_m.x - 2 * b.cluster_pos_m.x + d.cluster_pos_m.x) / (h * h);
      const double accy = (a.cluster_pos_m.y - 2 * b.cluster_pos_m.y + d.cluster_pos_m.y) / (h * h);
      const double fx = accx / kG, fy = accy / kG + 1.0;  // specific force: a − g, g pointing down
      const double th = b.tilt_rad;
      const double ex = -std::sin(th) * fx + std::cos(th) * fy;   // x: at θ = 0 straight up
      const double ey = -std::cos(th) * fx - std::sin(th) * fy;   // y: x turned +90° about z
      worst = std::max({worst, std::abs(ex - b.fx_g), std::abs(ey - b.fy_g)});
      peak_dyn = std::max(peak_dyn, std::hypot(b.fx_g - std::cos(th), b.fy_g + std::sin(th)));
    };
    check(k0.thigh, k1.thigh, k2.thigh);
    check(k0.shank, k1.shank, k2.shank);
  }
  CHECK(worst < 2e-5);
  CHECK(peak_dyn > 0.02);  // the motion does accelerate the clusters measurably
}

TEST_CASE("the artefact path is low-passed before sampling: a tone above Nyquist does not alias", "[sim][physics]") {
  // A vibration tone at 70 Hz sampled at 100 Hz would fold to 30 Hz at full amplitude.
  const auto artefact_rms = [](double tone_hz, double aa_hz) {
    auto base = ideal_config("quiet-standing");
    base.fes = "on";
    base.duration_s = 10.0;
    auto c = base;
    c.fes_hz = tone_hz;
    c.fes_vib_gyro_dps = 10.0;
    c.aa_cutoff_hz = aa_hz;
    const auto clean = gs::simulate(base), vib = gs::simulate(c);
    double s = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 200; i + 200 < vib.rows.size(); ++i, ++n) {
      const double d = vib.rows[i].thigh_gz_dps - clean.rows[i].thigh_gz_dps;
      s += d * d;
    }
    return std::sqrt(s / static_cast<double>(n));
  };
  const double above_on = artefact_rms(70.0, 40.0), above_off = artefact_rms(70.0, 0.0);
  const double below_on = artefact_rms(15.0, 40.0), below_off = artefact_rms(15.0, 0.0);
  INFO("70 Hz: " << above_on << " vs " << above_off << " unfiltered; 15 Hz: " << below_on << " vs " << below_off);
  CHECK(above_off > 3.0);                 // without the filter the tone folds into the band
  CHECK(above_on < 0.2 * above_off);      // 4th-order at 40 Hz: |H(70 Hz)| ≈ 0.1
  CHECK(below_on > 0.9 * below_off);      // in-band artefacts are kept
  CHECK(below_on < 1.02 * below_off);
}

TEST_CASE("the anti-alias filter is a 4th-order Butterworth (gains from scipy)", "[sim][physics]") {
  // Golden values: scipy.signal.sosfreqz(scipy.signal.butter(4, 40, fs=1000, output='sos'),
  //                                      worN=[0, 25, 40, 70, 140], fs=1000)
  const std::array<std::pair<double, double>, 5> golden{
      {{0.0, 1.0}, {25.0, 0.98884439}, {40.0, 0.70710678}, {70.0, 0.10149693}, {140.0, 0.0051944}}};
  for (const auto& [hz, gain] : golden) {
    CAPTURE(hz);
    gs::AntiAlias f(40.0, 1000.0);
    double c = 0, s = 0, dc = 0;
    const int n = 4000;
    for (int i = 0; i < n; ++i) {
      const double t = i / 1000.0;
      const double x = hz == 0.0 ? 1.0 : std::sin(2 * kPi * hz * t);
      const double y = f.update(x);
      if (i < n / 2) continue;  // let the transient die
      c += y * std::cos(2 * kPi * hz * t);
      s += y * std::sin(2 * kPi * hz * t);
      dc += y;
    }
    const double got = hz == 0.0 ? dc / (n / 2) : 2.0 * std::hypot(c, s) / (n / 2);
    CHECK(got == Catch::Approx(gain).epsilon(2e-3));
  }
}
