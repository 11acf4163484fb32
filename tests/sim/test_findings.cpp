// SPDX-License-Identifier: MIT
// The paper's qualitative findings on the shipped simulated trials (Williamson & Andrews 2001,
// §4): gyro methods with reset beat the accelerometer tilt meter on angle, the gyro beats the
// differentiated accelerometers on velocity by a wide margin, and a previous-day null without
// resets (method A) drifts by tens of degrees. The shipped trials (`--set shipped`, a subset of the
// evaluation set) carry the sensor errors measured on a real IMU; the drift findings are a property
// of the paper's 2001 gyros, so they are asserted on the same seeds and legs with the paper's
// hand-set sensor errors (`--sensor-model paper`), where they appear, and the measured set is shown
// not to drift that far.
#include "gyrogonio/gyrogonio.hpp"
#include "sim.hpp"

#include <catch2/catch_test_macros.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace gs = gyrogonio::sim;
namespace gg = gyrogonio;

namespace {

struct Errors {
  std::map<gg::Method, double> knee_rms_deg;      ///< vs true knee angle
  std::map<gg::Method, double> knee_gonio_rms_deg;  ///< vs the processed goniometer, as in the paper
  std::map<gg::Method, double> moving_tilt_rms_deg;  ///< tilt of the moving (thigh) segment vs truth
  std::map<gg::Method, double> manoeuvre_rms_deg;    ///< knee vs truth over the manoeuvres only (±0.5 s)
  double gyro_vel_rms_dps{0}, acc_vel_rms_dps{0};    ///< knee velocity vs truth
  double a_max_knee_err_deg{0}, a_max_tilt_err_deg{0};
};

double rms(const std::vector<double>& a, const std::vector<double>& b, std::size_t from,
           const std::vector<char>* mask = nullptr) {
  double s = 0;
  std::size_t n = 0;
  for (std::size_t i = from; i < a.size(); ++i) {
    if (mask && !(*mask)[i]) continue;
    s += (a[i] - b[i]) * (a[i] - b[i]);
    ++n;
  }
  return std::sqrt(s / static_cast<double>(n));
}

Errors run_methods(const gs::SimConfig& c) {
  const gs::Trial tr = gs::simulate(c);
  const std::size_t n = tr.rows.size();
  std::vector<double> t(n), knee(n), vel(n), thigh(n), ref(n);
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = tr.rows[i].t_s;
    knee[i] = tr.rows[i].true_knee_deg;
    vel[i] = tr.rows[i].true_knee_vel_dps;
    thigh[i] = tr.rows[i].true_thigh_tilt_deg;
    ref[i] = tr.rows[i].ref_knee_deg;
  }
  const gg::Reference gonio = gg::process_reference(t, ref);
  // The paper's sit-stand errors are over "the standing routine": the manoeuvres themselves.
  std::vector<char> manoeuvre(n, 0);
  for (const auto& iv : gs::make_motion(c).moving)
    for (std::size_t i = 0; i < n; ++i)
      if (t[i] >= iv.t0_s - 0.5 && t[i] <= iv.t1_s + 0.5) manoeuvre[i] = 1;
  gg::KneeParams p;
  for (auto* s : {&p.thigh, &p.shank}) {
    s->gyro_range_dps = c.gyro_range_dps > 0 ? c.gyro_range_dps : s->gyro_range_dps;
    s->accel_range_g = c.accel_range_g > 0 ? c.accel_range_g : s->accel_range_g;
  }
  p.thigh.previous_null_dps = tr.thigh_previous_day_null_dps;
  p.shank.previous_null_dps = tr.shank_previous_day_null_dps;
  // Skip the initialisation window: the paper's errors are over the estimated part of the trial.
  const auto from = static_cast<std::size_t>(std::ceil(p.thigh.init_window_s * c.rate_hz)) + 1;
  Errors e;
  for (const gg::Method m : gg::kAllMethods) {
    gg::AnyKneeEstimator<double> est(m, p, c.rate_hz);
    std::vector<double> k(n), v(n), th(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto& r = tr.rows[i];
      const auto o = est.update(r.t_s, {r.thigh_ax_g, r.thigh_ay_g, r.thigh_gz_dps}, {r.shank_ax_g, r.shank_ay_g, r.shank_gz_dps});
      k[i] = o.knee_deg;
      v[i] = o.knee_vel_dps;
      th[i] = o.thigh.tilt_deg;
    }
    e.knee_rms_deg[m] = rms(k, knee, from);
    e.knee_gonio_rms_deg[m] = rms(k, gonio.angle_deg, from);
    e.moving_tilt_rms_deg[m] = rms(th, thigh, from);
    e.manoeuvre_rms_deg[m] = rms(k, knee, from, &manoeuvre);
    if (m == gg::Method::E) e.gyro_vel_rms_dps = rms(v, vel, from);
    if (m == gg::Method::Acc) e.acc_vel_rms_dps = rms(gg::difference_velocity(t, k), vel, from);
    if (m == gg::Method::A) {
      for (std::size_t i = from; i < n; ++i) {
        e.a_max_knee_err_deg = std::max(e.a_max_knee_err_deg, std::abs(k[i] - knee[i]));
        e.a_max_tilt_err_deg = std::max(e.a_max_tilt_err_deg, std::abs(th[i] - thigh[i]));
      }
    }
  }
  return e;
}

