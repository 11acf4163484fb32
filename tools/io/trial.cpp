// SPDX-License-Identifier: MIT
#include "io/trial.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>

namespace gyrogonio::io {

std::vector<std::pair<std::string, std::string>> parse_column_map(const std::vector<std::string>& terms) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& term : terms) {
    const auto eq = term.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == term.size()) {
      throw std::invalid_argument("--map '" + term + "': expected name=column, e.g. thigh_gz_dps=gyro1");
    }
    std::string name = term.substr(0, eq);
    std::string col = term.substr(eq + 1);
    const bool known = std::any_of(std::begin(kColumnNames), std::end(kColumnNames),
                                   [&](const char* n) { return name == n; });
    if (!known) {
      std::string list;
      for (const char* n : kColumnNames) list += (list.empty() ? "" : ", ") + std::string(n);
      throw std::invalid_argument("--map '" + term + "': unknown column name '" + name + "' (one of " + list + ")");
    }
    for (const auto& [n, c] : out) {
      if (n == name) throw std::invalid_argument("--map: '" + name + "' is mapped twice");
    }
    out.emplace_back(std::move(name), std::move(col));
  }
  return out;
}

AccelUnit parse_accel_unit(std::string_view s) {
  if (s == "g") return AccelUnit::kG;
  if (s == "mps2") return AccelUnit::kMps2;
  throw std::invalid_argument("--accel-unit '" + std::string(s) + "': expected g or mps2");
}

GyroUnit parse_gyro_unit(std::string_view s) {
  if (s == "dps") return GyroUnit::kDps;
  if (s == "rads") return GyroUnit::kRads;
  throw std::invalid_argument("--gyro-unit '" + std::string(s) + "': expected dps or rads");
}

TimeUnit parse_time_unit(std::string_view s) {
  if (s == "s") return TimeUnit::kS;
  if (s == "ms") return TimeUnit::kMs;
  if (s == "us") return TimeUnit::kUs;
  throw std::invalid_argument("--time-unit '" + std::string(s) + "': expected s, ms or us");
}

RepeatedTime parse_repeated_time(std::string_view s) {
  if (s == "drop") return RepeatedTime::kDrop;
  if (s == "error") return RepeatedTime::kError;
  throw std::invalid_argument("--repeated-time '" + std::string(s) + "': expected drop or error");
}

std::vector<std::string> describe(const InputStats& s, const TrialOptions& o) {
  std::vector<std::string> w;
  auto in_column = [](const std::string& c) { return c.empty() ? std::string() : " in column " + c; };
  if (!s.units_row.empty()) {
    w.push_back(fmt::format("{}: skipped a units row under the header ('{}'){}", s.units_row, s.units_row_text,
                            o.units_row == UnitsRow::kSkip ? "" : " (not a number in any column; --units-row says so)"));
  }
  if (s.repeated_time > 0) {
    w.push_back(fmt::format("{}: {} row(s) whose time repeats the previous row's were dropped, first here "
                            "(--repeated-time error refuses them)", s.first_repeated_time, s.repeated_time));
  }
  if (s.nonfinite > 0) {
    w.push_back(fmt::format("{}: {} empty, NaN or Inf sensor value(s), first here{}; those samples hold the "
                            "previous tilt (flag bit 3)", s.first_nonfinite, s.nonfinite,
                            in_column(s.first_nonfinite_column)));
  }
  if (s.gaps > 0) {
    w.push_back(fmt::format("{}: {} time gap(s) longer than {} s (longest {:.6g} s), first here; "
                            "integrated over one nominal period (flag bit 4)", s.first_gap, s.gaps, o.max_gap_s,
                            s.max_gap_s));
  }
  if (s.out_of_range > 0) {
    w.push_back(fmt::format("{}: {} sensor value(s) at or beyond the sensor range, first here{}; flagged as "
                            "saturated (bits 6-7)", s.first_out_of_range, s.out_of_range,
                            in_column(s.first_out_of_range_column)));
  }
  if (s.implausible > 0) {
    w.push_back(fmt::format("{}: {} implausible sensor value(s) (|a| > 50 g or |gz| > 20000 deg/s), first here{}: "
                            "check --accel-unit, --gyro-unit and --calibration", s.first_implausible, s.implausible,
                            in_column(s.first_implausible_column)));
  }
  if (s.no_direction > 0) {
    w.push_back(fmt::format("{}: {} sample(s) where a cluster's accelerometer reads under {} g on both axes, first "
                            "here: a dead or disconnected sensor? Not used (flag bit 3)", s.first_no_direction,
                            s.no_direction, kMinPlausibleAccelNormG));
  }
  w.insert(w.end(), s.notes.begin(), s.notes.end());
  return w;
}

