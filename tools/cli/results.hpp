// SPDX-License-Identifier: MIT
#pragma once
/// @file results.hpp
/// Per-trial evaluation (RMS errors of every method against the reference, as in Williamson &
/// Andrews 2001), and its JSON-lines form for `eval --results` and `summarize`.
#include "cli/common.hpp"
#include "io/trial.hpp"

#include <gyrogonio/batch.hpp>
#include <gyrogonio/eval.hpp>
#include <gyrogonio/methods.hpp>

#include <cmath>
#include <cstdint>
#include <exception>
#include <span>
#include <optional>
#include <string>
#include <vector>

namespace gyrogonio::cli {

/// The metrics of one row (a method, the accelerometer at a cut-off, or the goniometer at a
/// cut-off) on one trial. NaN when not available (e.g. no truth columns).
struct RowResult {
  std::string row;         ///< "A".."F", "acc" / "acc@10" (cut-off in Hz), "gonio" / "gonio@10"
  double angle_ref{NAN};   ///< RMS angle error vs the processed reference (2nd-order 2.5 Hz zero-phase), deg
  double vel_ref{NAN};     ///< RMS velocity error vs its difference (eq. 10), deg/s
  double angle_raw{NAN};   ///< vs the unfiltered reference
  double vel_raw{NAN};
  double angle_true{NAN};  ///< vs true_knee_deg (simulated trials)
  double vel_true{NAN};
};
inline constexpr int kMetricCount = 6;
inline constexpr const char* kMetricNames[kMetricCount] = {"angle_ref", "vel_ref", "angle_raw",
                                                           "vel_raw", "angle_true", "vel_true"};
double metric(const RowResult& r, int k) noexcept;
void set_metric(RowResult& r, int k, double v) noexcept;

struct TrialResult {
  std::string trial;        ///< the path as given
  std::size_t samples{0};
  double rate_hz{NAN};
  double duration_s{NAN};
  std::vector<RowResult> rows;
  double ref_cutoff_hz{2.5};  ///< the reference filter it was scored against (in the JSON line when not 2.5 Hz, order 2)
  int ref_order{2};
  bool central_velocity{false};  ///< reference velocities by the central difference (eval --velocity-diff central)
  std::vector<std::string> warnings;  ///< not part of the JSON line
};

/// What eval computes for each trial.
struct EvalSettings {
  std::vector<Method> methods;
  std::vector<double> cutoffs;  ///< accelerometer and goniometer rows; 0 = unfiltered
  MethodOptions params;
  double ref_cutoff_hz{2.5};
  int ref_order{2};
  /// The references' velocity: eq. (10)'s backward difference (the paper's) or the central one.
  VelocityDiff velocity_diff{VelocityDiff::kBackward};
};

/// One method's output over a whole trial.
struct Series {
  std::vector<double> knee_deg, knee_vel_dps;
  std::vector<std::uint32_t> flags;
};
Series run_method(const io::Trial& t, Method m, const KneeParams& p, double rate_hz, const AccelOnlyParams& acc = {},
                  const RobustParams& robust = {});
/// -m robust on a 6-axis trial (prepare_six_axis_trial done): the 6-axis knee, six_axis.hpp.
Series six_axis_series(const io::Trial& t, const MethodOptions& p, double rate_hz);

/// The nominal rate for a trial under these settings (option, else 1 / median dt).
double trial_rate(const io::Trial& t, const MethodOptions& p);

/// Causal Butterworth low-pass of each finite run (steady state at the run's first sample), as a
/// real-time system would filter; NaN stays NaN. cutoff 0 returns x.
std::vector<double> causal_lowpass(std::span<const double> x, int order, double cutoff_hz, double rate_hz);

/// Evaluates one loaded trial (it must have a reference), every method on the scalar path.
TrialResult evaluate_trial(const io::Trial& t, const EvalSettings& s);

/// evaluate_trial for each of `trials`, with methods A–F run in lock-step over them
/// (gyrogonio::estimate_batch, one call per method and nominal rate; batch.hpp): the same results,
/// bit for bit in the default build, since each lane repeats the scalar path's operations and a
/// trial that is not clean (a gap, a non-finite value) is run on the scalar path inside it. Only
/// one method's series of these trials are held at a time. `results` and `errors` are as long as
/// `trials`; a trial whose evaluation throws leaves its result untouched and its exception (the one
/// evaluate_trial would throw) in `errors`. `stats`, when given, adds up the lanes' BatchStats.
void evaluate_trials(std::span<const io::Trial> trials, const EvalSettings& s, std::span<TrialResult> results,
                     std::span<std::exception_ptr> errors, BatchStats* stats = nullptr);

/// Row key for the accelerometer / goniometer at a cut-off.
std::string row_key(const std::string& base, double cutoff_hz);
/// Splits a key into its base ("acc", "gonio", or a method) and cut-off (0 when none).
std::pair<std::string, double> split_row_key(const std::string& key);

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
