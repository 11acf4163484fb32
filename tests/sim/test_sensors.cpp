// SPDX-License-Identifier: MIT
// Every error switch changes what it says and nothing else, by about the amount it says.
#include "sim.hpp"

#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <vector>

namespace gs = gyrogonio::sim;

namespace {

constexpr double kPi = std::numbers::pi;

enum Col { kT, kTax, kTay, kTgz, kSax, kSay, kSgz, kRef, kFes, kKnee, kKneeVel, kThighTilt, kShankTilt, kNCols };
const char* const kColName[kNCols] = {"t_s", "thigh_ax_g", "thigh_ay_g", "thigh_gz_dps", "shank_ax_g",
                                      "shank_ay_g", "shank_gz_dps", "ref_knee_deg", "fes", "true_knee_deg",
                                      "true_knee_vel_dps", "true_thigh_tilt_deg", "true_shank_tilt_deg"};

double col(const gs::Row& r, int c) {
  switch (c) {
    case kT: return r.t_s;
    case kTax: return r.thigh_ax_g;
    case kTay: return r.thigh_ay_g;
    case kTgz: return r.thigh_gz_dps;
    case kSax: return r.shank_ax_g;
    case kSay: return r.shank_ay_g;
    case kSgz: return r.shank_gz_dps;
    case kRef: return r.ref_knee_deg;
    case kFes: return r.fes;
    case kKnee: return r.true_knee_deg;
    case kKneeVel: return r.true_knee_vel_dps;
    case kThighTilt: return r.true_thigh_tilt_deg;
    default: return r.true_shank_tilt_deg;
  }
}

std::set<std::string> changed_columns(const gs::Trial& a, const gs::Trial& b) {
  std::set<std::string> out;
  REQUIRE(a.rows.size() == b.rows.size());
  for (int c = 0; c < kNCols; ++c)
    for (std::size_t i = 0; i < a.rows.size(); ++i)
      if (col(a.rows[i], c) != col(b.rows[i], c)) {
        out.insert(kColName[c]);
        break;
      }
  if (a.thigh_previous_day_null_dps != b.thigh_previous_day_null_dps ||
      a.shank_previous_day_null_dps != b.shank_previous_day_null_dps)
    out.insert("nulls.csv");
  return out;
}

/// A base trial with every error off, stimulated while standing, with fast moves (gyro > 100 °/s).
gs::SimConfig base_config() {
  gs::SimConfig c;
  c.scenario = "sit-stand-sit";
  c.seed = 4242;
  c.reps = 1;
  c.rise_s = 1.0;
  c.fes = "stand";
  return gs::ideal(c);
}

const std::set<std::string> kGyro{"thigh_gz_dps", "shank_gz_dps"};
const std::set<std::string> kAccel{"thigh_ax_g", "thigh_ay_g", "shank_ax_g", "shank_ay_g"};

struct Case {
  std::vector<std::pair<std::string, std::string>> set;  ///< applied on top of the base
  std::vector<std::pair<std::string, std::string>> both;  ///< applied to base and variant
  std::set<std::string> expect;
  bool subset{false};  ///< clipping: only where the signal exceeds the range (some of `expect`)
};

}  // namespace

