// SPDX-License-Identifier: MIT
#include "options/method.hpp"

#include "options/error.hpp"

#include "io/trial.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gyrogonio::options {

KneeParams MethodOptions::resolve_knee(std::optional<double> thigh_sidecar, std::optional<double> shank_sidecar) const {
  KneeParams p;
  p.thigh = seg;
  p.shank = seg;
  if (reset_rule == "cumulative") {
    p.thigh.reset_rule = p.shank.reset_rule = ResetRule::kCumulative;
  } else if (reset_rule == "literal") {
    p.thigh.reset_rule = p.shank.reset_rule = ResetRule::kLiteral;
  } else {
    throw Error{kUsage, "--reset-rule '" + reset_rule + "': expected cumulative or literal"};
  }
  p.thigh.previous_null_dps = !std::isnan(thigh_previous_null_dps) ? thigh_previous_null_dps : thigh_sidecar.value_or(0.0);
  p.shank.previous_null_dps = !std::isnan(shank_previous_null_dps) ? shank_previous_null_dps : shank_sidecar.value_or(0.0);
  p.velocity_lowpass_hz = velocity_lowpass_hz;
  return p;
}

KneeParams MethodOptions::knee_params(std::optional<double> thigh_sidecar, std::optional<double> shank_sidecar,
                                      double rate_hz) const {
  KneeParams p = resolve_knee(thigh_sidecar, shank_sidecar);
  try {
    p.validate(rate_hz);
  } catch (const std::invalid_argument& e) {
    throw Error{kUsage, e.what() + (sample_rate_hz > 0.0 ? std::string() : io::time_unit_hint(rate_hz))};
  }
  return p;
}

RobustParams MethodOptions::resolve_robust() const {
  RobustParams r = robust;
  if (robust_chain == "none") {
    r.chain = ChainModel::kNone;
  } else if (robust_chain == "hip") {
    r.chain = ChainModel::kHipFixed;
  } else if (robust_chain == "ankle") {
    r.chain = ChainModel::kAnkleFixed;
  } else {
    throw Error{kUsage, "--robust-chain '" + robust_chain + "': expected none, hip or ankle"};
  }
  return r;
}

RobustParams MethodOptions::robust_params(double rate_hz) const {
  RobustParams r = resolve_robust();
  try {
    r.validate(rate_hz);
  } catch (const std::invalid_argument& e) {
    throw Error{kUsage, e.what() + (sample_rate_hz > 0.0 ? std::string() : io::time_unit_hint(rate_hz))};
  }
  return r;
}

