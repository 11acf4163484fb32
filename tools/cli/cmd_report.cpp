// SPDX-License-Identifier: MIT
// gyrogonio report: one self-contained HTML file — the eval tables and, per trial, the plots of
// Figs 4–6 of Williamson & Andrews 2001 (reference, accelerometer, methods E and F over time with
// auto-null and auto-reset events marked, and their difference from the reference), drawn here as
// inline SVG: no script, no network.
#include "cli/common.hpp"
#include "cli/results.hpp"
#include "cli/tables.hpp"
#include "io/output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <memory>

namespace gyrogonio::cli {

struct ReportOptions : CommonOptions {
  std::vector<std::string> trials;
  std::string output{"report.html"};
  std::vector<std::string> methods{"A", "B", "C", "D", "E", "F", "acc"};
  bool methods_given{false};  ///< --methods on the command line: it also chooses the plotted methods
  std::vector<std::string> cutoffs{"none", "10", "5", "2.5", "1.5", "1"};
  std::string convention{"flexion"};
  std::string title{"gyrogonio report"};
  int max_plots{24};
  int jobs{1};
  double alpha{0.01};
  std::string p_adjust{"none"};
};

namespace {

struct Line {
  std::string label;
  std::string color;
  std::string dash;  // SVG stroke-dasharray, "" = solid
  const std::vector<double>* y;
};

struct Event {
  double t;
  std::string color;
  std::string label;
};

double nice_step(double range, int target) {
  const double raw = range / std::max(target, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * mag >= raw) return m * mag;
  }
  return 10 * mag;
}

/// A line plot with axes, grid, legend and event markers (triangles on the top edge).
std::string svg_plot(const std::vector<double>& t, const std::vector<Line>& lines, const std::vector<Event>& events,
                     const std::string& title, const std::string& ylabel) {
  constexpr double W = 1000, H = 300, L = 70, R = 20, T = 34, B = 42;
  double x0 = t.front(), x1 = t.back();
  if (!(x1 > x0)) x1 = x0 + 1;
  double y0 = INFINITY, y1 = -INFINITY;
  for (const auto& l : lines) {
    for (double v : *l.y) {
      if (std::isfinite(v)) {
        y0 = std::min(y0, v);
        y1 = std::max(y1, v);
      }
    }
  }
  if (!std::isfinite(y0)) {
    y0 = -1;
    y1 = 1;
  }
  if (y1 - y0 < 1e-9) {
    y0 -= 1;
    y1 += 1;
  }
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad;
  y1 += 3 * pad;  // headroom: the legend's band (about 10 % of the plot's height) covers no data
  auto X = [&](double x) { return L + (x - x0) / (x1 - x0) * (W - L - R); };
  auto Y = [&](double y) { return T + (y1 - y) / (y1 - y0) * (H - T - B); };
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {} {}\" width=\"100%\" role=\"img\" "
      "aria-label=\"{}\">\n<rect x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"white\"/>\n",
      W, H, html_escape(title), W, H);
  s += fmt::format("<text x=\"{}\" y=\"20\" font-size=\"15\" font-weight=\"bold\">{}</text>\n", L, html_escape(title));
  // Grid and ticks.
  const double xs = nice_step(x1 - x0, 10), ys = nice_step(y1 - y0, 6);
  for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-9; x += xs) {
    s += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" stroke=\"#e3e3e3\"/>"
                     "<text x=\"{0:.1f}\" y=\"{3}\" font-size=\"12\" text-anchor=\"middle\">{4:g}</text>\n",
                     X(x), T, H - B, H - B + 16, std::abs(x) < 1e-12 ? 0.0 : x);
  }
  for (double y = std::ceil(y0 / ys) * ys; y <= y1 + 1e-9; y += ys) {
    s += fmt::format("<line x1=\"{0}\" y1=\"{1:.1f}\" x2=\"{2}\" y2=\"{1:.1f}\" stroke=\"#e3e3e3\"/>"
                     "<text x=\"{3}\" y=\"{4:.1f}\" font-size=\"12\" text-anchor=\"end\">{5:g}</text>\n",
                     L, Y(y), W - R, L - 6, Y(y) + 4, std::abs(y) < 1e-12 ? 0.0 : y);
  }
  s += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#444\"/>\n", L, T,
                   W - L - R, H - T - B);
  s += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"12\" text-anchor=\"middle\">time (s)</text>\n", (L + W - R) / 2,
                   H - 6);
  s += fmt::format("<text x=\"16\" y=\"{0}\" font-size=\"12\" text-anchor=\"middle\" transform=\"rotate(-90 16 {0})\">"
                   "{1}</text>\n", (T + H - B) / 2, html_escape(ylabel));
  // Lines, decimated to at most two points (min and max) per horizontal pixel.
  const std::size_t n = t.size();
  const std::size_t buckets = static_cast<std::size_t>(W - L - R);
  for (const auto& l : lines) {
    std::string pts;
    auto flush_path = [&] {
      if (!pts.empty()) {
        s += fmt::format("<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"1.6\"{} points=\"{}\"/>\n", l.color,
                         l.dash.empty() ? "" : " stroke-dasharray=\"" + l.dash + "\"", pts);
      }
      pts.clear();
    };
    if (n <= 2 * buckets) {
      for (std::size_t i = 0; i < n; ++i) {
        const double v = (*l.y)[i];
        if (!std::isfinite(v)) {
          flush_path();
          continue;
        }
        pts += fmt::format("{:.1f},{:.1f} ", X(t[i]), Y(v));
      }
    } else {
      std::size_t i = 0;
      for (std::size_t b = 0; b < buckets && i < n; ++b) {
        const double edge = x0 + (x1 - x0) * static_cast<double>(b + 1) / static_cast<double>(buckets);
        std::size_t imin = n, imax = n;
        for (; i < n && (t[i] <= edge || b + 1 == buckets); ++i) {
          const double v = (*l.y)[i];
          if (!std::isfinite(v)) continue;
          if (imin == n || v < (*l.y)[imin]) imin = i;
          if (imax == n || v > (*l.y)[imax]) imax = i;
        }
        if (imin == n) {
          flush_path();
          continue;
        }
        const std::size_t a = std::min(imin, imax), c = std::max(imin, imax);
        pts += fmt::format("{:.1f},{:.1f} ", X(t[a]), Y((*l.y)[a]));
        if (c != a) pts += fmt::format("{:.1f},{:.1f} ", X(t[c]), Y((*l.y)[c]));
      }
    }
    flush_path();
  }
  // Events: a small downward triangle on the top edge and a faint vertical line. Events of one
  // colour whose triangles would overlap (closer than a triangle's width, 10 px) are one marker,
  // titled with their count and time span (a 1 M-row trial had 72 467 markers, 14 MB of HTML, on
  // 930 pixels; a 10-minute trial's auto-nulls every 0.1 s are 6 000 events on 910 pixels).
  struct Marker {
    const Event* first;
    double t_last;
    std::size_t n;
  };
  std::vector<Marker> markers;
  {
    constexpr double kMarkerPx = 10.0;
    std::vector<const Event*> order;
    for (const auto& e : events) order.push_back(&e);
    std::stable_sort(order.begin(), order.end(), [](const Event* a, const Event* b) {
      return a->color != b->color ? a->color < b->color : a->t < b->t;
    });
    for (const Event* e : order) {
      if (!markers.empty() && markers.back().first->color == e->color &&
          X(e->t) - X(markers.back().first->t) < kMarkerPx) {
        markers.back().t_last = std::max(markers.back().t_last, e->t);
        ++markers.back().n;
      } else {
        markers.push_back({e, e->t, 1});
      }
    }
  }
  for (const auto& m : markers) {
    const Event& e = *m.first;
    const double x = X(e.t);
    if (m.n > 1) {
      s += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" stroke=\"{3}\" stroke-opacity=\"0.25\"/>"
                       "<path d=\"M{4:.1f},{5} L{6:.1f},{5} L{0:.1f},{1} Z\" fill=\"{3}\"><title>{7} x{9} from {8:.2f} to {10:.2f} s"
                       "</title></path>\n",
                       x, T, H - B, e.color, x - 5, T - 9, x + 5, html_escape(e.label), e.t, m.n, m.t_last);
      continue;
    }
    s += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" stroke=\"{3}\" stroke-opacity=\"0.25\"/>"
                     "<path d=\"M{4:.1f},{5} L{6:.1f},{5} L{0:.1f},{1} Z\" fill=\"{3}\"><title>{7} at {8:.2f} s</title></path>\n",
                     x, T, H - B, e.color, x - 5, T - 9, x + 5, html_escape(e.label), e.t);
  }
  // Legend.
  double lx = L + 10;
  const double ly = T + 14;
  std::string legend;
  for (const auto& l : lines) {
    legend += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"{3}\" stroke-width=\"2\"{4}/>"
                          "<text x=\"{5}\" y=\"{6}\" font-size=\"12\">{7}</text>\n",
                          lx, ly, lx + 24, l.color, l.dash.empty() ? "" : " stroke-dasharray=\"" + l.dash + "\"",
                          lx + 30, ly + 4, html_escape(l.label));
    lx += 40 + 7.0 * static_cast<double>(l.label.size());
  }
  std::vector<std::pair<std::string, std::string>> kinds;
  for (const auto& e : events) {
    if (std::find_if(kinds.begin(), kinds.end(), [&](const auto& k) { return k.first == e.label; }) == kinds.end()) {
      kinds.emplace_back(e.label, e.color);
    }
  }
  for (const auto& [label, color] : kinds) {
    legend += fmt::format("<path d=\"M{0},{1} L{2},{1} L{3},{4} Z\" fill=\"{5}\"/><text x=\"{6}\" y=\"{7}\" "
                          "font-size=\"12\">{8}</text>\n",
                          lx, ly - 5, lx + 10, lx + 5, ly + 4, color, lx + 16, ly + 4, html_escape(label));
    lx += 26 + 7.0 * static_cast<double>(label.size());
  }
  s += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"20\" fill=\"white\" fill-opacity=\"0.85\"/>\n", L + 4,
                   ly - 11, std::min(lx - L - 4, W - L - R - 8));
  s += legend;
  s += "</svg>\n";
  return s;
}

