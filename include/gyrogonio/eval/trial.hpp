// SPDX-License-Identifier: MIT
#pragma once
/// @file eval/trial.hpp
/// One trial's evaluation as in Williamson & Andrews 2001, from its series in memory: every method,
/// the accelerometer alone and the goniometer at each cut-off, scored by their RMS differences from
/// the processed reference (section 3.1), from the raw goniometer and, for simulated trials, from
/// the truth (Tables 1–4, one trial's row). Many trials at once run methods A–F in lock-step
/// (batch.hpp) with the same results, bit for bit in the default build.
///
/// Batch code: it allocates and throws std::invalid_argument (naming the trial) for bad input.
#include "gyrogonio/batch.hpp"
#include "gyrogonio/eval/stats.hpp"
#include "gyrogonio/methods.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <exception>
#include <functional>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace gyrogonio {

/// One method's output over a whole trial.
struct KneeSeries {
  std::vector<double> knee_deg, knee_vel_dps;
  std::vector<std::uint32_t> flags;
};

/// A trial in memory: views on its series (the caller keeps them alive while it is evaluated) and
/// what differs from trial to trial. Every non-empty series is as long as t_s.
struct EvalTrial {
  std::string_view name;  ///< TrialResult::trial, and the start of every error message
  std::span<const double> t_s;
  std::span<const ClusterSample<double>> thigh, shank;
  std::span<const double> ref_knee_deg;  ///< the goniometer (the reference); NaN = a drop-out
  std::span<const double> true_knee_deg, true_knee_vel_dps;  ///< simulated trials' truth; empty when none
  /// Rows, ascending, before which the estimators are reset (an .lcmlog's REINIT); empty for most trials.
  std::span<const std::size_t> restarts;
  double rate_hz{detail::kNaN};  ///< nominal rate the estimators are sized for (typically 1 / median dt)
  /// Methods A and D: this trial's previous-day nulls; unset = EvalParams::knee's.
  std::optional<double> thigh_previous_null_dps{}, shank_previous_null_dps{};
  /// Method robust run by the caller instead of the planar RobustKneeEstimator (the tools' 6-axis
  /// knee); empty = the library's.
  std::function<KneeSeries()> robust_series{};

  /// Sample i as the estimators take it (KneeSample, sample.hpp).
  KneeSample<double> sample(std::size_t i) const noexcept { return {t_s[i], thigh[i], shank[i]}; }
};

/// The reference processing of section 3.1 (process_reference).
struct ReferenceParams {
  double cutoff_hz{2.5};  ///< zero-phase Butterworth cut-off. Default 2.5 Hz (the paper's)
  int order{2};           ///< its order. Default 2
  VelocityDiff velocity{VelocityDiff::kBackward};  ///< eq. (10)'s backward difference (the paper's) or central
};

/// What is computed for every trial.
struct EvalParams {
  /// The rows, in this order; Method::Acc stands for the accelerometer alone at every cut-off, after
  /// the methods.
  std::vector<Method> methods;
  /// The cut-offs (Hz) of the accelerometer and goniometer rows (2nd-order causal Butterworth); 0 =
  /// unfiltered. Each must be below half of every trial's rate.
  std::vector<double> cutoffs_hz;
  KneeParams knee{};      ///< methods A–F and acc (validated at each trial's rate)
  RobustParams robust{};  ///< method robust
  ReferenceParams reference{};
};

/// The metrics of one row (a method, the accelerometer at a cut-off, or the goniometer at a cut-off)
/// on one trial. NaN when not available (e.g. no truth).
struct RowResult {
  std::string row;         ///< "A".."F", "robust", "acc" / "acc@10" (cut-off in Hz), "gonio" / "gonio@10"
  double angle_ref{NAN};   ///< RMS angle error vs the processed reference, deg
  double vel_ref{NAN};     ///< RMS velocity error vs its difference (eq. 10), deg/s
  double angle_raw{NAN};   ///< vs the unfiltered reference
  double vel_raw{NAN};
  double angle_true{NAN};  ///< vs true_knee_deg (simulated trials)
  double vel_true{NAN};
};
inline constexpr int kMetricCount = 6;
inline constexpr const char* kMetricNames[kMetricCount] = {"angle_ref", "vel_ref", "angle_raw",
                                                           "vel_raw", "angle_true", "vel_true"};