namespace {
void add_robust_options(CLI::App* app, MethodOptions& o) {
  const char* g = "Robust method (--method robust; docs/robust.md)";
  auto& r = o.robust;
  app->add_option("--robust-init-window-s", r.init_window_s, "Initial tilt, null and sensor noise measured over this (still)")
      ->capture_default_str()->group(g);
  app->add_option("--robust-tau-motion-s", r.tau_motion_s, "Inclination-correction time constant while moving")
      ->capture_default_str()->group(g);
  app->add_option("--robust-tau-rest-s", r.tau_rest_s, "Correction time constant at rest")->capture_default_str()->group(g);
  app->add_option("--robust-tau-recover-s", r.tau_recover_s, "Correction time constant after saturation or a gap")
      ->capture_default_str()->group(g);
  app->add_option("--robust-rest-window-s", r.rest_window_s, "Rest-detection window")->capture_default_str()->group(g);
  app->add_option("--robust-rest-noise-factor", r.rest_noise_factor,
                  "Rest if gyro and accelerometer SDs are below this times their measured noise")
      ->capture_default_str()->group(g);
  app->add_option("--robust-rest-null-tau-s", r.rest_null_tau_s, "At rest the null follows the rest estimate with this")
      ->capture_default_str()->group(g);
  app->add_option("--robust-bias-bound-dps", r.bias_bound_dps, "The null stays within this of the last trusted null")
      ->capture_default_str()->group(g);
  app->add_option("--robust-bias-motion-tau-s", r.bias_motion_tau_s, "Bias tracking during motion, time constant; 0 = off")
      ->capture_default_str()->group(g);
  app->add_flag("!--robust-no-clip-bridge", r.bridge_clipped_gyro, "Do not estimate the rate above the gyro's full scale")
      ->group(g);
  app->add_option("--robust-chain", o.robust_chain,
                  "Specific-force compensation: none, hip (hip fixed) or ankle (ankle fixed)")
      ->check(CLI::IsMember({"none", "hip", "ankle"}))->capture_default_str()->group(g);
  auto& geo = r.geometry;
  app->add_option("--thigh-length-m", geo.thigh_length_m, "Hip to knee")->capture_default_str()->group(g);
  app->add_option("--shank-length-m", geo.shank_length_m, "Knee to ankle")->capture_default_str()->group(g);
  app->add_option("--thigh-cluster-m", geo.thigh_cluster_m, "Knee to thigh cluster, along the thigh")
      ->capture_default_str()->group(g);
  app->add_option("--shank-cluster-m", geo.shank_cluster_m, "Ankle to shank cluster, along the shank")
      ->capture_default_str()->group(g);
  app->add_option("--thigh-offset-m", geo.thigh_offset_m, "Thigh cluster off the segment axis, along its y (fit-chain fits it)")
      ->capture_default_str()->group(g);
  app->add_option("--shank-offset-m", geo.shank_offset_m, "Shank cluster off the segment axis, along its y")
      ->capture_default_str()->group(g);
  app->add_flag("--robust-align", r.align_at_start,
                "Remove mounting offsets at the end of the initial window (subject in the stated pose)")
      ->group(g);
  app->add_option("--robust-align-knee-deg", r.align_knee_deg, "Knee flexion of that pose (0 = standing straight)")
      ->capture_default_str()->group(g);
  app->add_option("--robust-align-shank-tilt-deg", r.align_shank_tilt_deg, "Shank tilt of that pose (0 = vertical)")
      ->capture_default_str()->group(g);
}
}  // namespace

void add_method_options(CLI::App* app, MethodOptions& o) {
  add_robust_options(app, o);
  const char* g = kMethodGroup;
  auto& s = o.seg;
  app->add_option("--init-window-s", s.init_window_s, "Initial tilt and null averaged over this, eqs. (2)-(3) [50 samples]")
      ->capture_default_str()->group(g);
  app->add_option("--check-period-s", s.check_period_s, "Auto-null and auto-reset checked this often [10 samples]")
      ->capture_default_str()->group(g);
  app->add_option("--null-window-s", s.null_window_s, "Stillness window of eq. (6), null average of eq. (7) [45 samples]")
      ->capture_default_str()->group(g);
  app->add_option("--still-sigma-deg", s.still_sigma_deg, "sigma of eq. (6): accelerometer-tilt SD that counts as still")
      ->capture_default_str()->group(g);
  app->add_option("--reset-window-s", s.reset_window_s, "Averaging window of eqs. (8)-(9) [30 samples]")
      ->capture_default_str()->group(g);
  app->add_option("--reset-threshold-deg", s.reset_threshold_deg, "lambda of eq. (8)")->capture_default_str()->group(g);
  app->add_option("--accel-filter-order", s.accel_filter_order, "Butterworth order of the accelerometer tilt used for resets")
      ->capture_default_str()->group(g);
  app->add_option("--accel-filter-hz", s.accel_filter_hz, "Its cut-off (gd = 16 samples at 100 Hz)")
      ->capture_default_str()->group(g);
  app->add_option("--reset-rule", o.reset_rule, "cumulative, or literal (eq. 9 read literally: unstable)")
      ->check(CLI::IsMember({"cumulative", "literal"}))->capture_default_str()->group(g);
  app->add_option("--max-gap-s", s.max_gap_s, "A time step above this is a gap (flag bit 4, warning)")
      ->capture_default_str()->group(g);
  app->add_option("--gyro-range-dps", s.gyro_range_dps, "Gyro full scale; |gz| at or beyond is saturated (paper: 100)")
      ->capture_default_str()->group(g);
  app->add_option("--accel-range-g", s.accel_range_g, "Accelerometer full scale (paper: 2)")->capture_default_str()->group(g);
  app->add_flag("--fast-atan2", s.fast_atan2,
                "Methods A-F: accelerometer tilt of eq. (1) by the minimax polynomial of fast_math.hpp instead of "
                "std::atan2 (|error| <= 6e-9 rad = 3.4e-7 deg); what makes `eval`'s lock-step batch fast")
      ->group(g);
  app->add_option("--velocity-lowpass-hz", o.velocity_lowpass_hz, "2nd-order low-pass on the velocity output; 0 = off (paper: 10)")
      ->capture_default_str()->group(g);
  app->add_option("--thigh-previous-null-dps", o.thigh_previous_null_dps,
                  "Methods A/D: thigh gyro null from a previous day [default: <trial>.nulls.csv, else 0]")->group(g);
  app->add_option("--shank-previous-null-dps", o.shank_previous_null_dps, "Methods A/D: shank null, as above")->group(g);
  app->add_option("--sample-rate-hz", o.sample_rate_hz,
                  "Nominal rate the windows are sized for; 0 = 1 / median dt of the trial (dt itself is per sample)")
      ->check(CLI::Range(0.0, 1e6))->capture_default_str()->group(g);
}

