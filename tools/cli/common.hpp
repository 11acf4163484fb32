// SPDX-License-Identifier: MIT
#pragma once
/// @file common.hpp
/// What the subcommands share: input options (column map, units, axis maps, tilt offsets,
/// calibration), method parameters with the paper's defaults, --config files, error mapping onto
/// the exit codes, input expansion (directories, globs) and the printing convention.
#include "gyrogonio/registry.hpp"
#include "io/guard.hpp"
#include "io/trial.hpp"
#include "cli/six_axis.hpp"

#include <gyrogonio/knee.hpp>
#include <gyrogonio/methods.hpp>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <functional>
#include <string>
#include <vector>

namespace gyrogonio::cli {

/// How a CSV is read at the row and time level (every command that reads a CSV trial, `segment` too).
struct ReadingOptions {
  std::string delimiter{"auto"};
  bool units_row{false};
  std::string time_unit{"s"};
  std::string repeated_time{"drop"};
  /// Writes them into `t`; Error{kUsage} for a bad value.
  void apply(io::TrialOptions& t) const;
};
void add_reading_options(CLI::App* app, ReadingOptions& o);

/// Input options shared by every subcommand that reads trials.
struct InputOptions {
  ReadingOptions reading;
  std::vector<std::string> map;
  std::string accel_unit{"g"};
  std::string gyro_unit{"dps"};
  std::string thigh_axes{"x=ax,y=ay,z=gz"};
  std::string shank_axes{"x=ax,y=ay,z=gz"};
  double thigh_tilt_offset_deg{0.0};
  double shank_tilt_offset_deg{0.0};
  std::string calibration;
  double max_gap_s{0.25};

  /// Throws Error{kUsage} for a bad option, Error{kInputData}/Error{kIo} for a bad calibration file.
  io::TrialOptions to_trial_options(bool require_reference) const;
};
void add_input_options(CLI::App* app, InputOptions& o);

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

  SixAxisOptions six{};  ///< 6-axis knee files (cli/six_axis.hpp; its options are added by the commands that read them)
};
void add_method_options(CLI::App* app, MethodOptions& o);

enum class Convention { kFlexion, kIncluded };
Convention parse_convention(const std::string& s);
/// Knee angle as printed: flexion, or the paper's included angle 180° − flexion.
inline double convert_angle(Convention c, double flexion_deg) noexcept {
  return c == Convention::kIncluded ? 180.0 - flexion_deg : flexion_deg;
}
inline double convert_rate(Convention c, double flexion_dps) noexcept {
  return c == Convention::kIncluded ? -flexion_dps : flexion_dps;
}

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

/// Adds `--config FILE` to a subcommand: INI/TOML keys are option long names; values given on the
/// command line win. CLI11 reads config files only for the main app, so apply_config() does it.
void add_config_option(CLI::App* app, std::string& path);
void apply_config(CLI::App* app, const std::string& path);

/// Expands directories (recursively, trial files only: *.csv except *.nulls.csv, plus extensions
/// with a registered loader) and globs, sorted, duplicates removed. Error{kUsage} when empty.
std::vector<std::string> expand_inputs(const std::vector<std::string>& args);

/// Fills an io::FileGuard with every file the command reads and writes, then refuses (Error{kUsage})
/// an output that is one of the inputs, or two outputs that are one file (io/guard.hpp).
void apply_guard(const std::function<void(io::FileGuard&)>& fill);
/// Registers trials (after expand_inputs) and their `.nulls.csv` sidecars as inputs.
void guard_trials(io::FileGuard& g, const std::vector<std::string>& paths);
/// Registers --calibration and --config as inputs.
void guard_common(io::FileGuard& g, const InputOptions& in, const std::string& config);

/// Runs `fn`, mapping the I/O layer's and the library's exceptions onto Error with exit codes:
/// io::InputError → 3, io::IoError → 4, std::invalid_argument → 2. Also installs the signal
/// handlers that remove temporaries (io::install_cleanup_handlers: SIGINT/SIGTERM exit 130).
void run_guarded(const std::function<void()>& fn);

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

/// Prints "gyrogonio: warning: ..." lines to stderr.
void warn(const std::string& message);

/// Shortest round-trip decimal of a double ("nan", "inf" for non-finite).
std::string fmt_double(double v);

/// Appends v as printf("%.6f") would, byte for byte (fast path: the scaled value rounded to an
/// integer whenever the multiplication's rounding error cannot change the result).
void append_fixed6(fmt::memory_buffer& b, double v);
/// The same characters written at p (at most kFixed6MaxChars of them); returns their end.
inline constexpr std::size_t kFixed6MaxChars = 400;
char* write_fixed6(char* p, double v);

}  // namespace gyrogonio::cli