/// The colour and dash of a method's line in every plot.
std::pair<std::string, std::string> method_style(Method m) {
  switch (m) {
    case Method::A: return {"#862e9c", "3,2"};
    case Method::B: return {"#5c940d", "6,2"};
    case Method::C: return {"#0b7285", "4,2,1,2"};
    case Method::D: return {"#a61e4d", "8,3"};
    case Method::E: return {"#c92a2a", "7,4"};
    case Method::F: return {"#e67700", "10,3,2,3"};
    case Method::Acc: return {"#1971c2", "2,3"};
    default: return {"#364fc7", ""};
  }
}

/// Everything one method gives per sample (an IMU-only report plots more than the angle).
struct FullSeries {
  std::vector<double> knee, vel, thigh_null, shank_null;
  std::vector<std::uint32_t> flags;
};

FullSeries run_full(const io::Trial& t, Method m, const KneeParams& kp, double rate, const RobustParams& rp) {
  AnyKneeEstimator<double> est(m, kp, rate, m == Method::Acc ? AccelOnlyParams{0.0, 2} : AccelOnlyParams{}, rp);
  FullSeries s;
  const std::size_t n = t.size();
  for (auto* v : {&s.knee, &s.vel, &s.thigh_null, &s.shank_null}) v->resize(n);
  s.flags.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto o = est.update(t.sample(i));
    s.knee[i] = o.knee_deg;
    s.vel[i] = o.knee_vel_dps;
    s.thigh_null[i] = o.thigh.null_dps;
    s.shank_null[i] = o.shank.null_dps;
    s.flags[i] = o.flags;
  }
  return s;
}