struct Group {
  std::string name;
  std::vector<Errors> trials;
  double mean(double Errors::*f) const {
    double s = 0;
    for (const auto& e : trials) s += e.*f;
    return s / static_cast<double>(trials.size());
  }
  double mean(std::map<gg::Method, double> Errors::*f, gg::Method m) const {
    double s = 0;
    for (const auto& e : trials) s += (e.*f).at(m);
    return s / static_cast<double>(trials.size());
  }
  double min(double Errors::*f) const {
    double s = 1e300;
    for (const auto& e : trials) s = std::min(s, e.*f);
    return s;
  }
};
void print_table(const std::map<std::string, Group>& groups, std::string_view heading) {
  const auto row = [&](const char* title, std::map<gg::Method, double> Errors::*f) {
    fmt::print("\n{}\n{:<26}", title, "group (trials)");
    for (const auto m : gg::kAllMethods) fmt::print(" {:>6}", gg::method_name(m));
    fmt::print("\n");
    for (const auto& [name, g] : groups) {
      fmt::print("{:<26}", fmt::format("{} ({})", name, g.trials.size()));
      for (const auto m : gg::kAllMethods) fmt::print(" {:>6.2f}", g.mean(f, m));
      fmt::print("\n");
    }
  };
  fmt::print("\n== {}: methods A-F and accelerometer-only (mean over trials) ==", heading);
  row("Knee angle RMS error vs truth, whole trial after initialisation (deg)", &Errors::knee_rms_deg);
  row("Knee angle RMS error vs truth, manoeuvres only (+/-0.5 s) (deg)", &Errors::manoeuvre_rms_deg);
  row("Knee angle RMS difference vs goniometer (2.5 Hz zero-phase), whole trial (deg)", &Errors::knee_gonio_rms_deg);
  row("Moving (thigh) segment tilt RMS error vs truth (deg)", &Errors::moving_tilt_rms_deg);
  fmt::print("\n{:<26} {:>12} {:>12} {:>14} {:>14}\n", "group (trials)", "vel gyro E", "vel acc d/dt",
             "A max knee err", "A max tilt err");
  for (const auto& [name, g] : groups)
    fmt::print("{:<26} {:>12.2f} {:>12.2f} {:>14.1f} {:>14.1f}\n", fmt::format("{} ({})", name, g.trials.size()),
               g.mean(&Errors::gyro_vel_rms_dps), g.mean(&Errors::acc_vel_rms_dps),
               g.mean(&Errors::a_max_knee_err_deg), g.mean(&Errors::a_max_tilt_err_deg));
  fmt::print("(velocities: knee, RMS vs truth, deg/s; A: maximum absolute error, deg)\n\n");
}

std::map<std::string, Group> group_results(std::string_view sensor_model) {
  std::map<std::string, Group> g;
  for (const auto& entry : gs::scenario_set("shipped")) {
    const std::string name = entry.file.substr(0, entry.file.rfind('_'));
    if (name != "model_sweep" && name != "model_sit_stand" && name != "able_sit_stand_sit" &&
        name != "fes_sit_stand_sit")
      continue;
    g[name].name = name;
    g[name].trials.push_back(run_methods(sensor_model.empty() ? entry.config : gs::with_sensor_model(entry.config, sensor_model)));
  }
  print_table(g, sensor_model.empty() ? "gyrogonio simulate --set shipped (measured sensors)"
                                      : "the shipped seeds and legs with --sensor-model paper (hand-set 2001 sensors)");
  return g;
}