/// RowResult's metric k (kMetricNames order); NaN for k out of range.
inline double metric(const RowResult& r, int k) noexcept {
  switch (k) {
    case 0: return r.angle_ref;
    case 1: return r.vel_ref;
    case 2: return r.angle_raw;
    case 3: return r.vel_raw;
    case 4: return r.angle_true;
    case 5: return r.vel_true;
    default: return NAN;
  }
}
inline void set_metric(RowResult& r, int k, double v) noexcept {
  switch (k) {
    case 0: r.angle_ref = v; break;
    case 1: r.vel_ref = v; break;
    case 2: r.angle_raw = v; break;
    case 3: r.vel_raw = v; break;
    case 4: r.angle_true = v; break;
    case 5: r.vel_true = v; break;
    default: break;
  }
}

/// One trial's figures.
struct TrialResult {
  std::string trial;  ///< EvalTrial::name
  std::size_t samples{0};
  double rate_hz{NAN};  ///< EvalTrial::rate_hz to 9 significant digits (100.00000000000213 is 100 Hz)
  double duration_s{NAN};
  std::vector<RowResult> rows;
  double ref_cutoff_hz{2.5};  ///< the reference filter it was scored against
  int ref_order{2};
  bool central_velocity{false};  ///< reference velocities by the central difference
};

/// Row key of the accelerometer / goniometer at a cut-off: "acc" unfiltered, "acc@10" (the cut-off's
/// shortest round-trip decimal).
inline std::string row_key(std::string_view base, double cutoff_hz) {
  std::string k(base);
  if (cutoff_hz == 0.0) return k;
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, cutoff_hz);
  return k.append("@").append(buf, r.ptr);
}
/// Splits a key into its base ("acc", "gonio", or a method) and cut-off (0 when none or unreadable).
inline std::pair<std::string, double> split_row_key(std::string_view key) {
  const auto at = key.find('@');
  if (at == std::string_view::npos) return {std::string(key), 0.0};
  std::string_view c = key.substr(at + 1);
  double v = 0.0;
  if (c.empty()) {
    v = NAN;
  } else {
    if (c.front() == '+') c.remove_prefix(1);
    double parsed = 0.0;
    const auto r = std::from_chars(c.data(), c.data() + c.size(), parsed);
    if (r.ec == std::errc() && r.ptr == c.data() + c.size()) v = parsed;
  }
  return {std::string(key.substr(0, at)), v};
}

/// Method m over the whole trial on the scalar path, fed its samples in order (reset() at each of
/// t.restarts): AnyKneeEstimator<double>(m, p, rate_hz, acc, robust).
inline KneeSeries run_method(const EvalTrial& t, Method m, const KneeParams& p, double rate_hz,
                             const AccelOnlyParams& acc = {}, const RobustParams& robust = {}) {
  AnyKneeEstimator<double> est(m, p, rate_hz, acc, robust);
  KneeSeries s;
  const std::size_t n = t.t_s.size();
  s.knee_deg.resize(n);
  s.knee_vel_dps.resize(n);
  s.flags.resize(n);
  auto restart = t.restarts.begin();
  for (std::size_t i = 0; i < n; ++i) {
    if (restart != t.restarts.end() && *restart == i) {
      est.reset();
      ++restart;
    }
    const auto o = est.update(t.sample(i));
    s.knee_deg[i] = o.knee_deg;
    s.knee_vel_dps[i] = o.knee_vel_dps;
    s.flags[i] = o.flags;
  }
  return s;
}

/// EvalParams::knee with the trial's previous-day nulls, where it has them.
inline KneeParams trial_knee_params(const EvalTrial& t, const KneeParams& knee) {
  KneeParams p = knee;
  if (t.thigh_previous_null_dps) p.thigh.previous_null_dps = *t.thigh_previous_null_dps;
  if (t.shank_previous_null_dps) p.shank.previous_null_dps = *t.shank_previous_null_dps;
  return p;
}

