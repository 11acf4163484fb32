// SPDX-License-Identifier: MIT
#pragma once
/// @file common.hpp
/// What the subcommands of tools/cli share beyond the options layer (tools/options, whose names
/// are brought in here): input expansion (directories, globs), the file guard, parallel loops and
/// the printing convention.
#include "gyrogonio/registry.hpp"
#include "io/guard.hpp"
#include "io/trial.hpp"
#include "cli/six_axis.hpp"
#include "options/command.hpp"
#include "options/config.hpp"
#include "options/error.hpp"
#include "options/guard.hpp"
#include "options/input.hpp"
#include "options/method.hpp"
#include "options/resolve.hpp"

#include <gyrogonio/knee.hpp>
#include <gyrogonio/methods.hpp>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <functional>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

namespace gyrogonio::cli {

using options::apply_guard;
using options::guard_common;
using options::guard_trials;
using options::warn;
using options::add_accel_options;
using options::add_config_option;
using options::add_input_options;
using options::add_method_choice;
using options::add_method_options;
using options::add_reading_options;
using options::apply_config;
using options::Command;
using options::CommonOptions;
using options::cutoff_label;
using options::EstimatorConfig;
using options::InputOptions;
using options::kMinCutoffHz;
using options::make_estimator;
using options::method_help;
using options::parse_cutoffs;
using options::parse_methods;
using options::ReadingOptions;
using options::resolve_estimator;
using options::run_guarded;
using options::SixAxis;

enum class Convention { kFlexion, kIncluded };
Convention parse_convention(const std::string& s);
/// Knee angle as printed: flexion, or the paper's included angle 180° − flexion.
inline double convert_angle(Convention c, double flexion_deg) noexcept {
  return c == Convention::kIncluded ? 180.0 - flexion_deg : flexion_deg;
}
inline double convert_rate(Convention c, double flexion_dps) noexcept {
  return c == Convention::kIncluded ? -flexion_dps : flexion_dps;
}

/// Expands directories (recursively, trial files only: *.csv except *.nulls.csv, plus extensions
/// with a registered loader) and globs, sorted, duplicates removed. Error{kUsage} when empty.
std::vector<std::string> expand_inputs(const std::vector<std::string>& args);

/// The trials of a many-trial command (eval, report, noise), ready to load: expanded (expand_inputs),
/// the reading options from the command's input and method options, and guarded (apply_guard): no
/// output in `outputs` (a file and the option that names it) is a trial, a sidecar, --calibration or
/// --config, and no two are one file.
struct TrialSet {
  std::vector<std::string> paths;
  io::TrialOptions options;
};
TrialSet guarded_trials(const options::CommonOptions& o, const std::vector<std::string>& trials,
                        bool require_reference,
                        std::initializer_list<std::pair<std::string, const char*>> outputs);

/// Calls fn(i) for every i in [0, n) on up to `jobs` threads (0 = hardware threads). Draws a
/// progress bar on stderr when `progress` is set, stderr is a terminal and n >= 8. When calls
/// throw, the exception of the lowest index is rethrown, so failures are deterministic too.
void parallel_for(std::size_t n, int jobs, bool progress, const std::function<void(std::size_t)>& fn);
/// As parallel_for, a range at a time: fn(b, e) for consecutive ranges [b, e) of up to `chunk`
/// indices, on up to `jobs` threads. The progress bar counts indices, not ranges; when calls
/// throw, the exception of the lowest range is rethrown.
void parallel_for_ranges(std::size_t n, std::size_t chunk, int jobs, bool progress,
                         const std::function<void(std::size_t, std::size_t)>& fn);
/// The threads parallel_for uses for `jobs` (0 = hardware threads).
std::size_t job_threads(int jobs);

/// Shortest round-trip decimal of a double ("nan", "inf" for non-finite).
std::string fmt_double(double v);

/// Appends v as printf("%.6f") would, byte for byte (fast path: the scaled value rounded to an
/// integer whenever the multiplication's rounding error cannot change the result).
void append_fixed6(fmt::memory_buffer& b, double v);
/// The same characters written at p (at most kFixed6MaxChars of them); returns their end.
inline constexpr std::size_t kFixed6MaxChars = 400;
char* write_fixed6(char* p, double v);

}  // namespace gyrogonio::cli
