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

std::string fmt_axis(const std::array<double, 3>& a) { return fmt::format("({:.4f}, {:.4f}, {:.4f})", a[0], a[1], a[2]); }

double trial_rate_hz(const io::Trial& t, double given) {
  if (given > 0.0) return given;
  const double rate = io::median_rate_hz(t.t_s);
  if (!std::isfinite(rate)) throw io::InputError(t.path, 2, 1, "a single data row gives no sample rate: give --sample-rate-hz");
  io::check_data_rate(t.path, rate);
  return rate;
}

}  // namespace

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
    rows[i] = knee->update(t.sample6(i));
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
    AnyKneeEstimator<double> est =
        make_estimator(resolve_estimator(p, e.method, rate, t.thigh_previous_null_dps, t.shank_previous_null_dps));
    rows.resize(t.size());
    auto restart = t.restarts.begin();
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (restart != t.restarts.end() && *restart == i) {
        est.reset();  // where the live bridge re-initialised
        ++restart;
      }
      rows[i] = est.update(t.sample(i));
    }
    note = fmt::format("6-axis input: method {} runs on each cluster's projection onto its hinge plane{}; {}",
                       method_name(e.method), p.robust.align_at_start ? " (aligned at the start pose)" : "",
                       describe_hinge(h));
  }
  return rows;
}

}  // namespace gyrogonio::cli