void add_method_choice(CLI::App* app, std::string& method) {
  app->add_option("-m,--method", method, "One of " + method_choices("|") + ". " + method_help())->capture_default_str();
}

void add_accel_options(CLI::App* app, AccelOnlyParams& o, const std::string& cutoff_help, const char* group) {
  auto* c = app->add_option("--accel-cutoff-hz", o.cutoff_hz, cutoff_help)->capture_default_str();
  auto* n = app->add_option("--accel-order", o.order, "Method acc: Butterworth order")->capture_default_str();
  if (group != nullptr) {
    c->group(group);
    n->group(group);
  }
}

std::string method_help(bool paper_only) {
  std::string s;
  for (Method m : kEveryMethod) {
    const MethodInfo& i = method_info(m);
    if (paper_only && !i.paper) continue;
    if (!s.empty()) s += "; ";
    s += fmt::format("{}: {}", i.name, i.summary);
  }
  return s;
}

std::vector<Method> parse_methods(const std::vector<std::string>& names) {
  std::vector<Method> out;
  for (const auto& n : names) {
    Method m{};
    try {
      m = parse_method(n);
    } catch (const std::invalid_argument& e) {
      throw Error{kUsage, std::string("--methods: ") + e.what()};
    }
    if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
  }
  if (out.empty()) throw Error{kUsage, "--methods: no method given"};
  return out;
}

std::vector<double> parse_cutoffs(const std::vector<std::string>& items) {
  std::vector<double> out;
  for (const auto& s : items) {
    double v = 0;
    if (s == "none" || s == "0") {
      v = 0;
    } else {
      std::string t = s;
      if (t.size() > 2 && t.ends_with("Hz")) t.resize(t.size() - 2);
      if (!io::parse_double(t, v) || !std::isfinite(v) || v <= 0.0 || t.empty()) {
        throw Error{kUsage, "--cutoffs: '" + s + "' is neither 'none' nor a positive frequency in Hz"};
      }
      if (v < kMinCutoffHz) {
        throw Error{kUsage, fmt::format("--cutoffs: {} Hz is out of range: none, or at least {} Hz", s, kMinCutoffHz)};
      }
    }
    if (std::find(out.begin(), out.end(), v) == out.end()) out.push_back(v);
  }
  return out;
}

std::string cutoff_label(double hz) { return hz == 0.0 ? "unfiltered" : fmt::format("{} Hz", hz); }

}  // namespace gyrogonio::options