/// Flags over time: one row per (method, segment, flag) that is ever set, drawn as the intervals
/// where it is set; intervals closer than a pixel are one, so the size follows the width, not the
/// length of the trial.
std::string svg_flags(const std::vector<double>& t, const std::vector<std::pair<Method, const FullSeries*>>& runs,
                      const std::string& title) {
  struct Bit {
    std::uint32_t bit;
    const char* name;
  };
  static constexpr Bit kBits[] = {{kInitialising, "initialising"}, {kNullUpdated, "null updated"},
                                  {kResetApplied, "reset"},        {kInputNonFinite, "non-finite input"},
                                  {kTimeGap, "time gap"},          {kTimeNonIncreasing, "time not increasing"},
                                  {kGyroSaturated, "gyro saturated"}, {kAccelSaturated, "accel saturated"},
                                  {kUncertain, "uncertain"},       {kAtRest, "at rest"},
                                  {kInitInMotion, "init in motion"}};
  struct RowSpec {
    std::string label, color;
    const FullSeries* s;
    std::uint32_t mask;
  };
  std::vector<RowSpec> rows;
  for (const auto& [m, s] : runs) {
    std::uint32_t seen = 0;
    for (std::uint32_t f : s->flags) seen |= f;
    for (int seg = 0; seg < 2; ++seg) {
      for (const auto& b : kBits) {
        const std::uint32_t mask = seg == 0 ? b.bit : b.bit << kShankShift;
        if ((seen & mask) == 0) continue;
        rows.push_back({fmt::format("{} {} {}", method_info(m).name, seg == 0 ? "thigh" : "shank", b.name),
                        method_style(m).first, s, mask});
      }
    }
  }
  constexpr double W = 1000, L = 190, R = 20, T = 30, B = 34, RowH = 14;
  const double H = T + B + RowH * static_cast<double>(std::max<std::size_t>(rows.size(), 1));
  const double x0 = t.front();
  double x1 = t.back();
  if (!(x1 > x0)) x1 = x0 + 1;
  auto X = [&](double x) { return L + (x - x0) / (x1 - x0) * (W - L - R); };
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {} {}\" width=\"100%\" role=\"img\" "
      "aria-label=\"{}\">\n<rect x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"white\"/>\n"
      "<text x=\"{}\" y=\"20\" font-size=\"15\" font-weight=\"bold\">{}</text>\n",
      W, H, html_escape(title), W, H, L, html_escape(title));
  const double xs = nice_step(x1 - x0, 10);
  for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-9; x += xs) {
    s += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" stroke=\"#e3e3e3\"/>"
                     "<text x=\"{0:.1f}\" y=\"{3}\" font-size=\"12\" text-anchor=\"middle\">{4:g}</text>\n",
                     X(x), T, H - B, H - B + 16, std::abs(x) < 1e-12 ? 0.0 : x);
  }
  if (rows.empty()) {
    s += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"12\">no flag set</text>\n", L, T + 11);
  }
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const double y = T + RowH * static_cast<double>(r);
    s += fmt::format("<text x=\"{}\" y=\"{:.1f}\" font-size=\"11\" text-anchor=\"end\">{}</text>\n", L - 6,
                     y + 10.5, html_escape(rows[r].label));
    const auto& f = rows[r].s->flags;
    double run_b = -1, run_e = -1;
    std::string path;
    auto flush = [&] {
      if (run_b < 0) return;
      path += fmt::format("M{:.1f},{:.1f}h{:.1f}v{}h{:.1f}Z", run_b, y + 2, std::max(run_e - run_b, 1.0), RowH - 4,
                          -std::max(run_e - run_b, 1.0));
      run_b = run_e = -1;
    };
    for (std::size_t i = 0; i < f.size(); ++i) {
      if ((f[i] & rows[r].mask) == 0) continue;
      const double xa = X(t[i]), xb = X(i + 1 < t.size() ? t[i + 1] : t[i]);
      if (run_b >= 0 && xa - run_e < 1.0) {
        run_e = std::max(run_e, xb);
      } else {
        flush();
        run_b = xa;
        run_e = xb;
      }
    }
    flush();
    if (!path.empty()) s += fmt::format("<path d=\"{}\" fill=\"{}\" fill-opacity=\"0.8\"/>\n", path, rows[r].color);
  }
  s += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#444\"/>\n", L, T,
                   W - L - R, H - T - B);
  s += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"12\" text-anchor=\"middle\">time (s)</text>\n",
                   (L + W - R) / 2, H - 4);
  s += "</svg>\n";
  return s;
}