namespace detail::eval {

[[noreturn]] inline void fail(const EvalTrial& t, const std::string& what) {
  throw std::invalid_argument(std::string(t.name).append(": ").append(what));
}

/// One trial part-way through its evaluation: what every row is measured against, and the rows so far.
struct Evaluation {
  const EvalTrial* t{nullptr};
  TrialResult res;
  KneeParams kp;
  Reference ref;
  std::vector<double> raw_vel;
};

inline void fill(const Evaluation& e, RowResult& r, std::span<const double> angle, std::span<const double> vel) {
  r.angle_ref = rms_difference(angle, e.ref.angle_deg);
  r.vel_ref = rms_difference(vel, e.ref.velocity_dps);
  r.angle_raw = rms_difference(angle, e.t->ref_knee_deg);
  r.vel_raw = rms_difference(vel, e.raw_vel);
  if (!e.t->true_knee_deg.empty()) {
    r.angle_true = rms_difference(angle, e.t->true_knee_deg);
    r.vel_true = rms_difference(vel, e.t->true_knee_vel_dps);
  }
}

/// The checks and the reference processing that come before any row.
inline Evaluation begin(const EvalTrial& t, const EvalParams& s) {
  const std::size_t n = t.t_s.size();
  if (n < 3) fail(t, "too few samples to evaluate (need at least 3)");
  auto sized = [n](std::size_t m, bool optional) { return m == n || (optional && m == 0); };
  if (!sized(t.thigh.size(), false) || !sized(t.shank.size(), false) || !sized(t.ref_knee_deg.size(), false) ||
      !sized(t.true_knee_deg.size(), true) || t.true_knee_vel_dps.size() != t.true_knee_deg.size()) {
    fail(t, "its series are not all as long as t_s");
  }
  if (!(std::isfinite(t.rate_hz) && t.rate_hz > 0.0)) fail(t, "rate_hz = " + detail::format_value(t.rate_hz) + " is not a sample rate");
  for (double c : s.cutoffs_hz) {
    if (!(c >= 0.0 && c < t.rate_hz / 2)) {
      fail(t, "cut-off " + detail::format_value(c) + " Hz is not in [0, " + detail::format_value(t.rate_hz / 2) +
                  ") Hz (below half the sample rate)");
    }
  }
  Evaluation e;
  e.t = &t;
  e.res.trial = std::string(t.name);
  e.res.samples = n;
  char buf[40];
  const auto r9 = std::to_chars(buf, buf + sizeof buf, t.rate_hz, std::chars_format::general, 9);
  std::from_chars(buf, r9.ptr, e.res.rate_hz);
  e.res.duration_s = t.t_s.back() - t.t_s.front();
  e.res.ref_cutoff_hz = s.reference.cutoff_hz;
  e.res.ref_order = s.reference.order;
  e.res.central_velocity = s.reference.velocity == VelocityDiff::kCentral;
  try {
    e.ref = process_reference(t.t_s, t.ref_knee_deg, s.reference.cutoff_hz, s.reference.order, s.reference.velocity);
  } catch (const std::invalid_argument& ex) {
    fail(t, std::string("reference processing: ") + ex.what());
  }
  e.raw_vel = difference_velocity(t.t_s, t.ref_knee_deg, s.reference.velocity);
  e.kp = trial_knee_params(t, s.knee);
  return e;
}

/// Method m (not Acc) on the scalar path.
inline KneeSeries run_scalar(const Evaluation& e, Method m, const EvalParams& s) {
  if (m == Method::Robust && e.t->robust_series) return e.t->robust_series();
  return run_method(*e.t, m, e.kp, e.t->rate_hz, {}, m == Method::Robust ? s.robust : RobustParams{});
}

inline void add_row(Evaluation& e, std::string row, std::span<const double> angle, std::span<const double> vel) {
  RowResult r;
  r.row = std::move(row);
  fill(e, r, angle, vel);
  e.res.rows.push_back(std::move(r));
}

inline void add_method_row(Evaluation& e, Method m, const KneeSeries& out) {
  add_row(e, std::string(method_name(m)), out.knee_deg, out.knee_vel_dps);
}

/// The rows after the methods': the accelerometer alone and the goniometer, at every cut-off.
inline TrialResult finish(Evaluation& e, const EvalParams& s) {
  const EvalTrial& t = *e.t;
  if (std::find(s.methods.begin(), s.methods.end(), Method::Acc) != s.methods.end()) {
    for (double c : s.cutoffs_hz) {
      const KneeSeries out = run_method(t, Method::Acc, e.kp, t.rate_hz, AccelOnlyParams{c, 2});
      add_row(e, row_key("acc", c), out.knee_deg, out.knee_vel_dps);
    }
  }
  // The goniometer itself, causally filtered at each cut-off (Table 2's "Gonio" rows); its velocity
  // by the reference's difference.
  for (double c : s.cutoffs_hz) {
    const auto angle = causal_lowpass(t.ref_knee_deg, 2, c, t.rate_hz);
    const auto vel = difference_velocity(t.t_s, angle, s.reference.velocity);
    add_row(e, row_key("gonio", c), angle, vel);
  }
  return std::move(e.res);
}

/// Method m (one of A–F) over every live trial, in lock-step: one estimate_batch call per nominal
/// rate, as the lanes share one rate and one parameter set (the trials' KneeParams differ only in
/// the stored nulls, which BatchTrial carries). `out[i]` receives trial i's angle and velocity.
inline void run_lanes(std::span<const std::optional<Evaluation>> ev, Method m, std::span<KneeSeries> out,
                      BatchStats* stats) {
  std::vector<bool> done(ev.size(), false);
  std::vector<BatchTrial<double>> trials;
  std::vector<BatchOutput<double>> outputs;
  for (std::size_t i = 0; i < ev.size(); ++i) {
    if (!ev[i] || done[i]) continue;
    const double rate = ev[i]->t->rate_hz;
    trials.clear();
    outputs.clear();
    for (std::size_t j = i; j < ev.size(); ++j) {
      if (!ev[j] || done[j] || ev[j]->t->rate_hz != rate) continue;
      done[j] = true;
      const Evaluation& e = *ev[j];
      const std::size_t n = e.t->t_s.size();
      out[j].knee_deg.resize(n);
      out[j].knee_vel_dps.resize(n);
      trials.push_back({e.t->t_s, e.t->thigh, e.t->shank, e.kp.thigh.previous_null_dps, e.kp.shank.previous_null_dps});
      outputs.push_back({.knee_deg = out[j].knee_deg, .knee_vel_dps = out[j].knee_vel_dps});
    }
    const BatchStats b = estimate_batch<double>(m, ev[i]->kp, rate, trials, outputs);
    if (stats != nullptr) {
      stats->lane_trials += b.lane_trials;
      stats->scalar_trials += b.scalar_trials;
      stats->lane_width = b.lane_width;
    }
  }
}

}  // namespace detail::eval