TrialStream::TrialStream(const std::string& path, const TrialOptions& opts)
    : opts_(opts), csv_(path, CsvOptions{opts.delimiter, opts.units_row}) {
  if (csv_.units_row_line() > 0) {
    stats_.units_row = fmt::format("{}:{}", csv_.path(), csv_.units_row_line());
    stats_.units_row_text = csv_.units_row_text();
  }
  const auto& header = csv_.header();
  for (int c = 0; c < kColumnCount; ++c) {
    std::string want = kColumnNames[c];
    for (const auto& [name, col] : opts_.column_map) {
      if (name == want) want = col;
    }
    index_[c] = -1;
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] != want) continue;
      if (index_[c] >= 0) {
        throw InputError(path, 1, 1, fmt::format("duplicate column '{}' (fields {} and {})", want, index_[c] + 1, i + 1));
      }
      index_[c] = static_cast<int>(i);
    }
    const bool required = c < kRequiredColumns || (c == kRefKnee && opts_.require_reference);
    if (required && index_[c] < 0) {
      std::string have;
      for (const auto& h : header) have += (have.empty() ? "" : ",") + h;
      if (have.size() > 200) have = have.substr(0, 200) + "...";
      const std::string hint = want == kColumnNames[c] ? fmt::format(" (use --map {}=COLUMN for another name)", want)
                                                       : fmt::format(" (mapped from {})", kColumnNames[c]);
      throw InputError(path, 1, 1, fmt::format("missing column '{}'{}; the header has: {}", want, hint, have));
    }
  }
  // Two canonical names mapped onto one file column would silently read the same data twice.
  for (int a = 0; a < kColumnCount; ++a) {
    for (int b = a + 1; b < kColumnCount; ++b) {
      if (index_[a] >= 0 && index_[a] == index_[b]) {
        throw InputError(path, 1, 1, fmt::format("column '{}' is used for both {} and {}",
                                                 header[static_cast<std::size_t>(index_[a])], kColumnNames[a],
                                                 kColumnNames[b]));
      }
    }
  }
  // A 6-axis file has all six extra columns; some of them only is a file that cannot be read either way.
  int extra = 0;
  std::string missing;
  for (int c = kFirstSixAxisColumn; c < kColumnCount; ++c) {
    if (index_[c] >= 0) {
      ++extra;
    } else {
      missing += (missing.empty() ? "" : ", ") + std::string(kColumnNames[c]);
    }
  }
  if (extra != 0 && extra != kColumnCount - kFirstSixAxisColumn) {
    throw InputError(path, 1, 1,
                     fmt::format("a 6-axis file needs the six extra columns thigh_az_g, thigh_gx_dps, thigh_gy_dps, "
                                 "shank_az_g, shank_gx_dps, shank_gy_dps (all or none; without them the file is "
                                 "planar); missing: {}",
                                 missing));
  }
  six_axis_ = extra != 0;
  for (int c = 0; c < kColumnCount; ++c) {
    if (c != kT && index_[c] >= 0) cells_.push_back(c);
  }
  // An axis map that suits only the other kind of file.
  const std::string& map_error = six_axis_ ? (!opts_.thigh_axes3_error.empty() ? opts_.thigh_axes3_error
                                                                                : opts_.shank_axes3_error)
                                           : (!opts_.thigh_axes_error.empty() ? opts_.thigh_axes_error
                                                                               : opts_.shank_axes_error);
  if (!map_error.empty()) {
    throw std::invalid_argument(fmt::format("{}: {} file: {}", path, six_axis_ ? "a 6-axis" : "a planar", map_error));
  }
  const double offs[2] = {opts_.thigh_tilt_offset_deg, opts_.shank_tilt_offset_deg};
  for (int k = 0; k < 2; ++k) {
    rot_c_[k] = std::cos(offs[k] * kRadPerDeg);
    rot_s_[k] = std::sin(offs[k] * kRadPerDeg);
  }
}

