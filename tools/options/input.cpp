// SPDX-License-Identifier: MIT
#include "options/input.hpp"

#include "options/error.hpp"

#include "io/calibration.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace gyrogonio::options {

void ReadingOptions::apply(io::TrialOptions& t) const {
  try {
    t.delimiter = io::parse_delimiter(delimiter);
    t.time_unit = io::parse_time_unit(time_unit);
    t.repeated_time = io::parse_repeated_time(repeated_time);
  } catch (const std::invalid_argument& e) {
    throw Error{kUsage, e.what()};
  }
  t.units_row = units_row ? io::UnitsRow::kSkip : io::UnitsRow::kAuto;
}

void add_reading_options(CLI::App* app, ReadingOptions& o) {
  const char* g = "Input";
  app->add_option("--delimiter", o.delimiter,
                  "Field separator: auto (the most frequent of , ; tab in the header line), ',', ';' or tab")
      ->check(CLI::IsMember({"auto", ",", ";", "tab", "comma", "semicolon"}))->capture_default_str()->group(g);
  app->add_flag("--units-row", o.units_row,
                "The row under the header holds units (s, m/s^2, ...): skip it. Without this flag such a row is "
                "still skipped, with a warning, when none of its cells is a number")
      ->group(g);
  app->add_option("--time-unit", o.time_unit, "Unit of the time column: s, ms or us")
      ->check(CLI::IsMember({"s", "ms", "us"}))->capture_default_str()->group(g);
  app->add_option("--repeated-time", o.repeated_time,
                  "A row whose time equals the previous row's: drop it (one warning counts them) or error")
      ->check(CLI::IsMember({"drop", "error"}))->capture_default_str()->group(g);
}

io::TrialOptions InputOptions::to_trial_options(bool require_reference, const SegmentParams& limits) const {
  io::TrialOptions t;
  reading.apply(t);
  try {
    t.column_map = io::parse_column_map(map);
    t.accel_unit = io::parse_accel_unit(accel_unit);
    t.gyro_unit = io::parse_gyro_unit(gyro_unit);
  } catch (const std::invalid_argument& e) {
    throw Error{kUsage, e.what()};
  }
  // Each map is read both ways, planar and 6-axis; one that is neither is a usage error now, one
  // that suits only one kind of file is refused when a file of the other kind is read (trial.cpp).
  auto maps = [](const std::string& text, const char* flag, AxisMap& planar, AxisMap3& six, std::string& planar_error,
                 std::string& six_error) {
    try {
      planar = AxisMap::parse(text);
    } catch (const std::invalid_argument& e) {
      planar_error = fmt::format("{} {}", flag, e.what());
    }
    try {
      six = AxisMap3::parse(text);
    } catch (const std::invalid_argument& e) {
      six_error = fmt::format("{} {}", flag, e.what());
    }
    if (!planar_error.empty() && !six_error.empty()) throw Error{kUsage, planar_error.substr(std::string(flag).size() + 1)};
  };
  maps(thigh_axes, "--thigh-axes", t.thigh_axes, t.thigh_axes3, t.thigh_axes_error, t.thigh_axes3_error);
  maps(shank_axes, "--shank-axes", t.shank_axes, t.shank_axes3, t.shank_axes_error, t.shank_axes3_error);
  if (!std::isfinite(thigh_tilt_offset_deg) || !std::isfinite(shank_tilt_offset_deg) ||
      std::abs(thigh_tilt_offset_deg) > 180.0 || std::abs(shank_tilt_offset_deg) > 180.0) {
    throw Error{kUsage, "--thigh-tilt-offset-deg and --shank-tilt-offset-deg must be within [-180, 180]"};
  }
  if (!(limits.max_gap_s > 0.0)) throw Error{kUsage, fmt::format("--max-gap-s = {} must be > 0", limits.max_gap_s)};
  t.thigh_tilt_offset_deg = thigh_tilt_offset_deg;
  t.shank_tilt_offset_deg = shank_tilt_offset_deg;
  t.max_gap_s = limits.max_gap_s;
  t.accel_range_g = limits.accel_range_g;
  t.gyro_range_dps = limits.gyro_range_dps;
  t.require_reference = require_reference;
  if (!calibration.empty()) {
    if (accel_unit != "g" || gyro_unit != "dps") {
      throw Error{kUsage, "--calibration converts raw values to g and deg/s itself: drop --accel-unit/--gyro-unit"};
    }
    t.calibration = io::read_calibration(calibration);
  }
  return t;
}

void add_input_options(CLI::App* app, InputOptions& o, bool with_map) {
  add_reading_options(app, o.reading);
  const char* g = "Input";
  if (with_map) {
    app->add_option("--map", o.map,
                    "Read a canonical column from another header name: NAME=COLUMN, repeatable "
                    "(e.g. --map thigh_gz_dps=gyro1 --map t_s=time)")
        ->group(g)->type_name("NAME=COLUMN");
  }
  app->add_option("--accel-unit", o.accel_unit, "Unit of the accelerometer columns")
      ->check(CLI::IsMember({"g", "mps2"}))->capture_default_str()->group(g);
  app->add_option("--gyro-unit", o.gyro_unit, "Unit of the gyroscope columns")
      ->check(CLI::IsMember({"dps", "rads"}))->capture_default_str()->group(g);
  app->add_option("--thigh-axes", o.thigh_axes,
                  "Thigh cluster mounting: segment axes from sensor axes with sign, e.g. x=-ay,y=ax,z=-gz; on a 6-axis "
                  "file each of x, y, z from ax/ay/az (= gx/gy/gz), a rotation, e.g. x=ay,y=-az,z=-ax")
      ->capture_default_str()->group(g);
  app->add_option("--shank-axes", o.shank_axes, "Shank cluster mounting, as --thigh-axes")->capture_default_str()->group(g);
  app->add_option("--thigh-tilt-offset-deg", o.thigh_tilt_offset_deg,
                  "Static mounting angle of the thigh cluster: its reading minus the segment's tilt, degrees")
      ->capture_default_str()->group(g);
  app->add_option("--shank-tilt-offset-deg", o.shank_tilt_offset_deg, "As --thigh-tilt-offset-deg, for the shank")
      ->capture_default_str()->group(g);
  app->add_option("--calibration", o.calibration,
                  "Calibration file from `gyrogonio calibrate` for trials in raw units (ADC counts)")
      ->check(CLI::ExistingFile)->group(g);
}

}  // namespace gyrogonio::options