/// The events of a run: auto-nulls after the initialisation and auto-resets, in the method's colour.
void method_events(const std::vector<double>& t, Method m, const FullSeries& s, std::vector<Event>& nulls,
                   std::vector<Event>& resets) {
  const std::uint32_t null_bits = kNullUpdated | (kNullUpdated << kShankShift);
  const std::uint32_t reset_bits = kResetApplied | (kResetApplied << kShankShift);
  const std::uint32_t init_bits = kInitialising | (kInitialising << kShankShift);
  const std::string name(method_info(m).name);
  for (std::size_t k = 0; k < t.size(); ++k) {
    if ((s.flags[k] & null_bits) != 0 && (s.flags[k] & init_bits) == 0) {
      nulls.push_back({t[k], method_style(m).first, "auto-null (" + name + ")"});
    }
    if ((s.flags[k] & reset_bits) != 0) resets.push_back({t[k], method_style(m).first, "auto-reset (" + name + ")"});
  }
}

/// One trial's figures without a reference (IMU-only): angle, velocity, nulls, flags; or, with a
/// reference and --methods, the angle and each method's difference from the reference.
std::string figures_for(const io::Trial& t, const std::vector<Method>& plotted, const KneeParams& kp, double rate,
                        const RobustParams& rp, Convention conv) {
  const std::size_t n = t.size();
  std::vector<FullSeries> runs;
  for (Method m : plotted) {
    runs.push_back(run_full(t, m, kp, rate, m == Method::Robust ? rp : RobustParams{}));
    for (auto& v : runs.back().knee) v = convert_angle(conv, v);
    for (auto& v : runs.back().vel) v = convert_rate(conv, v);
  }
  std::vector<Event> nulls, resets;
  for (std::size_t j = 0; j < plotted.size(); ++j) method_events(t.t_s, plotted[j], runs[j], nulls, resets);
  const std::string angle_name = conv == Convention::kIncluded ? "included knee angle (deg)" : "knee flexion (deg)";
  std::string fig = "<h2>" + html_escape(t.path) + "</h2>\n";
  fig += fmt::format("<p class=\"note\">{} samples at {:.4g} Hz, {:.2f} s; {} auto-null and {} auto-reset event(s){}</p>\n",
                     n, rate, t.t_s.back() - t.t_s.front(), nulls.size(), resets.size(),
                     t.has_reference() ? "" : "; no reference (IMU only): no error panels");
  std::vector<Line> angle, vel, nul;
  std::vector<double> ref;
  if (t.has_reference()) {
    ref.resize(n);
    for (std::size_t k = 0; k < n; ++k) ref[k] = convert_angle(conv, t.ref_knee_deg[k]);
    angle.push_back({"reference", "#000000", "", &ref});
  }
  for (std::size_t j = 0; j < plotted.size(); ++j) {
    const auto [color, dash] = method_style(plotted[j]);
    const std::string name(method_info(plotted[j]).name);
    angle.push_back({name, color, dash, &runs[j].knee});
    vel.push_back({name, color, dash, &runs[j].vel});
    if (plotted[j] != Method::Acc) {
      nul.push_back({name + " thigh", color, "", &runs[j].thigh_null});
      nul.push_back({name + " shank", color, "4,3", &runs[j].shank_null});
    }
  }
  fig += "<figure>" + svg_plot(t.t_s, angle, nulls, "(A) knee angle", angle_name) +
         "<figcaption>(A) Knee angle of each method; triangles mark auto-nulls (several close together are one "
         "triangle, its title gives their number and span).</figcaption></figure>\n";
  if (t.has_reference()) {
    std::vector<std::vector<double>> diff(plotted.size(), std::vector<double>(n));
    std::vector<Line> d;
    for (std::size_t j = 0; j < plotted.size(); ++j) {
      for (std::size_t k = 0; k < n; ++k) diff[j][k] = runs[j].knee[k] - ref[k];
      const auto [color, dash] = method_style(plotted[j]);
      d.push_back({std::string(method_info(plotted[j]).name) + " - ref", color, dash, &diff[j]});
    }
    fig += "<figure>" + svg_plot(t.t_s, d, resets, "(B) difference from the reference", "difference (deg)") +
           "<figcaption>(B) Difference from the reference; triangles mark the auto-resets.</figcaption></figure>\n";
    return fig;
  }
  fig += "<figure>" + svg_plot(t.t_s, vel, resets, "(B) knee angular velocity", "deg/s") +
         "<figcaption>(B) Knee angular velocity; triangles mark auto-resets.</figcaption></figure>\n";
  if (!nul.empty()) {
    fig += "<figure>" + svg_plot(t.t_s, nul, {}, "(C) gyro nulls", "null (deg/s)") +
           "<figcaption>(C) Gyro null of each segment (thigh solid, shank dashed).</figcaption></figure>\n";
  }
  std::vector<std::pair<Method, const FullSeries*>> fr;
  for (std::size_t j = 0; j < plotted.size(); ++j) fr.emplace_back(plotted[j], &runs[j]);
  fig += "<figure>" + svg_flags(t.t_s, fr, "(D) rest and flags") +
         "<figcaption>(D) Where each flag is set, per method and segment (docs/conventions.md).</figcaption>"
         "</figure>\n";
  return fig;
}