ClusterSample<double> TrialStream::convert(int cluster, double ax, double ay, double gz) {
  ClusterSample<double> s{ax, ay, gz};
  if (opts_.calibration) {
    s = opts_.calibration->apply(static_cast<Cluster>(cluster), s);
  } else {
    if (opts_.accel_unit == AccelUnit::kMps2) {
      s.ax_g /= kStandardGravity;
      s.ay_g /= kStandardGravity;
    }
    if (opts_.gyro_unit == GyroUnit::kRads) s.gz_dps *= kDegPerRad;
  }
  s = (cluster == 0 ? opts_.thigh_axes : opts_.shank_axes).apply(s);
  return s;
}

ImuSample<double> TrialStream::convert6(int cluster, const double* raw) {
  double v[6] = {raw[0], raw[1], raw[2], raw[3], raw[4], raw[5]};
  if (opts_.calibration) {
    opts_.calibration->apply6(static_cast<Cluster>(cluster), v);
  } else {
    if (opts_.accel_unit == AccelUnit::kMps2) {
      for (int k = 0; k < 3; ++k) v[k] /= kStandardGravity;
    }
    if (opts_.gyro_unit == GyroUnit::kRads) {
      for (int k = 3; k < 6; ++k) v[k] *= kDegPerRad;
    }
  }
  const AxisMap3& m = cluster == 0 ? opts_.thigh_axes3 : opts_.shank_axes3;
  m.apply(v[0], v[1], v[2]);
  m.apply(v[3], v[4], v[5]);
  // Static tilt offset: the board turned by −offset about z, specific force and rate alike.
  if (rot_s_[cluster] != 0.0) {
    const double c = rot_c_[cluster], s = rot_s_[cluster];
    for (int k : {0, 3}) {
      const double x = v[k], y = v[k + 1];
      v[k] = x * c - y * s;
      v[k + 1] = y * c + x * s;
    }
  }
  return {v[0], v[1], v[2], v[3], v[4], v[5]};
}

void TrialStream::check_ranges6(const ImuSample<double>& s, int cluster) {
  const double v[6] = {s.ax_g, s.ay_g, s.az_g, s.gx_dps, s.gy_dps, s.gz_dps};
  const int cols[2][6] = {{kThighAx, kThighAy, kThighAz, kThighGx, kThighGy, kThighGz},
                          {kShankAx, kShankAy, kShankAz, kShankGx, kShankGy, kShankGz}};
  auto where = [&](int k) {
    return fmt::format("{}:{}:{}", csv_.path(), csv_.line(),
                       csv_.column(static_cast<std::size_t>(index_[cols[cluster][k]])));
  };
  const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (std::isfinite(norm) && norm < kMinPlausibleAccelNormG) {
    if (stats_.no_direction++ == 0) stats_.first_no_direction = where(0);
  }
  for (int k = 0; k < 6; ++k) {
    if (!std::isfinite(v[k])) continue;
    const double range = k < 3 ? opts_.accel_range_g : opts_.gyro_range_dps;
    const double absurd = k < 3 ? 50.0 : 20000.0;
    if (std::abs(v[k]) >= range) {
      if (stats_.out_of_range++ == 0) stats_.first_out_of_range = where(k);
    }
    if (std::abs(v[k]) > absurd) {
      if (stats_.implausible++ == 0) stats_.first_implausible = where(k);
    }
  }
}

