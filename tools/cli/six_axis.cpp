// SPDX-License-Identifier: MIT
// 6-axis knee files on the command line (six_axis.hpp, docs/six-axis.md).
#include "cli/six_axis.hpp"

#include "cli/common.hpp"

#include <gyrogonio/methods.hpp>
#include <gyrogonio/six_axis_knee.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <memory>
#include <cmath>
#include <cstdio>

namespace gyrogonio::cli {

namespace {

constexpr const char* kGroup = "6-axis knee files (docs/six-axis.md)";

std::array<double, 3> parse_axis(const std::string& text, const char* flag) {
  const std::string bad =
      fmt::format("{} '{}': expected X,Y,Z, three finite numbers (the axis in the board's axes)", flag, text);
  std::array<double, 3> v{};
  std::size_t at = 0;
  for (std::size_t k = 0; k < 3; ++k) {
    const std::size_t comma = text.find(',', at);
    if ((k < 2) == (comma == std::string::npos)) throw Error{kUsage, bad};
    std::string item = text.substr(at, k < 2 ? comma - at : std::string::npos);
    while (!item.empty() && item.front() == ' ') item.erase(item.begin());
    while (!item.empty() && item.back() == ' ') item.pop_back();
    const auto r = std::from_chars(item.data(), item.data() + item.size(), v[k]);
    if (item.empty() || r.ec != std::errc() || r.ptr != item.data() + item.size() || !std::isfinite(v[k])) {
      throw Error{kUsage, bad};
    }
    at = comma + 1;
  }
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (!(n > 1e-9)) throw Error{kUsage, fmt::format("{} '{}': the axis must have a length > 0", flag, text)};
  return {v[0] / n, v[1] / n, v[2] / n};
}

std::string fmt_axis(const std::array<double, 3>& a) { return fmt::format("({:.4f}, {:.4f}, {:.4f})", a[0], a[1], a[2]); }

double trial_rate_hz(const io::Trial& t, double given) {
  if (given > 0.0) return given;
  const double rate = io::median_rate_hz(t.t_s);
  if (!std::isfinite(rate)) throw io::InputError(t.path, 2, 1, "a single data row gives no sample rate: give --sample-rate-hz");
  io::check_data_rate(t.path, rate);
  return rate;
}

}  // namespace

void add_six_axis_options(CLI::App* app, SixAxisOptions& o, bool with_lead) {
  app->add_option("--thigh-hinge-axis", o.thigh_hinge_axis,
                  "6-axis files: the knee's hinge axis in the thigh board's axes, X,Y,Z (any length); with "
                  "--shank-hinge-axis, instead of identifying both from the gyros")
      ->group(kGroup)->type_name("X,Y,Z");
  app->add_option("--shank-hinge-axis", o.shank_hinge_axis, "As --thigh-hinge-axis, in the shank board's axes")
      ->group(kGroup)->type_name("X,Y,Z");
  app->add_flag("--hinge-online", o.hinge_online,
                "6-axis files, -m robust: identify the hinge axes online, causally (as on a live rig; output "
                "kUncertain until found) instead of over the whole trial")
      ->group(kGroup);
  app->add_option("--tau-acc-s", o.incl.tau_acc_s, "6-axis files: inertial-frame accelerometer low-pass time constant")
      ->capture_default_str()->group(kGroup);
  app->add_option("--bias-motion-tau-s", o.incl.bias_motion_tau_s,
                  "6-axis files: gyro bias from the correction in motion; 0 = off")
      ->capture_default_str()->group(kGroup);
  if (with_lead) {
    app->add_option("--output-lead-s", o.incl.output_lead_s,
                    "6-axis files: carry each segment's inclination this far ahead (the sensor's delay)")
        ->capture_default_str()->group(kGroup);
  }
  app->add_option("--align-window-s", o.align_window_s,
                  "6-axis files with --robust-align: the static pose at the start lasts this long")
      ->capture_default_str()->group(kGroup);
}

std::optional<HingeChoice> stated_hinge_axes(const SixAxisOptions& o) {
  if (o.thigh_hinge_axis.empty() != o.shank_hinge_axis.empty()) {
    throw Error{kUsage, "--thigh-hinge-axis and --shank-hinge-axis are given together (or neither: identified)"};
  }
  if (o.thigh_hinge_axis.empty()) return std::nullopt;
  HingeChoice h;
  h.thigh = parse_axis(o.thigh_hinge_axis, "--thigh-hinge-axis");
  h.shank = parse_axis(o.shank_hinge_axis, "--shank-hinge-axis");
  h.stated = true;
  return h;
}

HingeChoice choose_hinge_axes(const io::Trial& t, const SixAxisOptions& o) {
  if (auto stated = stated_hinge_axes(o)) return *stated;
  HingeChoice h;
  std::vector<std::array<double, 3>> wt(t.size()), ws(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    wt[i] = {t.thigh6[i].gx_dps, t.thigh6[i].gy_dps, t.thigh6[i].gz_dps};
    ws[i] = {t.shank6[i].gx_dps, t.shank6[i].gy_dps, t.shank6[i].gz_dps};
  }
  const HingeAxisParams hp{};
  h.found = identify_hinge_axes(wt, ws, hp);
  if (!h.found.valid) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const double a = std::sqrt(wt[i][0] * wt[i][0] + wt[i][1] * wt[i][1] + wt[i][2] * wt[i][2]);
      const double b = std::sqrt(ws[i][0] * ws[i][0] + ws[i][1] * ws[i][1] + ws[i][2] * ws[i][2]);
      n += std::isfinite(a + b) && a + b >= hp.min_rate_dps;
    }
    throw io::InputError(t.path, 2, 1,
                         fmt::format("the hinge axes cannot be identified: {} sample(s) with motion (|w_thigh| + "
                                     "|w_shank| >= {} deg/s), at least {} needed; give --thigh-hinge-axis and "
                                     "--shank-hinge-axis",
                                     n, hp.min_rate_dps, hp.min_samples));
  }
  h.thigh = h.found.thigh;
  h.shank = h.found.shank;
  return h;
}