TEST_CASE("each error switch changes only the columns it is about", "[sim][sensors]") {
  const std::map<std::string, Case> cases{
      {"gyro null", {{{"--gyro-null-dps", "2"}}, {}, {"thigh_gz_dps", "shank_gz_dps", "nulls.csv"}}},  // the previous-day null is today's plus the difference
      {"gyro between days", {{{"--gyro-between-days-dps", "3"}}, {}, {"nulls.csv"}}},
      {"gyro random walk", {{{"--gyro-rw-dps-per-sqrt-s", "0.01"}}, {}, kGyro}},
      {"gyro thermal ramp", {{{"--gyro-thermal-dps", "0.5"}}, {}, kGyro}},
      {"gyro noise", {{{"--gyro-noise-dps", "0.5"}}, {}, kGyro}},
      {"gyro scale", {{{"--gyro-scale-error", "0.03"}}, {}, kGyro}},
      {"gyro range", {{{"--gyro-range-dps", "100"}}, {}, kGyro, true}},
      {"gyro adc", {{{"--gyro-adc-bits", "12"}}, {{"--gyro-range-dps", "1000"}}, kGyro}},
      {"accel noise", {{{"--accel-noise-g", "0.003"}}, {}, kAccel}},
      {"accel offset", {{{"--accel-offset-g", "0.005"}}, {}, kAccel}},
      {"accel scale", {{{"--accel-scale-error", "0.005"}}, {}, kAccel}},
      {"accel misalignment", {{{"--accel-misalign-deg", "1"}}, {}, kAccel}},
      {"accel range", {{{"--accel-range-g", "0.95"}}, {}, kAccel, true}},
      {"accel adc", {{{"--accel-adc-bits", "12"}}, {{"--accel-range-g", "20"}}, kAccel}},
      {"fes vibration accel", {{{"--fes-vib-accel-g", "0.05"}}, {}, kAccel}},
      {"fes vibration gyro", {{{"--fes-vib-gyro-dps", "15"}}, {}, kGyro}},
      {"fes pickup accel", {{{"--fes-pickup-accel-g", "0.3"}}, {}, kAccel}},
      {"fes pickup gyro", {{{"--fes-pickup-gyro-dps", "30"}}, {}, kGyro}},
      {"soft-tissue impacts", {{{"--impact-g", "0.3"}}, {}, kAccel}},
      {"anti-alias filter", {{{"--aa-cutoff-hz", "40"}}, {{"--fes-vib-gyro-dps", "15"}}, kGyro}},
      {"gonio noise", {{{"--gonio-noise-deg", "0.3"}}, {}, {"ref_knee_deg"}}},
      {"gonio nonlinearity", {{{"--gonio-nonlinearity-deg", "2"}}, {}, {"ref_knee_deg"}}},
      {"gonio crosstalk", {{{"--gonio-crosstalk-deg", "3"}}, {}, {"ref_knee_deg"}}},
      {"gonio slip", {{{"--gonio-slip-deg", "5"}}, {}, {"ref_knee_deg"}}},
  };
  // Every error parameter of the table is covered (jitter and drops change the rows themselves
  // and are tested below).
  std::set<std::string> covered{"--jitter-s", "--drop-prob"};
  for (const auto& [name, cs] : cases)
    for (const auto& [flag, value] : cs.set) covered.insert(flag);
  for (const auto& p : gs::param_table())
    if (p.is_error) CHECK(covered.count(p.flag) == 1);

  for (const auto& [name, cs] : cases) {
    CAPTURE(name);
    auto base = base_config();
    for (const auto& [f, v] : cs.both) gs::set_param(base, f, v);
    auto variant = base;
    for (const auto& [f, v] : cs.set) gs::set_param(variant, f, v);
    const auto a = gs::simulate(base), b = gs::simulate(variant);
    const auto changed = changed_columns(a, b);
    if (cs.subset) {
      CHECK(!changed.empty());
      for (const auto& c : changed) CHECK(cs.expect.count(c) == 1);
    } else {
      CHECK(changed == cs.expect);
    }
  }
}