void TrialStream::check_ranges(const ClusterSample<double>& s, int first_col) {
  // The usual row: finite, inside the ranges and below the absurd values, with a direction (false
  // for a NaN). Nothing to count then; the loop below decides every other row.
  const double a = std::abs(s.ax_g), b = std::abs(s.ay_g), g = std::abs(s.gz_dps);
  if (a < opts_.accel_range_g && a <= 50.0 && b < opts_.accel_range_g && b <= 50.0 && g < opts_.gyro_range_dps &&
      g <= 20000.0 && plausible_accel(s.ax_g, s.ay_g)) {
    return;
  }
  const double v[3] = {s.ax_g, s.ay_g, s.gz_dps};
  if (std::isfinite(s.ax_g) && std::isfinite(s.ay_g) && !plausible_accel(s.ax_g, s.ay_g) &&
      std::abs(s.ax_g) <= kMaxPlausibleAccelG && std::abs(s.ay_g) <= kMaxPlausibleAccelG) {
    if (stats_.no_direction++ == 0) {
      stats_.first_no_direction = fmt::format("{}:{}:{}", csv_.path(), csv_.line(),
                                              csv_.column(static_cast<std::size_t>(index_[first_col])));
    }
  }
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(v[k])) continue;
    const double range = k < 2 ? opts_.accel_range_g : opts_.gyro_range_dps;
    const double absurd = k < 2 ? 50.0 : 20000.0;
    // The axis map may have taken this value from another file column: name the segment axis's source.
    const auto field = static_cast<std::size_t>(index_[first_col + k]);
    if (std::abs(v[k]) >= range) {
      if (stats_.out_of_range++ == 0) {
        stats_.first_out_of_range = where(field);
        stats_.first_out_of_range_column = column_name(first_col + k);
      }
    }
    if (std::abs(v[k]) > absurd) {
      if (stats_.implausible++ == 0) {
        stats_.first_implausible = where(field);
        stats_.first_implausible_column = column_name(first_col + k);
      }
    }
  }
}

std::string TrialStream::where(std::size_t field) const {
  return fmt::format("{}:{}:{}", csv_.path(), csv_.line(), csv_.column(field));
}

std::string TrialStream::column_name(int c) const {
  const auto& h = csv_.header()[static_cast<std::size_t>(index_[c])];
  return h == kColumnNames[c] ? fmt::format("'{}'", h) : fmt::format("'{}' ({})", h, kColumnNames[c]);
}

