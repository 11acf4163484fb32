// SPDX-License-Identifier: MIT
// gyrogonio eval: RMS errors of every method against the reference on many trials, the
// paper's summary tables, paired t-tests; optionally one JSON line per trial for `summarize`.
#include "cli/common.hpp"
#include "cli/results.hpp"
#include "cli/segment.hpp"
#include "cli/tables.hpp"
#include "io/output.hpp"

#include <fmt/format.h>

#include <exception>
#include <memory>

namespace gyrogonio::cli {

struct EvalOptions : CommonOptions {
  std::vector<std::string> trials;
  std::vector<std::string> methods{"A", "B", "C", "D", "E", "F", "acc"};
  std::vector<std::string> cutoffs{"none", "10", "5", "2.5", "1.5", "1"};
  std::string format{"text"};
  std::string output{"-"};
  std::string results;
  int jobs{1};
  double alpha{0.01};
  std::string p_adjust{"none"};
  double ref_cutoff_hz{2.5};
  int ref_order{2};
  std::string velocity_diff{"backward"};
  bool no_progress{false};
  bool no_batch{false};
  bool keep_going{false};
  bool segment{false};          ///< single-segment trials, scored against ref_up_* or ref_tilt_deg
};

namespace {
/// Trials per worker group on the batch path: a multiple of the lanes' width (batch_lane_width), at
/// most 8 (the width when wider; longest-first sorting within a group keeps the lanes' padding small),
/// fewer when there are too few trials to give every thread a group of that size.
std::size_t eval_group_size(std::size_t n, int jobs) {
  const std::size_t w = batch_lane_width();
  const std::size_t most = std::max<std::size_t>(8, w);
  const std::size_t share = (n + job_threads(jobs) - 1) / job_threads(jobs);
  return std::max<std::size_t>((std::min(share, most) + w - 1) / w * w, 1);
}

/// A trial shorter than the initialisation window has no estimated sample to score: every one is the
/// initial estimate. It is refused (exit 3; --keep-going reports it and scores the others), not
/// given an RMS of nothing. `estimate` still writes such a trial's rows, with a warning.
void refuse_short_trial(const io::Trial& t, double init_window_s) {
  const double duration = t.size() > 1 ? t.t_s.back() - t.t_s.front() : 0.0;
  if (!(duration < init_window_s)) return;
  throw io::InputError(t.path, 2, 1,
                       fmt::format("the trial lasts {:.6g} s, less than the initialisation window (--init-window-s "
                                   "{:g}): every sample is initialising, there is nothing to score",
                                   duration, init_window_s));
}
}  // namespace

void run_eval(const EvalOptions& o) {
  const Format format = parse_format(o.format);
  if (!(o.alpha > 0.0 && o.alpha < 1.0)) throw Error{kUsage, fmt::format("--alpha = {} must be in (0, 1)", o.alpha)};
  if (o.jobs < 0) throw Error{kUsage, "--jobs must be >= 0"};
  if (!(std::isfinite(o.ref_cutoff_hz) && o.ref_cutoff_hz >= kMinCutoffHz)) {
    throw Error{kUsage, fmt::format("--ref-cutoff-hz {} is out of range: at least {} Hz, below half the sample rate",
                                    o.ref_cutoff_hz, kMinCutoffHz)};
  }
  if (o.ref_order < 1 || o.ref_order > 8) {
    throw Error{kUsage, fmt::format("--ref-order {} is out of range: 1 to 8", o.ref_order)};
  }
  const EvalParams s = eval_params(parse_methods(o.methods), parse_cutoffs(o.cutoffs), o.params,
                                   {o.ref_cutoff_hz, o.ref_order,
                                    o.velocity_diff == "central" ? VelocityDiff::kCentral : VelocityDiff::kBackward});
  const PAdjust p_adjust = parse_p_adjust(o.p_adjust);
  const TrialSet trial_set = guarded_trials(o, o.trials, true, {{o.results, "--results"}, {o.output, "-o"}});
  const auto& paths = trial_set.paths;
  const io::TrialOptions& topts = trial_set.options;
  std::vector<TrialResult> results(paths.size());
  std::vector<std::vector<std::string>> warnings(paths.size());
  std::vector<std::exception_ptr> trial_errors(paths.size());
  if (o.no_batch) {
    parallel_for(paths.size(), o.jobs, !o.no_progress, [&](std::size_t i) {
      try {
        io::Trial t = io::load_trial(paths[i], topts);
        refuse_short_trial(t, o.params.seg.init_window_s);
        prepare_six_axis_trial(t, o.params);
        results[i] = evaluate_trial(eval_trial(t, s, o.params), s);
        warnings[i] = io::describe(t.stats, topts);
      } catch (...) {
        trial_errors[i] = std::current_exception();
      }
    });
  } else {
    // Each worker loads a group of trials (never more) and runs methods A-F over it in lock-step.
    // A failing trial keeps its own exception, so the one reported (the lowest index's) is the
    // same as on the scalar path.
    parallel_for_ranges(paths.size(), eval_group_size(paths.size(), o.jobs), o.jobs, !o.no_progress,
                        [&](std::size_t b, std::size_t e) {
      std::vector<std::exception_ptr> errors(e - b);
      std::vector<io::Trial> trials;
      std::vector<std::size_t> at;
      for (std::size_t i = b; i < e; ++i) {
        try {
          io::Trial t = io::load_trial(paths[i], topts);
          refuse_short_trial(t, o.params.seg.init_window_s);
          prepare_six_axis_trial(t, o.params);
          trials.push_back(std::move(t));
          at.push_back(i);
        } catch (...) {
          errors[i - b] = std::current_exception();
        }
      }
      std::vector<TrialResult> group(trials.size());
      std::vector<std::exception_ptr> failed(trials.size());
      evaluate_loaded(trials, s, o.params, group, failed);
      for (std::size_t k = 0; k < trials.size(); ++k) {
        if (failed[k]) {
          errors[at[k] - b] = failed[k];
        } else {
          results[at[k]] = std::move(group[k]);
          warnings[at[k]] = io::describe(trials[k].stats, topts);
        }
      }
      for (std::size_t i = b; i < e; ++i) trial_errors[i] = errors[i - b];
    });
  }
  // Without --keep-going the first failing trial (by index: the same for any --jobs) ends the
  // run before anything is written. With it, a trial whose data cannot be read or used (exit 3 or
  // 4 alone) is reported and left out; the others' tables and results are written, and the exit
  // code is still 3 so that a script sees the loss.
  std::vector<std::string> skipped;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    if (!trial_errors[i]) continue;
    if (!o.keep_going) std::rethrow_exception(trial_errors[i]);
    try {
      std::rethrow_exception(trial_errors[i]);
    } catch (const io::InputError& e) {
      skipped.push_back(e.what());
    } catch (const io::IoError& e) {
      skipped.push_back(e.what());
    }
  }
  for (std::size_t i = 0; i < paths.size(); ++i) {
    if (trial_errors[i]) continue;
    for (const auto& w : warnings[i]) warn(w);
  }
  if (!skipped.empty()) {
    std::vector<TrialResult> kept;
    for (std::size_t i = 0; i < paths.size(); ++i) {
      if (!trial_errors[i]) kept.push_back(std::move(results[i]));
    }
    results = std::move(kept);
    for (const auto& m : skipped) warn("skipped: " + m);
    if (results.empty()) throw Error{kInputData, fmt::format("--keep-going: all {} trials failed (above)", paths.size())};
  }
  sort_results(results);
  // Write the results file before the tables, so a failure to print still leaves it complete.
  if (!o.results.empty()) {
    std::string lines;
    for (const auto& r : results) lines += to_json_line(r) + "\n";
    io::write_file_atomically(o.results, lines);
  }
  io::write_file_atomically(o.output, render(results, o.alpha, format, p_adjust));
  if (!skipped.empty()) {
    throw Error{kInputData, fmt::format("--keep-going: {} of {} trials skipped (warnings above); the tables{} hold the "
                                        "other {}", skipped.size(), paths.size(), o.results.empty() ? "" : " and --results",
                                        results.size())};
  }
}