TEST_CASE("error magnitudes are what the parameters say", "[sim][sensors]") {
  const auto base = base_config();
  const auto a = gs::simulate(base);
  const auto with = [&](const char* flag, const char* value) {
    auto c = base;
    gs::set_param(c, flag, value);
    return gs::simulate(c);
  };
  const auto diffs = [&](const gs::Trial& b, int column) {
    std::vector<double> d;
    for (std::size_t i = 0; i < a.rows.size(); ++i) d.push_back(col(b.rows[i], column) - col(a.rows[i], column));
    return d;
  };
  const auto rms = [](const std::vector<double>& d) {
    double s = 0;
    for (double x : d) s += x * x;
    return std::sqrt(s / static_cast<double>(d.size()));
  };
  SECTION("white noise RMS") {
    CHECK(rms(diffs(with("--gyro-noise-dps", "0.5"), kTgz)) == Catch::Approx(0.5).epsilon(0.05));
    CHECK(rms(diffs(with("--accel-noise-g", "0.003"), kSay)) == Catch::Approx(0.003).epsilon(0.05));
    CHECK(rms(diffs(with("--gonio-noise-deg", "0.3"), kRef)) == Catch::Approx(0.3).epsilon(0.05));
  }
  SECTION("gyro null: constant, within its range") {
    const auto d = diffs(with("--gyro-null-dps", "2"), kSgz);
    CHECK(std::abs(d.front()) <= 2.0);
    CHECK(std::abs(d.front()) > 0.0);
    for (double x : d) REQUIRE(x == Catch::Approx(d.front()).margin(1e-9));
  }
  SECTION("previous-day null differs from today's by the between-days magnitude") {
    const auto b = with("--gyro-between-days-dps", "3");
    for (const double delta : {b.thigh_previous_day_null_dps - b.thigh_null_at_start_dps,
                               b.shank_previous_day_null_dps - b.shank_null_at_start_dps}) {
      CHECK(std::abs(delta) >= 0.75 * 3.0);
      CHECK(std::abs(delta) <= 1.25 * 3.0);
    }
  }
  SECTION("thermal ramp: monotonic from zero towards at most its final value") {
    const auto d = diffs(with("--gyro-thermal-dps", "0.5"), kTgz);
    CHECK(d.front() == 0.0);
    for (std::size_t i = 1; i < d.size(); ++i) REQUIRE(std::abs(d[i]) >= std::abs(d[i - 1]));
    CHECK(std::abs(d.back()) <= 0.5);
    CHECK(std::abs(d.back()) > 0.0);
  }
  SECTION("gyro scale error: proportional to the rate") {
    const auto b = with("--gyro-scale-error", "0.03");
    double k = 0;
    for (std::size_t i = 0; i < a.rows.size(); ++i) {
      if (std::abs(a.rows[i].thigh_gz_dps) < 20.0) continue;
      const double ratio = b.rows[i].thigh_gz_dps / a.rows[i].thigh_gz_dps - 1.0;
      if (k == 0) k = ratio;
      REQUIRE(ratio == Catch::Approx(k).margin(1e-9));
    }
    CHECK(std::abs(k) <= 0.03);
    CHECK(k != 0.0);
  }
  SECTION("gyro range clips at the full scale and nowhere else") {
    const auto b = with("--gyro-range-dps", "100");
    int clipped = 0;
    for (std::size_t i = 0; i < a.rows.size(); ++i) {
      const double x = a.rows[i].thigh_gz_dps, y = b.rows[i].thigh_gz_dps;
      if (std::abs(x) > 100.0) {
        ++clipped;
        REQUIRE(std::abs(y) == 100.0);
      } else {
        REQUIRE(y == x);
      }
    }
    CHECK(clipped > 0);
  }
  SECTION("misalignment turns the accelerometer tilt by a constant within its range") {
    const auto b = with("--accel-misalign-deg", "1");
    double first = 0;
    for (std::size_t i = 0; i < a.rows.size(); ++i) {
      const double ta = std::atan2(-a.rows[i].thigh_ay_g, a.rows[i].thigh_ax_g);
      const double tb = std::atan2(-b.rows[i].thigh_ay_g, b.rows[i].thigh_ax_g);
      const double d = std::remainder(tb - ta, 2 * kPi) * 180.0 / kPi;
      if (i == 0) first = d;
      REQUIRE(d == Catch::Approx(first).margin(1e-9));
      REQUIRE(std::hypot(b.rows[i].thigh_ax_g, b.rows[i].thigh_ay_g) ==
              Catch::Approx(std::hypot(a.rows[i].thigh_ax_g, a.rows[i].thigh_ay_g)).margin(1e-12));
    }
    CHECK(std::abs(first) <= 1.0);
    CHECK(first != 0.0);
  }
  SECTION("12-bit quantisation: values on the LSB grid, error at most half an LSB") {
    auto c = base;
    c.accel_range_g = 2.0;
    c.accel_adc_bits = 12;
    const auto b = gs::simulate(c);
    const double lsb = 4.0 / 4096.0;
    for (std::size_t i = 0; i < a.rows.size(); ++i) {
      REQUIRE(std::abs(b.rows[i].thigh_ax_g - a.rows[i].thigh_ax_g) <= 0.5 * lsb + 1e-15);
      REQUIRE(std::remainder(b.rows[i].thigh_ax_g, lsb) == 0.0);
    }
  }
  SECTION("goniometer non-linearity and cross-talk are bounded by their peaks") {
    const auto nl = diffs(with("--gonio-nonlinearity-deg", "2"), kRef);
    const auto ct = diffs(with("--gonio-crosstalk-deg", "3"), kRef);
    double nl_max = 0, ct_max = 0;
    for (std::size_t i = 0; i < nl.size(); ++i) {
      nl_max = std::max(nl_max, std::abs(nl[i]));
      ct_max = std::max(ct_max, std::abs(ct[i]));
    }
    CHECK(nl_max <= 2.0 + 1e-9);
    CHECK(nl_max > 1.0);
    CHECK(ct_max <= 3.0 * 110.0 / 90.0);
    CHECK(ct_max > 0.5);
  }
  SECTION("goniometer slip is a lasting offset of the given size") {
    const auto d = diffs(with("--gonio-slip-deg", "5"), kRef);
    CHECK(d.front() == 0.0);
    CHECK(std::abs(d.back()) == Catch::Approx(5.0).margin(1e-9));
  }
  SECTION("FES artefacts appear only while stimulated") {
    const auto b = with("--fes-vib-gyro-dps", "15");
    double on = 0, off = 0;
    int n_on = 0, n_off = 0;
    for (std::size_t i = 0; i < a.rows.size(); ++i) {
      const double d = b.rows[i].thigh_gz_dps - a.rows[i].thigh_gz_dps;
      if (a.rows[i].fes) {
        on += d * d;
        ++n_on;
      } else {
        off += d * d;
        ++n_off;
      }
    }
    REQUIRE(n_on > 100);
    REQUIRE(n_off > 100);
    CHECK(std::sqrt(on / n_on) > 3.0);
    CHECK(std::sqrt(off / n_off) < 0.1 * std::sqrt(on / n_on));  // only the anti-alias filter's tail
  }
}