bool TrialStream::next(TrialRow& row) {
  double v[kColumnCount];  // the absent columns stay NaN
  std::fill(std::begin(v), std::end(v), std::numeric_limits<double>::quiet_NaN());
  for (;;) {
    if (!csv_.next(fields_)) {
      if (csv_.rows() == 0) {
        throw InputError(csv_.path(), csv_.line() + 1, 1, "no data rows after the header");
      }
      if (!checked_) {
        checked_ = true;
        for (auto& f : check_.findings(csv_.path())) stats_.notes.push_back(std::move(f));
      }
      return false;
    }
    // The time first: a repeated time stamp drops the row before its cells are looked at.
    const auto ti = static_cast<std::size_t>(index_[kT]);
    const auto tcol = csv_.column(ti);
    if (!parse_double(fields_[ti], v[kT])) {
      std::string shown(fields_[ti].substr(0, 40));
      const std::string named = csv_.header()[ti] == kColumnNames[kT] ? "" : " (column '" + csv_.header()[ti] + "')";
      csv_.fail(tcol, fmt::format("t_s: expected a number, found '{}'{}{}", shown, named,
                                  csv_.rows() == 1 ? "; a units row under the header? --units-row skips it" : ""));
    }
    if (!std::isfinite(v[kT])) csv_.fail(tcol, "t_s: time must be a finite number");
    // Divided, not multiplied by 1e-3: the quotient is the correctly rounded number of seconds.
    if (opts_.time_unit == TimeUnit::kMs) v[kT] /= 1e3;
    else if (opts_.time_unit == TimeUnit::kUs) v[kT] /= 1e6;
    if (!first_) {
      const double dt = v[kT] - last_t_;
      if (dt == 0.0 && opts_.repeated_time == RepeatedTime::kDrop) {
        if (stats_.repeated_time++ == 0) stats_.first_repeated_time = where(ti);
        continue;
      }
      if (!(dt > 0.0)) {
        csv_.fail(tcol, fmt::format("t_s: time must increase strictly: {} after {} ({})", fields_[ti], last_t_,
                                    dt == 0.0 ? "a repeated time stamp: --repeated-time drop drops such rows"
                                              : "it goes back: sort the file or drop those rows"));
      }
      stats_.min_dt_s = std::min(stats_.min_dt_s, dt);
      if (dt > opts_.max_gap_s) {
        if (stats_.gaps++ == 0) stats_.first_gap = where(ti);
        stats_.max_gap_s = std::max(stats_.max_gap_s, dt);
      }
    }
    break;
  }
  for (const int c : cells_) {
    const auto i = static_cast<std::size_t>(index_[c]);
    if (!parse_double(fields_[i], v[c])) {
      std::string shown(fields_[i].substr(0, 40));
      std::string why = csv_.header()[i] == kColumnNames[c] ? std::string() : fmt::format(" (column '{}')", csv_.header()[i]);
      std::string dotted(fields_[i]);
      std::replace(dotted.begin(), dotted.end(), ',', '.');
      double unused = 0;
      if (dotted != fields_[i] && parse_double(dotted, unused)) why += " (a decimal comma? numbers are read with '.')";
      csv_.fail(csv_.column(i), fmt::format("{}: expected a number, found '{}'{}", kColumnNames[c], shown, why));
    }
    if (!std::isfinite(v[c]) && ((c >= kThighAx && c <= kShankGz) || c >= kFirstSixAxisColumn)) {
      if (stats_.nonfinite++ == 0) {
        stats_.first_nonfinite = where(i);
        stats_.first_nonfinite_column = column_name(c);
      }
    }
  }
  first_ = false;
  last_t_ = v[kT];
  row.t_s = v[kT];
  if (six_axis_) {
    const double t6[6] = {v[kThighAx], v[kThighAy], v[kThighAz], v[kThighGx], v[kThighGy], v[kThighGz]};
    const double s6[6] = {v[kShankAx], v[kShankAy], v[kShankAz], v[kShankGx], v[kShankGy], v[kShankGz]};
    row.thigh6 = convert6(0, t6);
    row.shank6 = convert6(1, s6);
    check_ranges6(row.thigh6, 0);
    check_ranges6(row.shank6, 1);
    row.thigh = {row.thigh6.ax_g, row.thigh6.ay_g, row.thigh6.gz_dps};
    row.shank = {row.shank6.ax_g, row.shank6.ay_g, row.shank6.gz_dps};
    row.ref_knee_deg = v[kRefKnee];
    row.fes = v[kFes];
    row.true_knee_deg = v[kTrueKnee];
    row.true_knee_vel_dps = v[kTrueKneeVel];
    row.true_thigh_tilt_deg = v[kTrueThighTilt];
    row.true_shank_tilt_deg = v[kTrueShankTilt];
    ++stats_.rows;
    return true;
  }
  row.thigh = convert(0, v[kThighAx], v[kThighAy], v[kThighGz]);
  row.shank = convert(1, v[kShankAx], v[kShankAy], v[kShankGz]);
  check_ranges(row.thigh, kThighAx);
  check_ranges(row.shank, kShankAx);
  // Static tilt offset: rotate the specific force by −offset about z; the rate is unchanged.
  ClusterSample<double>* cl[2] = {&row.thigh, &row.shank};
  for (int k = 0; k < 2; ++k) {
    if (rot_s_[k] == 0.0) continue;
    const double ax = cl[k]->ax_g, ay = cl[k]->ay_g;
    cl[k]->ax_g = ax * rot_c_[k] - ay * rot_s_[k];
    cl[k]->ay_g = ay * rot_c_[k] + ax * rot_s_[k];
  }
  check_.add(row);
  row.ref_knee_deg = v[kRefKnee];
  row.fes = v[kFes];
  row.true_knee_deg = v[kTrueKnee];
  row.true_knee_vel_dps = v[kTrueKneeVel];
  row.true_thigh_tilt_deg = v[kTrueThighTilt];
  row.true_shank_tilt_deg = v[kTrueShankTilt];
  ++stats_.rows;
  return true;
}