/// Evaluates one trial, every method on the scalar path: a row per method of s.methods (in order),
/// then, with Method::Acc among them, the accelerometer at each cut-off, then the goniometer at each.
/// @throws std::invalid_argument, its message starting with the trial's name: fewer than 3 samples,
///         series of different lengths, a rate that is not one, a cut-off not below half of it, a
///         reference that cannot be processed, parameters out of range at the trial's rate.
inline TrialResult evaluate_trial(const EvalTrial& t, const EvalParams& s) {
  detail::eval::Evaluation e = detail::eval::begin(t, s);
  for (Method m : s.methods) {
    if (m != Method::Acc) detail::eval::add_method_row(e, m, detail::eval::run_scalar(e, m, s));
  }
  return detail::eval::finish(e, s);
}

/// evaluate_trial for each of `trials`, with methods A–F run in lock-step over them
/// (estimate_batch, one call per method and nominal rate): the same results, bit for bit in the
/// default build, since each lane repeats the scalar path's operations and a trial that is not
/// clean (a gap, a non-finite value) is run on the scalar path inside it. Only one method's series
/// of these trials are held at a time. `results` and `errors` are as long as `trials`; a trial
/// whose evaluation throws leaves its result untouched and its exception (the one evaluate_trial
/// would throw) in `errors`. `stats`, when given, adds up the lanes' BatchStats.
inline void evaluate_trials(std::span<const EvalTrial> trials, const EvalParams& s, std::span<TrialResult> results,
                            std::span<std::exception_ptr> errors, BatchStats* stats = nullptr) {
  using detail::eval::Evaluation;
  if (results.size() != trials.size() || errors.size() != trials.size()) {
    throw std::invalid_argument("evaluate_trials: results and errors must be as long as trials");
  }
  // Each trial meets the same checks in the same order as in evaluate_trial, so its first failure
  // (and thus its exception) is the same; a failed trial drops out of the later steps.
  std::vector<std::optional<Evaluation>> ev(trials.size());
  auto guarded = [&](std::size_t i, auto&& step) {
    try {
      step();
    } catch (...) {
      errors[i] = std::current_exception();
      ev[i].reset();
    }
  };
  for (std::size_t i = 0; i < trials.size(); ++i) {
    guarded(i, [&] { ev[i].emplace(detail::eval::begin(trials[i], s)); });
  }
  std::vector<KneeSeries> series(trials.size());
  for (Method m : s.methods) {
    if (m == Method::Acc) continue;
    if (batch_lanes_support(m)) {
      detail::eval::run_lanes(ev, m, series, stats);
      for (std::size_t i = 0; i < trials.size(); ++i) {
        // The lanes know no restarts: a trial with some runs on the scalar path.
        if (ev[i] && !trials[i].restarts.empty()) guarded(i, [&] { series[i] = detail::eval::run_scalar(*ev[i], m, s); });
        if (ev[i]) detail::eval::add_method_row(*ev[i], m, series[i]);
      }
    } else {
      for (std::size_t i = 0; i < trials.size(); ++i) {
        if (ev[i]) guarded(i, [&] { detail::eval::add_method_row(*ev[i], m, detail::eval::run_scalar(*ev[i], m, s)); });
      }
    }
  }
  for (std::size_t i = 0; i < trials.size(); ++i) {
    if (ev[i]) guarded(i, [&] { results[i] = detail::eval::finish(*ev[i], s); });
  }
}

}  // namespace gyrogonio
