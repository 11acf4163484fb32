// SPDX-License-Identifier: MIT
#pragma once
/// @file results.hpp
/// A loaded trial and a command's options as the library's evaluation takes them (eval/trial.hpp),
/// and the results' JSON-lines form for `eval --results` and `summarize`.
#include "cli/common.hpp"
#include "io/trial.hpp"

#include <gyrogonio/batch.hpp>
#include <gyrogonio/eval/trial.hpp>
#include <gyrogonio/methods.hpp>

#include <cmath>
#include <cstdint>
#include <exception>
#include <span>
#include <optional>
#include <string>
#include <vector>

namespace gyrogonio::cli {

/// The library's evaluation (gyrogonio/eval/trial.hpp) as eval, report and the Python module call it.
/// TrialResult, RowResult, metric(), kMetricNames, row_key() and split_row_key() are the library's.

/// The library's parameters from a command's: the knee and robust parameters as the options give
/// them (Error{kUsage} for a bad --reset-rule or --robust-chain; validated per trial by eval_trial).
EvalParams eval_params(std::vector<Method> methods, std::vector<double> cutoffs_hz, const MethodOptions& p,
                       ReferenceParams reference = {});

/// A loaded trial (prepare_six_axis_trial done) as the library evaluates it, after the checks eval
/// has always made first, in its order and with its messages: the rate (trial_rate), at least 3
/// samples (io::InputError), the knee parameters at that rate with its previous-day nulls
/// (MethodOptions::knee_params), the robust ones when `s` has the method, and every cut-off below
/// half the rate (Error{kUsage}). On a 6-axis trial -m robust is the 6-axis knee (six_axis_series).
/// The view holds references to `t` and `p`.
EvalTrial eval_trial(const io::Trial& t, const EvalParams& s, const MethodOptions& p);

/// eval_trial for each of `trials`, then the library's evaluate_trials over those it passed (methods A–F
/// in lock-step): `results` and `errors` as long as `trials`; a trial's first failure, eval_trial's or
/// the library's, is left in `errors` and its result untouched.
void evaluate_loaded(std::span<const io::Trial> trials, const EvalParams& s, const MethodOptions& p,
                     std::span<TrialResult> results, std::span<std::exception_ptr> errors);

/// The trial's series for the library at `rate_hz` (its previous-day nulls unset); no checks.
EvalTrial trial_view(const io::Trial& t, double rate_hz);

/// -m robust on a 6-axis trial (prepare_six_axis_trial done): the 6-axis knee, six_axis.hpp.
KneeSeries six_axis_series(const io::Trial& t, const MethodOptions& p, double rate_hz);

/// The nominal rate for a trial under these settings (option, else 1 / median dt).
double trial_rate(const io::Trial& t, const MethodOptions& p);

/// One JSON line (no trailing newline); numbers round-trip exactly; NaN is null.
std::string to_json_line(const TrialResult& r);
/// Reads a .jsonl file written by to_json_line; InputError with file:line:column when malformed.
std::vector<TrialResult> read_json_lines(const std::string& path);

/// JSON string literal with escapes.
std::string json_string(std::string_view s);
/// A number, or null for NaN/Inf.
std::string json_number(double v);

/// The warning for a trial shorter than the initialisation window (every sample of it is initialising, so
/// its RMS values score the initial estimate only), or nothing.
std::optional<std::string> short_trial_warning(const std::string& trial, double duration_s, double init_window_s);

}  // namespace gyrogonio::cli