double median_rate_hz(const std::vector<double>& t) {
  if (t.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> dt(t.size() - 1);
  for (std::size_t i = 1; i < t.size(); ++i) dt[i - 1] = t[i] - t[i - 1];
  auto mid = dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2);
  std::nth_element(dt.begin(), mid, dt.end());
  return 1.0 / *mid;
}

double Trial::sample_rate_hz() const { return median_rate_hz(t_s); }

namespace {
/// The --time-unit that brings a time step of `dt` (in the file's unit) to a knee sensor's 10 Hz to 10 kHz.
const char* unit_for_step(double dt) {
  if (dt >= 0.1 && dt <= 100.0) return "ms";
  if (dt > 100.0 && dt <= 1e5) return "us";
  return nullptr;
}
}  // namespace

void check_data_rate(const std::string& path, double rate_hz) {
  if (rate_hz >= kMinDataRateHz && rate_hz <= kMaxDataRateHz) return;
  const double dt = 1.0 / rate_hz;
  const char* unit = unit_for_step(dt);
  throw InputError(path, 2, 1,
                   fmt::format("t_s: the median time step is {:.6g} s ({:.6g} Hz), outside {:g} to {:g} s: t_s must be "
                               "in seconds{} (or give the rate with --sample-rate-hz)",
                               dt, rate_hz, 1.0 / kMaxDataRateHz, 1.0 / kMinDataRateHz,
                               unit == nullptr ? ""
                                               : fmt::format(", and this looks like {}: --time-unit {}",
                                                             unit[0] == 'm' ? "milliseconds" : "microseconds", unit)));
}

std::string time_unit_hint(double rate_hz) {
  if (!(rate_hz < PlausibilityCheck::kLowRateHz) || !(rate_hz > 0.0)) return {};
  const char* unit = unit_for_step(1.0 / rate_hz);
  if (unit == nullptr) return {};
  return fmt::format("; the time column gives {:.4g} Hz: in {}? --time-unit {} reads it as {:.4g} Hz", rate_hz,
                     unit[0] == 'm' ? "milliseconds" : "microseconds", unit, rate_hz * (unit[0] == 'm' ? 1e3 : 1e6));
}

std::string sidecar_nulls_path(const std::string& trial_path) {
  // x.csv.gz has the sidecar of x.csv: x.nulls.csv.
  const std::string p = trial_path.ends_with(".gz") && trial_path.size() > 3 ? trial_path.substr(0, trial_path.size() - 3)
                                                                              : trial_path;
  const auto slash = p.find_last_of('/');
  const auto dot = p.find_last_of('.');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  return (has_ext ? p.substr(0, dot) : p) + ".nulls.csv";
}

std::pair<std::optional<double>, std::optional<double>> read_previous_day_nulls(const std::string& trial_path) {
  const std::string p = sidecar_nulls_path(trial_path);
  std::pair<std::optional<double>, std::optional<double>> out;
  if (std::FILE* f = std::fopen(p.c_str(), "rb")) {
    std::fclose(f);
  } else {
    return out;
  }
  CsvReader csv(p);
  const int seg = csv.find_column("segment");
  const int val = csv.find_column("previous_day_null_dps");
  if (seg < 0 || val < 0) throw InputError(p, 1, 1, "expected the header segment,previous_day_null_dps");
  std::vector<std::string_view> f;
  while (csv.next(f)) {
    const auto s = f[static_cast<std::size_t>(seg)];
    double v = 0;
    const auto vi = static_cast<std::size_t>(val);
    if (!parse_double(f[vi], v) || !std::isfinite(v)) {
      csv.fail(csv.column(vi), "previous_day_null_dps: expected a finite number, found '" + std::string(f[vi]) + "'");
    }
    // The bound of a plausible gyro reading (sample.hpp): 1e308 gave -nan/-inf rows with exit 0.
    if (std::abs(v) > kMaxPlausibleRateDps) {
      csv.fail(csv.column(vi), fmt::format("previous_day_null_dps = {} is out of range: |null| <= {} deg/s", f[vi],
                                           kMaxPlausibleRateDps));
    }
    if (s == "thigh") out.first = v;
    else if (s == "shank") out.second = v;
    else csv.fail(csv.column(static_cast<std::size_t>(seg)), "segment: expected thigh or shank, found '" + std::string(s) + "'");
  }
  return out;
}