/// The shipped trials as they are: the sensor errors measured on a real IMU.
const std::map<std::string, Group>& shipped_results() {
  static const std::map<std::string, Group> groups = group_results("");
  return groups;
}

/// The same seeds, motions and legs with the paper's hand-set sensor errors (a gyro null of ±2 °/s,
/// 3 °/s between days, 0.5 °/s noise, thermal drift): the conditions under which the paper's drift
/// findings arise.
const std::map<std::string, Group>& paper_sensor_results() {
  static const std::map<std::string, Group> groups = group_results("paper");
  return groups;
}

/// A figure the README states, as text ("1.39"): the measured value must lie within two units of the
/// text's last digit (the README's stated tolerance for every figure; tests/readme/check_tables.py).
void check_documented(double measured, std::string_view documented, std::string_view what) {
  const auto dot = documented.find('.');
  const int decimals = dot == std::string_view::npos ? 0 : static_cast<int>(documented.size() - dot - 1);
  const double value = std::stod(std::string(documented));
  CAPTURE(what, documented, measured);
  CHECK(std::abs(measured - value) <= 2.0 * std::pow(10.0, -decimals) + 1e-12);
}

}  // namespace

TEST_CASE("findings: gyro methods with reset beat accelerometer-only on angle in sit-stand-sit", "[sim][findings]") {
  const auto& groups = shipped_results();
  REQUIRE(groups.size() == 4);
  for (const char* name : {"able_sit_stand_sit", "fes_sit_stand_sit", "model_sit_stand"}) {
    CAPTURE(name);
    const auto& g = groups.at(name);
    const double acc = g.mean(&Errors::manoeuvre_rms_deg, gg::Method::Acc);
    CHECK(g.mean(&Errors::manoeuvre_rms_deg, gg::Method::E) < acc);
    CHECK(g.mean(&Errors::manoeuvre_rms_deg, gg::Method::F) < acc);
  }
}

TEST_CASE("findings: the gyro beats differentiated accelerometers on velocity by a wide margin", "[sim][findings]") {
  for (const auto& [name, g] : shipped_results()) {
    CAPTURE(name);
    CHECK(3.0 * g.mean(&Errors::gyro_vel_rms_dps) < g.mean(&Errors::acc_vel_rms_dps));
  }
}

TEST_CASE("findings: single-segment sweep, resets tame a previous-day null", "[sim][findings]") {
  const auto& sw = paper_sensor_results().at("model_sweep");
  CHECK(sw.mean(&Errors::moving_tilt_rms_deg, gg::Method::D) < sw.mean(&Errors::moving_tilt_rms_deg, gg::Method::A));
  for (const auto m : {gg::Method::B, gg::Method::C, gg::Method::E, gg::Method::F})
    CHECK(sw.mean(&Errors::moving_tilt_rms_deg, m) < sw.mean(&Errors::moving_tilt_rms_deg, gg::Method::A));
}

TEST_CASE("findings: a previous-day null without resets (method A) drifts by tens of degrees", "[sim][findings]") {
  for (const char* name : {"able_sit_stand_sit", "fes_sit_stand_sit"}) {
    CAPTURE(name);
    CHECK(paper_sensor_results().at(name).min(&Errors::a_max_tilt_err_deg) >= 20.0);
    // ... a property of those gyros: with the measured ones (0.44 °/s null spread) it stays far smaller.
    CHECK(shipped_results().at(name).min(&Errors::a_max_tilt_err_deg) < 0.5 * paper_sensor_results().at(name).min(&Errors::a_max_tilt_err_deg));
  }
}