constexpr const char* kStyle = R"(body{font-family:sans-serif;margin:24px;max-width:1100px;color:#222}
h1{font-size:22px}h2{font-size:18px;margin-top:32px;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:12px 0;font-size:13px}caption{text-align:left;font-weight:bold;padding:4px 0}
th,td{border:1px solid #ccc;padding:3px 8px}td{text-align:right;font-variant-numeric:tabular-nums}
thead th{background:#f2f2f2}.note{font-size:12px;color:#555;margin:2px 0}figure{margin:8px 0}
figcaption{font-size:12px;color:#555})";

}  // namespace

void run_report(const ReportOptions& o) {
  const Convention conv = parse_convention(o.convention);
  if (o.output == "-") throw Error{kUsage, "report: -o must name an .html file"};
  const EvalParams s = eval_params(parse_methods(o.methods), parse_cutoffs(o.cutoffs), o.params);
  // Trials without a reference (IMU only) are plotted without error panels and left out of the tables.
  const TrialSet trial_set = guarded_trials(o, o.trials, false, {{o.output, "-o"}});
  const auto& paths = trial_set.paths;
  const io::TrialOptions& topts = trial_set.options;
  std::vector<TrialResult> results(paths.size());
  std::vector<char> has_ref(paths.size(), 0);
  std::vector<std::vector<std::string>> warnings(paths.size());
  std::vector<std::string> figures(paths.size());
  parallel_for(paths.size(), o.jobs, true, [&](std::size_t i) {
    io::Trial t = io::load_trial(paths[i], topts);
    prepare_six_axis_trial(t, o.params);  // 6-axis: the hinge-plane projections
    has_ref[i] = t.has_reference() ? 1 : 0;
    if (t.has_reference()) results[i] = evaluate_trial(eval_trial(t, s, o.params), s);
    warnings[i] = io::describe(t.stats, topts);
    if (static_cast<int>(i) >= o.max_plots) return;
    const double rate = trial_rate(t, o.params);
    const KneeParams kp = o.params.knee_params(t.thigh_previous_null_dps, t.shank_previous_null_dps, rate);
    if (!t.has_reference() || o.methods_given) {
      // --methods chooses the plotted methods; IMU only, without it: F and robust.
      const std::vector<Method> plotted = o.methods_given ? s.methods : std::vector<Method>{Method::F, Method::Robust};
      const bool robust = std::find(plotted.begin(), plotted.end(), Method::Robust) != plotted.end();
      figures[i] = figures_for(t, plotted, kp, rate, robust ? o.params.robust_params(rate) : RobustParams{}, conv);
      return;
    }
    const EvalTrial view = trial_view(t, rate);
    const KneeSeries e = run_method(view, Method::E, kp, rate);
    const KneeSeries f = run_method(view, Method::F, kp, rate);
    const KneeSeries a = run_method(view, Method::Acc, kp, rate, AccelOnlyParams{0.0, 2});
    const std::size_t n = t.size();
    std::vector<double> ref(n), acc(n), me(n), mf(n), da(n), de(n), df(n);
    for (std::size_t k = 0; k < n; ++k) {
      ref[k] = convert_angle(conv, t.ref_knee_deg[k]);
      acc[k] = convert_angle(conv, a.knee_deg[k]);
      me[k] = convert_angle(conv, e.knee_deg[k]);
      mf[k] = convert_angle(conv, f.knee_deg[k]);
      da[k] = acc[k] - ref[k];
      de[k] = me[k] - ref[k];
      df[k] = mf[k] - ref[k];
    }
    std::vector<Event> nulls, resets;
    const std::uint32_t null_bits = kNullUpdated | (kNullUpdated << kShankShift);
    const std::uint32_t reset_bits = kResetApplied | (kResetApplied << kShankShift);
    for (std::size_t k = 0; k < n; ++k) {
      // Initialisation ends with a null too; only the auto-nulls after it are events.
      if ((f.flags[k] & null_bits) != 0 && (f.flags[k] & (kInitialising | (kInitialising << kShankShift))) == 0) {
        nulls.push_back({t.t_s[k], "#2b8a3e", "auto-null (F)"});
      }
      if ((e.flags[k] & reset_bits) != 0) resets.push_back({t.t_s[k], "#c92a2a", "auto-reset (E)"});
      if ((f.flags[k] & reset_bits) != 0) resets.push_back({t.t_s[k], "#e67700", "auto-reset (F)"});
    }
    const std::string angle_name = conv == Convention::kIncluded ? "included knee angle (deg)" : "knee flexion (deg)";
    std::string fig = "<h2>" + html_escape(t.path) + "</h2>\n";
    fig += fmt::format("<p class=\"note\">{} samples at {:.4g} Hz, {:.2f} s; {} auto-null and {} auto-reset event(s)</p>\n",
                       n, rate, t.t_s.back() - t.t_s.front(), nulls.size(), resets.size());
    std::vector<Event> ev_a = nulls;
    fig += "<figure>" +
           svg_plot(t.t_s,
                    {{"reference", "#000000", "", &ref}, {"accelerometer", "#1971c2", "2,3", &acc},
                     {"method E", "#c92a2a", "7,4", &me}, {"method F", "#e67700", "10,3,2,3", &mf}},
                    ev_a, "(A) knee angle", angle_name) +
           "<figcaption>(A) Reference (solid), accelerometer, methods E and F; triangles mark method F's "
           "auto-nulls.</figcaption></figure>\n";
    fig += "<figure>" +
           svg_plot(t.t_s,
                    {{"accelerometer - ref", "#1971c2", "2,3", &da}, {"E - ref", "#c92a2a", "7,4", &de},
                     {"F - ref", "#e67700", "10,3,2,3", &df}},
                    resets, "(B) difference from the reference", "difference (deg)") +
           "<figcaption>(B) Difference from the reference; triangles mark the auto-resets of methods E and F."
           "</figcaption></figure>\n";
    figures[i] = std::move(fig);
  });
  for (const auto& ws : warnings) {
    for (const auto& w : ws) warn(w);
  }
  // Tables over the trials with a reference (sorted, as eval prints them); figures in input order.
  std::vector<TrialResult> sorted;
  for (std::size_t i = 0; i < results.size(); ++i) {
    if (has_ref[i]) sorted.push_back(results[i]);
  }
  const std::size_t imu_only = results.size() - sorted.size();
  sort_results(sorted);
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
                     html_escape(o.title) + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n";
  html += "<h1>" + html_escape(o.title) + "</h1>\n";
  html += fmt::format("<p>{} trial(s). Knee angle as {}; methods of Williamson &amp; Andrews (2001): null A/D previous "
                      "day, B/E start of trial, C/F auto (eqs. 6-7); integrator reset D/E/F auto (eqs. 8-9).</p>\n",
                      results.size(), conv == Convention::kIncluded ? "the included angle (180 - flexion)" : "flexion");
  if (imu_only > 0) {
    html += fmt::format("<p class=\"note\">{} of {} trial(s) have no reference (ref_knee_deg): plotted without error "
                        "panels and left out of the tables.</p>\n",
                        imu_only, results.size());
  }
  if (!sorted.empty()) {
    for (const auto& t : summary_tables(sorted, o.alpha, parse_p_adjust(o.p_adjust))) html += render_table_html(t);
  }
  for (const auto& f : figures) html += f;
  if (static_cast<int>(paths.size()) > o.max_plots) {
    html += fmt::format("<p class=\"note\">Plots of the first {} of {} trials (--max-plots).</p>\n", o.max_plots,
                        paths.size());
  }
  html += "</body>\n</html>\n";
  io::write_file_atomically(o.output, html);
  fmt::print(stderr, "gyrogonio: wrote {}\n", o.output);
}

void setup_report(CLI::App& app) {
  Command<ReportOptions> cmd(app, "report", "One self-contained HTML file: the eval tables and per-trial plots (Figs 4-6)");
  CLI::App* sub = cmd.app();
  ReportOptions* o = &cmd.options();
  sub->add_option("trials", o->trials,
                  "Trial files, directories or globs; those without ref_knee_deg (IMU only) are plotted without "
                  "error panels: angle, velocity, nulls, rest and flags")
      ->required();
  sub->add_option("-o,--output", o->output, "HTML file to write (atomically)")->capture_default_str();
  sub->add_option("--methods", o->methods,
                  "Methods in the tables; given, also the plotted methods (robust included). Not given: plots of "
                  "E, F and acc (with a reference) or F and robust (IMU only)")
      ->delimiter(',')->capture_default_str();
  sub->add_option("--cutoffs", o->cutoffs, "Accelerometer / goniometer cut-offs in the tables")->delimiter(',')->capture_default_str();
  sub->add_option("--convention", o->convention, "Plot flexion or the included angle (180 - flexion)")
      ->check(CLI::IsMember({"flexion", "included"}))->capture_default_str();
  sub->add_option("--title", o->title, "Page title")->capture_default_str();
  sub->add_option("--max-plots", o->max_plots, "Plot at most this many trials")->capture_default_str();
  sub->add_option("--alpha", o->alpha, "Significance level of the paired t-tests")->capture_default_str();
  sub->add_option("--p-adjust", o->p_adjust, "Paired t-tests: none (the paper's) or holm (as in eval)")
      ->check(CLI::IsMember({"none", "holm"}))->capture_default_str();
  sub->add_option("-j,--jobs", o->jobs, "Trials processed in parallel (0 = all cores)")->capture_default_str();
  cmd.add_common();
  cmd.run([sub](ReportOptions& r) {
    r.methods_given = sub->count("--methods") > 0;
    run_report(r);
  });
}

static const Registrar reg{60, setup_report};

}  // namespace gyrogonio::cli