Trial load_csv_trial(const std::string& path, const TrialOptions& opts) {
  TrialStream s(path, opts);
  return load_rest(s);
}

Trial load_rest(TrialStream& s) {
  const std::string path = s.path();
  Trial tr;
  tr.path = path;
  TrialRow r;
  const bool ref = s.has(kRefKnee), fes = s.has(kFes), truth = s.has(kTrueKnee);
  while (s.next(r)) {
    tr.t_s.push_back(r.t_s);
    tr.thigh.push_back(r.thigh);
    tr.shank.push_back(r.shank);
    if (s.six_axis()) {
      tr.thigh6.push_back(r.thigh6);
      tr.shank6.push_back(r.shank6);
    }
    if (ref) tr.ref_knee_deg.push_back(r.ref_knee_deg);
    if (fes) tr.fes.push_back(r.fes);
    if (truth) {
      tr.true_knee_deg.push_back(r.true_knee_deg);
      tr.true_knee_vel_dps.push_back(r.true_knee_vel_dps);
      tr.true_thigh_tilt_deg.push_back(r.true_thigh_tilt_deg);
      tr.true_shank_tilt_deg.push_back(r.true_shank_tilt_deg);
    }
  }
  tr.stats = s.stats();
  std::tie(tr.thigh_previous_null_dps, tr.shank_previous_null_dps) = read_previous_day_nulls(path);
  return tr;
}

namespace {
struct LoaderRegistry {
  std::mutex m;
  std::map<std::string, TrialLoader> loaders;
};
LoaderRegistry& loader_registry() {
  static LoaderRegistry r;
  return r;
}
std::string extension_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string e = path.substr(dot);
  for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}
}  // namespace

void register_trial_loader(std::string extension, TrialLoader loader) {
  auto& r = loader_registry();
  std::lock_guard lock(r.m);
  r.loaders[std::move(extension)] = std::move(loader);
}

bool has_custom_loader(const std::string& path) {
  auto& r = loader_registry();
  std::lock_guard lock(r.m);
  return r.loaders.count(extension_of(path)) > 0;
}

bool is_trial_file(const std::string& path) {
  const std::string e = extension_of(path);
  if (e == ".csv") {
    return !path.ends_with(".nulls.csv");
  }
  if (e == ".gz" && path.size() > 7) {
    std::string lower = path.substr(path.size() - 7);
    for (auto& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return lower == ".csv.gz" && !path.ends_with(".nulls.csv.gz");
  }
  return has_custom_loader(path);
}

Trial load_trial(const std::string& path, const TrialOptions& opts) {
  TrialLoader loader;
  {
    auto& r = loader_registry();
    std::lock_guard lock(r.m);
    const auto it = r.loaders.find(extension_of(path));
    if (it != r.loaders.end()) loader = it->second;
  }
  Trial t = loader ? loader(path, opts) : load_csv_trial(path, opts);
  if (loader && !t.six_axis()) {
    // The CSV reader checks as it reads; other loaders' trials are checked here. Planar trials only, as
    // the CSV reader: the planar rules (tilt at rest, 1 g in the x-y plane) do not hold for a 6-axis board
    // at any mounting.
    PlausibilityCheck check;
    for (std::size_t i = 0; i < t.size(); ++i) check.add(t.sample(i));
    for (auto& f : check.findings(path)) t.stats.notes.push_back(std::move(f));
  }
  if (opts.require_reference && !t.has_reference()) {
    throw InputError(path, 1, 1, "the trial has no reference column 'ref_knee_deg' (needed here)");
  }
  return t;
}

}  // namespace gyrogonio::io
