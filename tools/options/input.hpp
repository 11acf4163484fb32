// SPDX-License-Identifier: MIT
#pragma once
/// @file input.hpp
/// How every subcommand reads its input, trial files (`estimate`, `eval`, ...) and raw LCM messages
/// (`bridge`, `replay`) alike: the CSV's delimiter, units row and time unit, the column map, units,
/// axis maps, tilt offsets and calibration, converted to io::TrialOptions in one place.
#include "io/trial.hpp"

#include <gyrogonio/params.hpp>

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace gyrogonio::options {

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

/// Input options shared by every subcommand that reads trials or raw messages.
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

  /// The complete io::TrialOptions: these options, and the input's limits from the method parameters
  /// (`limits`: --max-gap-s, --gyro-range-dps, --accel-range-g), which the reader warns against.
  /// Throws Error{kUsage} for a bad option, Error{kInputData}/Error{kIo} for a bad calibration file.
  io::TrialOptions to_trial_options(bool require_reference, const SegmentParams& limits) const;
};
/// Adds the input options; `with_map`: --map (a message has no columns: the bridge leaves it out).
void add_input_options(CLI::App* app, InputOptions& o, bool with_map = true);

}  // namespace gyrogonio::options
