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

std::vector<std::string> describe(const InputStats& s, const TrialOptions& o) {
  std::vector<std::string> w;
  if (s.nonfinite > 0) {
    w.push_back(fmt::format("{}: {} empty, NaN or Inf sensor value(s), first here; those samples hold the "
                            "previous tilt (flag bit 3)", s.first_nonfinite, s.nonfinite));
  }
  if (s.gaps > 0) {
    w.push_back(fmt::format("{}: {} time gap(s) longer than {} s (longest {:.6g} s), first here; "
                            "integrated over one nominal period (flag bit 4)", s.first_gap, s.gaps, o.max_gap_s,
                            s.max_gap_s));
  }
  if (s.out_of_range > 0) {
    w.push_back(fmt::format("{}: {} sensor value(s) at or beyond the sensor range, first here; flagged as "
                            "saturated (bits 6-7)", s.first_out_of_range, s.out_of_range));
  }
  if (s.implausible > 0) {
    w.push_back(fmt::format("{}: {} implausible sensor value(s) (|a| > 50 g or |gz| > 20000 deg/s), first here: "
                            "check --accel-unit, --gyro-unit and --calibration", s.first_implausible, s.implausible));
  }
  if (s.no_direction > 0) {
    w.push_back(fmt::format("{}: {} sample(s) where a cluster's accelerometer reads under {} g on both axes, first "
                            "here: a dead or disconnected sensor? Not used (flag bit 3)", s.first_no_direction,
                            s.no_direction, kMinPlausibleAccelNormG));
  }
  w.insert(w.end(), s.notes.begin(), s.notes.end());
  return w;
}

TrialStream::TrialStream(const std::string& path, const TrialOptions& opts) : opts_(opts), csv_(path) {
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
    const auto col = csv_.column(static_cast<std::size_t>(index_[first_col + k]));
    if (std::abs(v[k]) >= range) {
      if (stats_.out_of_range++ == 0) stats_.first_out_of_range = fmt::format("{}:{}:{}", csv_.path(), csv_.line(), col);
    }
    if (std::abs(v[k]) > absurd) {
      if (stats_.implausible++ == 0) stats_.first_implausible = fmt::format("{}:{}:{}", csv_.path(), csv_.line(), col);
    }
  }
}

bool TrialStream::next(TrialRow& row) {
  if (!csv_.next(fields_)) {
    if (csv_.rows() == 0) {
      throw InputError(csv_.path(), csv_.line() + 1, 1, "no data rows after the header");
    }
    return false;
  }
  double v[kColumnCount];
  for (int c = 0; c < kColumnCount; ++c) {
    v[c] = std::numeric_limits<double>::quiet_NaN();
    if (index_[c] < 0) continue;
    const auto i = static_cast<std::size_t>(index_[c]);
    if (!parse_double(fields_[i], v[c])) {
      std::string shown(fields_[i].substr(0, 40));
      csv_.fail(csv_.column(i), fmt::format("{}: expected a number, found '{}'", kColumnNames[c], shown));
    }
    if (((c >= kThighAx && c <= kShankGz) || c >= kFirstSixAxisColumn) && !std::isfinite(v[c])) {
      if (stats_.nonfinite++ == 0) stats_.first_nonfinite = fmt::format("{}:{}:{}", csv_.path(), csv_.line(), csv_.column(i));
    }
  }
  const auto tcol = csv_.column(static_cast<std::size_t>(index_[kT]));
  if (!std::isfinite(v[kT])) csv_.fail(tcol, "t_s: time must be a finite number");
  if (!first_) {
    const double dt = v[kT] - last_t_;
    if (!(dt > 0.0)) {
      csv_.fail(tcol, fmt::format("t_s: time must increase strictly: {} after {} (sort the file or drop the "
                                  "repeated rows)", fields_[static_cast<std::size_t>(index_[kT])], last_t_));
    }
    stats_.min_dt_s = std::min(stats_.min_dt_s, dt);
    if (dt > opts_.max_gap_s) {
      if (stats_.gaps++ == 0) stats_.first_gap = fmt::format("{}:{}:{}", csv_.path(), csv_.line(), tcol);
      stats_.max_gap_s = std::max(stats_.max_gap_s, dt);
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

void check_data_rate(const std::string& path, double rate_hz) {
  if (rate_hz >= kMinDataRateHz && rate_hz <= kMaxDataRateHz) return;
  const double dt = 1.0 / rate_hz;
  throw InputError(path, 2, 1,
                   fmt::format("t_s: the median time step is {:.6g} s ({:.6g} Hz), outside {:g} to {:g} s: t_s must be "
                               "in seconds{} (or give the rate with --sample-rate-hz)",
                               dt, rate_hz, 1.0 / kMaxDataRateHz, 1.0 / kMinDataRateHz,
                               dt >= 1.0 && dt <= 1000.0 ? ", and this looks like milliseconds: divide by 1000" : ""));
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
  if (opts.require_reference && !t.has_reference()) {
    throw InputError(path, 1, 1, "the trial has no reference column 'ref_knee_deg' (needed here)");
  }
  return t;
}

}  // namespace gyrogonio::io