TEST_CASE("findings: the figures the README's findings list states", "[sim][findings]") {
  // README "The paper's findings on the shipped trials": manoeuvre RMS against truth (E, F, accelerometer)
  const auto& g = shipped_results();
  const auto man = [&](const char* name, gg::Method m) { return g.at(name).mean(&Errors::manoeuvre_rms_deg, m); };
  check_documented(man("able_sit_stand_sit", gg::Method::E), "1.59", "able E");
  check_documented(man("able_sit_stand_sit", gg::Method::F), "1.59", "able F");
  check_documented(man("able_sit_stand_sit", gg::Method::Acc), "1.69", "able acc");
  check_documented(man("fes_sit_stand_sit", gg::Method::E), "2.08", "FES E");
  check_documented(man("fes_sit_stand_sit", gg::Method::F), "2.08", "FES F");
  check_documented(man("fes_sit_stand_sit", gg::Method::Acc), "2.95", "FES acc");
  check_documented(man("model_sit_stand", gg::Method::E), "1.53", "model E");
  check_documented(man("model_sit_stand", gg::Method::F), "1.53", "model F");
  check_documented(man("model_sit_stand", gg::Method::Acc), "1.98", "model acc");
  // velocity, gyro E vs differentiated accelerometer
  const auto vel = [&](const char* name) {
    return std::pair{g.at(name).mean(&Errors::gyro_vel_rms_dps), g.at(name).mean(&Errors::acc_vel_rms_dps)};
  };
  check_documented(vel("able_sit_stand_sit").first, "0.26", "able gyro vel");
  check_documented(vel("able_sit_stand_sit").second, "40.9", "able acc vel");
  check_documented(vel("fes_sit_stand_sit").first, "6.0", "FES gyro vel");
  check_documented(vel("fes_sit_stand_sit").second, "250.3", "FES acc vel");
  check_documented(vel("model_sit_stand").first, "0.13", "model gyro vel");
  check_documented(vel("model_sit_stand").second, "40.3", "model acc vel");
  check_documented(vel("model_sweep").first, "0.35", "sweep gyro vel");
  check_documented(vel("model_sweep").second, "40.4", "sweep acc vel");
  // "its largest thigh tilt error is at least 76° in every able-bodied trial and 31° in every FES trial"
  // (the paper's hand-set sensors on the shipped seeds and legs)
  const auto& p = paper_sensor_results();
  const double a_able = p.at("able_sit_stand_sit").min(&Errors::a_max_tilt_err_deg);
  const double a_fes = p.at("fes_sit_stand_sit").min(&Errors::a_max_tilt_err_deg);
  fmt::print("method A, smallest over trials of the largest thigh tilt error: able {:.1f}, FES {:.1f} deg\n", a_able, a_fes);
  CHECK(a_able >= 76.0);
  CHECK(a_able < 78.0);  // "at least 76": the bound is the smallest trial's, rounded down
  CHECK(a_fes >= 31.0);
  CHECK(a_fes < 33.0);
}

TEST_CASE("findings: over a 10 min trial auto-nulling keeps up with the thermal drift", "[sim][findings][long]") {
  // The evaluation set's 600 s trial (its seed and leg) with the paper's sensors: thermal drift is a
  // property of those gyros (the measured model has none: docs/sensor-models.md).
  gs::SimConfig c;
  for (const auto& entry : gs::scenario_set("evaluation"))
    if (entry.config.scenario == "long") c = gs::with_sensor_model(entry.config, "paper");
  REQUIRE(c.scenario == "long");
  const Errors e = run_methods(c);
  fmt::print("\nlong trial (600 s, seed {}, --sensor-model paper): knee RMS vs truth (deg):", c.seed);
  for (const auto m : gg::kAllMethods) fmt::print(" {}={:.2f}", gg::method_name(m), e.knee_rms_deg.at(m));
  fmt::print("\n");
  CHECK(e.knee_rms_deg.at(gg::Method::C) < e.knee_rms_deg.at(gg::Method::B));
  CHECK(e.knee_rms_deg.at(gg::Method::F) < e.knee_rms_deg.at(gg::Method::C));
  // README: "knee RMS A 116°, B 114°, C 1.92°, D 0.99°, E 1.77°, F 1.10°"
  check_documented(e.knee_rms_deg.at(gg::Method::A), "116", "long A");
  check_documented(e.knee_rms_deg.at(gg::Method::B), "114", "long B");
  check_documented(e.knee_rms_deg.at(gg::Method::C), "1.92", "long C");
  check_documented(e.knee_rms_deg.at(gg::Method::D), "0.99", "long D");
  check_documented(e.knee_rms_deg.at(gg::Method::E), "1.77", "long E");
  check_documented(e.knee_rms_deg.at(gg::Method::F), "1.10", "long F");
}

