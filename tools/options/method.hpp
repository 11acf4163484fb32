// SPDX-License-Identifier: MIT
#pragma once
/// @file method.hpp
/// The estimator's options, the same words on every subcommand and on the bridge: the method
/// names (from the library's method table), the paper's parameters, robust's, the 6-axis constants,
/// method acc's filter, and the parsers of --methods and --cutoffs. resolve.hpp turns them into the
/// estimator's complete configuration.
#include "options/six_axis.hpp"

#include <gyrogonio/accel_only.hpp>
#include <gyrogonio/method_table.hpp>
#include <gyrogonio/params.hpp>
#include <gyrogonio/robust/params.hpp>

#include <CLI/CLI.hpp>

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace gyrogonio::options {

/// Method parameters (one set for both segments, the paper's defaults).
struct MethodOptions {
  SegmentParams seg{};
  std::string reset_rule{"cumulative"};
  double velocity_lowpass_hz{0.0};
  double thigh_previous_null_dps{std::numeric_limits<double>::quiet_NaN()};  ///< NaN: sidecar or 0
  double shank_previous_null_dps{std::numeric_limits<double>::quiet_NaN()};
  double sample_rate_hz{0.0};  ///< 0: 1 / median dt of the trial

  /// KneeParams for one trial, taking methods A/D's previous-day nulls from the options, then
  /// from the trial's sidecar, else 0. Validated at `rate_hz` (Error{kUsage} when out of range).
  KneeParams knee_params(std::optional<double> thigh_sidecar, std::optional<double> shank_sidecar,
                         double rate_hz) const;
  /// knee_params without the range checks (they need a rate); Error{kUsage} for a bad --reset-rule.
  KneeParams resolve_knee(std::optional<double> thigh_sidecar, std::optional<double> shank_sidecar) const;

  RobustParams robust{};          ///< --method robust (docs/robust.md)
  std::string robust_chain{"hip"};
  /// RobustParams validated at `rate_hz` (Error{kUsage} naming the parameter when out of range).
  RobustParams robust_params(double rate_hz) const;
  /// robust_params without the range checks; Error{kUsage} for a bad --robust-chain.
  RobustParams resolve_robust() const;

  AccelOnlyParams accel{};  ///< method acc's low-pass (add_accel_options)

  SixAxisOptions six{};  ///< 6-axis knee files (six_axis.hpp; its options are added by the commands that read them)
};
void add_method_options(CLI::App* app, MethodOptions& o);

/// The --help group of the paper's method parameters.
inline constexpr const char* kMethodGroup = "Method parameters (Williamson & Andrews 2001; the same for thigh and shank)";

/// Adds `-m,--method` (one of the method table's names; its help lists them with their summaries).
void add_method_choice(CLI::App* app, std::string& method);

/// Adds method acc's --accel-cutoff-hz and --accel-order (`estimate` and `bridge`; `eval` has --cutoffs), in
/// `group` when given.
void add_accel_options(CLI::App* app, AccelOnlyParams& o, const std::string& cutoff_help, const char* group = nullptr);

/// Parses a --methods list such as "A,B,E,F,acc" (library parse_method); Error{kUsage} on failure.
std::vector<Method> parse_methods(const std::vector<std::string>& names);

/// The --method help of every subcommand, from the method table: "A: null from a previous day, no
/// reset; B: ...; robust: ...".
std::string method_help(bool paper_only = false);
/// The lowest filter cut-off accepted anywhere (--cutoffs, --ref-cutoff-hz): a time constant of
/// 16 s. Below it a Butterworth's coefficients lose their precision in double (1e-10 Hz gave
/// columns of nothing and RMS values of 0).
inline constexpr double kMinCutoffHz = 0.01;
/// Parses --cutoffs "none,10,5": 0 stands for none (unfiltered). Error{kUsage} on failure.
std::vector<double> parse_cutoffs(const std::vector<std::string>& items);
std::string cutoff_label(double hz);  ///< "unfiltered" or "10 Hz"

}  // namespace gyrogonio::options