void add_eval_output_options(CLI::App* sub, std::string& format, std::string& output, double& alpha,
                             std::string& p_adjust) {
  sub->add_option("--p-adjust", p_adjust,
                  "Paired t-tests: none (the paper's) or holm (Holm's step-down over each column's comparisons "
                  "with its best, and over each metric's pairs); the footnotes say which")
      ->check(CLI::IsMember({"none", "holm"}))->capture_default_str();
  sub->add_option("--format", format, "Output format")
      ->check(CLI::IsMember({"text", "markdown", "csv", "json"}))->capture_default_str();
  sub->add_option("-o,--output", output, "Write the tables here (- = stdout; written atomically)")->capture_default_str();
  sub->add_option("--alpha", alpha, "Significance level of the paired t-tests marked in the tables")->capture_default_str();
}

void setup_eval(CLI::App& app) {
  Command<EvalOptions> cmd(app, "eval",
                           "RMS error of every method against the reference on many trials: the paper's Tables 1-4");
  CLI::App* sub = cmd.app();
  EvalOptions* o = &cmd.options();
  sub->add_option("trials", o->trials, "Trial files, directories (searched recursively for *.csv) or globs")
      ->required();
  sub->add_option("--methods", o->methods, "Methods to evaluate: A-F, acc (accelerometers only, at every cut-off), robust")
      ->delimiter(',')->capture_default_str();
  sub->add_option("--cutoffs", o->cutoffs,
                  "Cut-offs (Hz) of the accelerometer-only and goniometer rows (2nd-order Butterworth; none = unfiltered)")
      ->delimiter(',')->capture_default_str();
  add_eval_output_options(sub, o->format, o->output, o->alpha, o->p_adjust);
  sub->add_option("--results", o->results,
                  "Also write one JSON line of per-trial results here, for `gyrogonio summarize`");
  sub->add_option("-j,--jobs", o->jobs, "Trials processed in parallel (0 = all cores); output is identical for any N")
      ->capture_default_str();
  sub->add_flag("--keep-going", o->keep_going,
                "A trial that cannot be read or used is reported and skipped: the tables and --results of the others "
                "are written, and the exit code is 3");
  sub->add_flag("--no-progress", o->no_progress, "No progress bar (drawn only on a terminal, for 8+ trials)");
  sub->add_flag("--no-batch", o->no_batch,
                "Run methods A-F trial by trial on the scalar path instead of in lock-step over groups of trials "
                "(same output; for comparison)");
  sub->add_option("--ref-cutoff-hz", o->ref_cutoff_hz, "Reference processing: zero-phase Butterworth cut-off")
      ->capture_default_str();
  sub->add_option("--ref-order", o->ref_order, "Reference processing: its order")->capture_default_str();
  sub->add_option("--velocity-diff", o->velocity_diff,
                  "Reference velocity: backward (eq. 10, the paper's; half a sample late) or central "
                  "((a[k+1] - a[k-1]) / (t[k+1] - t[k-1]), offline); the estimators' own velocities are unchanged")
      ->check(CLI::IsMember({"backward", "central"}))->capture_default_str();
  cmd.add_common(SixAxis::kWithoutLead);  // --output-lead-s is the one of --segment below
  auto* methods_opt = sub->get_option("--methods");
  sub->add_flag("--segment", o->segment,
                "Single-segment trials (`gyrogonio segment` input) scored against ref_up_x,ref_up_y,ref_up_z "
                "(angle between the up vectors) or ref_tilt_deg; methods inclination, inclination-offline, robust "
                "(default: the first two for 6-axis files, robust for planar), with --tau-acc-s, --bias-motion-tau-s, "
                "--output-lead-s, --max-gap-s and the sensor ranges; RMS over rows with movement == 1 and over all rows")
      ->group("Single segment (docs/six-axis.md)");
  sub->add_option("--output-lead-s", o->params.six.incl.output_lead_s,
                  "--segment and 6-axis knee files: carry the inclination output this far ahead (the sensor's delay; "
                  "BROAD's IMU: 0.004)")
      ->capture_default_str()->group("Single segment (docs/six-axis.md)");
  cmd.run([methods_opt](EvalOptions& e) {
    if (!e.segment) return run_eval(e);
    SegmentEvalOptions so;
    so.trials = e.trials;
    if (methods_opt->count() > 0) so.methods = e.methods;
    so.format = e.format;
    so.output = e.output;
    so.sample_rate_hz = e.params.sample_rate_hz;
    so.incl = options::six_axis_inclination(e.params);  // the one resolve step: the lead, the gaps and ranges
    so.reading = e.in.reading;
    run_eval_segment(so);
  });
}

static const Registrar reg{30, setup_eval};

}  // namespace gyrogonio::cli