TEST_CASE("timestamp jitter moves the sample instants, and the truth with them", "[sim][sensors]") {
  auto c = base_config();
  const auto a = gs::simulate(c);
  c.jitter_s = 0.001;
  const auto b = gs::simulate(c);
  const auto m = gs::make_motion(c);
  REQUIRE(a.rows.size() == b.rows.size());
  double rms = 0;
  for (std::size_t i = 0; i < b.rows.size(); ++i) {
    const double d = b.rows[i].t_s - a.rows[i].t_s;
    rms += d * d;
    if (i > 0) REQUIRE(b.rows[i].t_s > b.rows[i - 1].t_s);
    REQUIRE(std::abs(d) <= 0.45 / c.rate_hz);
    const auto k = gs::evaluate(m, c.body, b.rows[i].t_s);
    REQUIRE(b.rows[i].true_thigh_tilt_deg == Catch::Approx(k.thigh.tilt_rad * 180.0 / kPi).margin(1e-12));
    REQUIRE(b.rows[i].thigh_ax_g == Catch::Approx(k.thigh.fx_g).margin(1e-12));
  }
  CHECK(std::sqrt(rms / static_cast<double>(b.rows.size())) == Catch::Approx(0.001).epsilon(0.1));
}

TEST_CASE("dropped samples are removed and nothing else changes", "[sim][sensors]") {
  auto c = base_config();
  c.gyro_noise_dps = 0.5;
  c.accel_noise_g = 0.003;
  c.gyro_rw_dps_per_sqrt_s = 0.01;
  const auto a = gs::simulate(c);
  c.drop_prob = 0.05;
  const auto b = gs::simulate(c);
  CHECK(b.rows.size() < a.rows.size());
  CHECK(static_cast<double>(a.rows.size() - b.rows.size()) ==
        Catch::Approx(0.05 * static_cast<double>(a.rows.size())).epsilon(0.3));
  std::size_t j = 0;
  for (const auto& r : b.rows) {
    while (j < a.rows.size() && a.rows[j].t_s != r.t_s) ++j;
    REQUIRE(j < a.rows.size());
    for (int k = 0; k < kNCols; ++k) REQUIRE(col(r, k) == col(a.rows[j], k));
  }
}