std::string describe_hinge(const HingeChoice& h) {
  if (h.stated) return fmt::format("hinge axes stated: thigh {}, shank {}", fmt_axis(h.thigh), fmt_axis(h.shank));
  return fmt::format("hinge axes identified over the trial: thigh {}, shank {} (residual {:.3g} deg/s over {} samples)",
                     fmt_axis(h.thigh), fmt_axis(h.shank), h.found.residual_rms_dps, h.found.samples);
}

void project_to_hinge_planes(io::Trial& t, const HingeChoice& h, bool align, double align_window_s,
                             double align_knee_deg, double align_shank_tilt_deg) {
  const HingePlane planes[2] = {HingePlane::from_axis(h.thigh), HingePlane::from_axis(h.shank)};
  const std::vector<ImuSample<double>>* six[2] = {&t.thigh6, &t.shank6};
  std::vector<ClusterSample<double>>* flat[2] = {&t.thigh, &t.shank};
  for (int c = 0; c < 2; ++c) {
    const HingePlane& p = planes[c];
    auto& out = *flat[c];
    for (std::size_t i = 0; i < t.size(); ++i) out[i] = project_to_plane(p, (*six[c])[i]);
  }
  if (align && t.size() > 0) {
    if (!(std::isfinite(align_window_s) && align_window_s > 0.0 && align_window_s <= 60.0)) {
      throw Error{kUsage, fmt::format("--align-window-s = {} is out of range: 0 < value <= 60 s", align_window_s)};
    }
    // Mean projected specific force over the pose, per cluster: its tilt minus the stated one.
    double tilt[2] = {0.0, 0.0};
    for (int c = 0; c < 2; ++c) {
      double sa = 0, sb = 0;
      for (std::size_t i = 0; i < t.size() && t.t_s[i] - t.t_s[0] < align_window_s; ++i) {
        const auto& s = (*flat[c])[i];
        if (!std::isfinite(s.ax_g) || !std::isfinite(s.ay_g)) continue;
        sa += s.ax_g;
        sb += s.ay_g;
      }
      if (!(sa * sa + sb * sb > 0.0)) {
        throw io::InputError(t.path, 2, 1, "--robust-align: no usable accelerometer sample in the first "
                                           "--align-window-s of the trial (the static pose)");
      }
      tilt[c] = std::atan2(-sb, sa) * kDegPerRad;
    }
    const double want[2] = {align_shank_tilt_deg - align_knee_deg, align_shank_tilt_deg};
    for (int c = 0; c < 2; ++c) {
      const double off = (tilt[c] - want[c]) * kRadPerDeg, co = std::cos(off), so = std::sin(off);
      for (auto& s : *flat[c]) {
        const double ax = s.ax_g, ay = s.ay_g;
        s.ax_g = ax * co - ay * so;
        s.ay_g = ay * co + ax * so;
      }
    }
  }
  t.projected = true;
  t.thigh_hinge_axis = h.thigh;
  t.shank_hinge_axis = h.shank;
}

InclinationParams six_axis_inclination(const MethodOptions& p) {
  InclinationParams q = p.six.incl;
  q.max_gap_s = p.seg.max_gap_s;
  q.gyro_range_dps = p.seg.gyro_range_dps;
  q.accel_range_g = p.seg.accel_range_g;
  return q;
}