TEST_CASE("findings: FES raises the high-frequency residual, the gyro method's stays below the accelerometer's",
          "[sim][findings][fes]") {
  // Table 5 of the paper: quiet standing without and with FES, open bandwidth and 10 Hz.
  struct Residuals {
    double gyro_angle, acc_angle, gonio_angle, gyro_vel, acc_vel;
  };
  const auto residuals = [](const gs::SimConfig& c, double cutoff_hz) {
    const gs::Trial tr = gs::simulate(c);
    const std::size_t n = tr.rows.size();
    std::vector<double> t(n), ref(n);
    for (std::size_t i = 0; i < n; ++i) {
      t[i] = tr.rows[i].t_s;
      ref[i] = tr.rows[i].ref_knee_deg;
    }
    const auto from = static_cast<std::ptrdiff_t>(c.rate_hz);  // after initialisation
    const auto knee = [&](gg::Method m, bool velocity) {
      gg::AnyKneeEstimator<double> est(m, gg::KneeParams{}, c.rate_hz);
      std::vector<double> k(n), v(n);
      for (std::size_t i = 0; i < n; ++i) {
        const auto& r = tr.rows[i];
        const auto o = est.update(r.t_s, {r.thigh_ax_g, r.thigh_ay_g, r.thigh_gz_dps}, {r.shank_ax_g, r.shank_ay_g, r.shank_gz_dps});
        k[i] = o.knee_deg;
        v[i] = o.knee_vel_dps;
      }
      if (velocity && m == gg::Method::Acc) v = gg::difference_velocity(t, k);
      std::vector<double> x(velocity ? v.begin() + from : k.begin() + from, velocity ? v.end() : k.end());
      return gg::hf_residual_rms(x, c.rate_hz, cutoff_hz);
    };
    const std::vector<double> g(ref.begin() + from, ref.end());
    return Residuals{knee(gg::Method::E, false), knee(gg::Method::Acc, false), gg::hf_residual_rms(g, c.rate_hz, cutoff_hz),
                     knee(gg::Method::E, true), knee(gg::Method::Acc, true)};
  };
  // The shipped trials (measured sensors) and the same seeds with the paper's hand-set sensors. Method
  // E's angle residual at rest is set by its resets' jumps to the accelerometer tilt, not by FES: on
  // these seeds it is as large without FES as with it under either model (on the tuning seeds it rose
  // with FES), so only the other findings are asserted.
  for (const std::string_view model : {"", "paper"}) {
    std::map<std::string, gs::SimConfig> trials;
    for (const auto& e : gs::scenario_set("shipped"))
      if (e.file.rfind("quiet_standing", 0) == 0) trials[e.file] = model.empty() ? e.config : gs::with_sensor_model(e.config, model);
    REQUIRE(trials.size() == 2);
    for (const double cutoff : {0.0, 10.0}) {
      const Residuals off = residuals(trials.at("quiet_standing.csv"), cutoff);
      const Residuals on = residuals(trials.at("quiet_standing_fes.csv"), cutoff);
      fmt::print("\nHF residual RMS, quiet standing, {}, {} (without FES / with FES):\n"
                 "  angle (deg): gonio {:.3f} / {:.3f}, gyro E {:.3f} / {:.3f}, accel {:.3f} / {:.3f}\n"
                 "  velocity (deg/s): gyro E {:.2f} / {:.2f}, accel {:.2f} / {:.2f}\n",
                 model.empty() ? "measured sensors" : "--sensor-model paper", cutoff == 0.0 ? "no filter" : "10 Hz",
                 off.gonio_angle, on.gonio_angle, off.gyro_angle, on.gyro_angle, off.acc_angle, on.acc_angle, off.gyro_vel, on.gyro_vel, off.acc_vel, on.acc_vel);
      CAPTURE(model, cutoff);
      CHECK(on.acc_angle > off.acc_angle);
      CHECK(on.gyro_vel > off.gyro_vel);
      CHECK(on.acc_vel > off.acc_vel);
      CHECK(on.gyro_angle < on.acc_angle);
      CHECK(on.gyro_vel < on.acc_vel);
    }
  }
}