SixAxisKneeParams six_axis_knee_params(const MethodOptions& p, const HingeChoice* axes) {
  SixAxisKneeParams kp;
  kp.thigh = kp.shank = six_axis_inclination(p);
  if (axes) {
    kp.thigh_hinge_axis = axes->thigh;
    kp.shank_hinge_axis = axes->shank;
  }
  kp.align_at_start = p.robust.align_at_start;
  kp.align_knee_deg = p.robust.align_knee_deg;
  kp.align_window_s = p.six.align_window_s;
  return kp;
}

std::vector<KneeOutput<double>> six_axis_knee_rows(const io::Trial& t, const MethodOptions& p, double rate_hz,
                                                   const HingeChoice* axes, HingeAxes* final_axes) {
  // Parameters out of range throw std::invalid_argument: a usage error (run_guarded).
  const auto knee = std::make_unique<SixAxisStepper>(six_axis_knee_params(p, axes), rate_hz);
  std::vector<KneeOutput<double>> rows(t.size());
  auto restart = t.restarts.begin();
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (restart != t.restarts.end() && *restart == i) {
      knee->reset();  // where the live bridge re-initialised (an .lcmlog's publisher restart)
      ++restart;
    }
    rows[i] = knee->update(t.t_s[i], t.thigh6[i], t.shank6[i]);
  }
  if (final_axes) *final_axes = knee->axes();
  return rows;
}

void prepare_six_axis_trial(io::Trial& t, const MethodOptions& p) {
  if (!t.six_axis() || t.projected) return;
  const HingeChoice h = choose_hinge_axes(t, p.six);
  project_to_hinge_planes(t, h, p.robust.align_at_start, p.six.align_window_s, p.robust.align_knee_deg,
                          p.robust.align_shank_tilt_deg);
}

std::vector<KneeOutput<double>> six_axis_estimate_rows(io::Trial& t, const SixAxisEstimate& e, std::string& note,
                                                       double* rate_hz) {
  const MethodOptions& p = *e.params;
  if (t.size() == 0) throw io::InputError(t.path, 2, 1, "no data rows after the header");
  const double rate = trial_rate_hz(t, p.sample_rate_hz);
  if (rate_hz) *rate_hz = rate;
  if (p.six.hinge_online && e.method != Method::Robust) {
    throw Error{kUsage, "--hinge-online is for -m robust on a 6-axis file (methods A-F and acc need the axes first)"};
  }
  std::vector<KneeOutput<double>> rows;
  if (e.method == Method::Robust) {
    std::optional<HingeChoice> h;
    if (!p.six.hinge_online || !p.six.thigh_hinge_axis.empty() || !p.six.shank_hinge_axis.empty()) {
      h = choose_hinge_axes(t, p.six);
    }
    HingeAxes final_axes;
    rows = six_axis_knee_rows(t, p, rate, h ? &*h : nullptr, &final_axes);
    note = "6-axis input: -m robust runs the 6-axis knee (3-D inclination per segment, flexion about the hinge "
           "axis; docs/six-axis.md); ";
    if (h) {
      note += describe_hinge(*h);
    } else if (final_axes.valid) {
      note += fmt::format("hinge axes identified online, at the end: thigh {}, shank {} ({} samples)",
                          fmt_axis(final_axes.thigh), fmt_axis(final_axes.shank), final_axes.samples);
    } else {
      note += "hinge axes identified online: not found (too little motion; the output is kUncertain throughout)";
    }
  } else {
    const HingeChoice h = choose_hinge_axes(t, p.six);
    project_to_hinge_planes(t, h, p.robust.align_at_start, p.six.align_window_s, p.robust.align_knee_deg,
                            p.robust.align_shank_tilt_deg);
    const KneeParams kp = p.knee_params(t.thigh_previous_null_dps, t.shank_previous_null_dps, rate);
    const AccelOnlyParams acc{e.accel_cutoff_hz, e.accel_order};
    if (e.method == Method::Acc) acc.validate(rate);  // std::invalid_argument: a usage error (run_guarded)
    AnyKneeEstimator<double> est(e.method, kp, rate, acc, RobustParams{});
    rows.resize(t.size());
    auto restart = t.restarts.begin();
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (restart != t.restarts.end() && *restart == i) {
        est.reset();  // where the live bridge re-initialised
        ++restart;
      }
      rows[i] = est.update(t.t_s[i], t.thigh[i], t.shank[i]);
    }
    note = fmt::format("6-axis input: method {} runs on each cluster's projection onto its hinge plane{}; {}",
                       method_name(e.method), p.robust.align_at_start ? " (aligned at the start pose)" : "",
                       describe_hinge(h));
  }
  return rows;
}

}  // namespace gyrogonio::cli
