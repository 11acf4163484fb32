// SPDX-License-Identifier: MIT
#pragma once
/// @file trial.hpp
/// Trials: the canonical CSV of docs/conventions.md (or a mapped layout) read row by row
/// (TrialStream, flat memory, for `estimate`) or whole (load_trial, for `eval`, `noise`, `report`),
/// with units, calibration, per-cluster axis map and static tilt offset applied on the way in.
#include "io/calibration.hpp"
#include "io/csv.hpp"
#include "io/plausibility.hpp"

#include <gyrogonio/inclination.hpp>
#include <gyrogonio/sample.hpp>
#include <gyrogonio/tilt.hpp>

#include <array>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace gyrogonio::io {

enum class AccelUnit { kG, kMps2 };
enum class GyroUnit { kDps, kRads };
enum class TimeUnit { kS, kMs, kUs };
/// A row whose time equals the previous row's: dropped (counted, one warning) or an InputError.
enum class RepeatedTime { kDrop, kError };
inline constexpr double kStandardGravity = kStandardGravity_mps2;  ///< m/s² per g (the library's constant)

/// Canonical column names, in this order: t_s, the six sensor columns, the optional ones, then the
/// extra axes of a 6-axis file (a file with all six of them is 6-axis, docs/conventions.md).
enum Column : int {
  kT = 0, kThighAx, kThighAy, kThighGz, kShankAx, kShankAy, kShankGz,
  kRefKnee, kFes, kTrueKnee, kTrueKneeVel, kTrueThighTilt, kTrueShankTilt,
  kThighAz, kThighGx, kThighGy, kShankAz, kShankGx, kShankGy, kColumnCount
};
inline constexpr int kRequiredColumns = 7;
inline constexpr int kFirstSixAxisColumn = kThighAz;
inline constexpr const char* kColumnNames[kColumnCount] = {
    "t_s", "thigh_ax_g", "thigh_ay_g", "thigh_gz_dps", "shank_ax_g", "shank_ay_g", "shank_gz_dps",
    "ref_knee_deg", "fes", "true_knee_deg", "true_knee_vel_dps", "true_thigh_tilt_deg", "true_shank_tilt_deg",
    "thigh_az_g", "thigh_gx_dps", "thigh_gy_dps", "shank_az_g", "shank_gx_dps", "shank_gy_dps"};

/// How to read a trial. Everything here is configuration of the input, never of the estimator.
struct TrialOptions {
  /// canonical column name → the file's column name (`--map thigh_gz_dps=gyro1`).
  std::vector<std::pair<std::string, std::string>> column_map;
  AccelUnit accel_unit{AccelUnit::kG};
  GyroUnit gyro_unit{GyroUnit::kDps};
  AxisMap thigh_axes{};             ///< sensor axes → segment axes (`x=-ay,y=ax,z=-gz`)
  AxisMap shank_axes{};
  /// The same maps read for a 6-axis file (tilt.hpp AxisMap3). A map string can be valid for one
  /// kind of file only ("x=ay,y=-az,z=-ax" is 6-axis, "x=-ay,y=ax,z=-gz" a planar reflection): the
  /// reason it is not is kept and reported when a file of that kind is read.
  AxisMap3 thigh_axes3{}, shank_axes3{};
  std::string thigh_axes_error, shank_axes_error;    ///< planar map unusable: why (empty: fine)
  std::string thigh_axes3_error, shank_axes3_error;  ///< 6-axis map unusable: why
  double thigh_tilt_offset_deg{0};  ///< mounting angle: the cluster reads the segment tilt plus this
  double shank_tilt_offset_deg{0};
  std::optional<Calibration> calibration;  ///< raw → g and deg/s; replaces the unit options
  bool require_reference{false};    ///< `ref_knee_deg` must be present
  double max_gap_s{0.25};           ///< a dt above this is reported as a gap
  double accel_range_g{std::numeric_limits<double>::infinity()};   ///< values at or beyond are counted
  double gyro_range_dps{std::numeric_limits<double>::infinity()};
  Delimiter delimiter{Delimiter::kAuto};      ///< `--delimiter`
  UnitsRow units_row{UnitsRow::kAuto};        ///< `--units-row` gives kSkip
  TimeUnit time_unit{TimeUnit::kS};           ///< `--time-unit`: t_s is divided by 1, 1000 or 10^6
  RepeatedTime repeated_time{RepeatedTime::kDrop};  ///< `--repeated-time`
};

/// Parses `name=column` terms; throws std::invalid_argument for an unknown canonical name or a
/// malformed term.
std::vector<std::pair<std::string, std::string>> parse_column_map(const std::vector<std::string>& terms);
AccelUnit parse_accel_unit(std::string_view);  ///< "g" | "mps2"; std::invalid_argument otherwise
GyroUnit parse_gyro_unit(std::string_view);    ///< "dps" | "rads"
TimeUnit parse_time_unit(std::string_view);    ///< "s" | "ms" | "us"
RepeatedTime parse_repeated_time(std::string_view);  ///< "drop" | "error"

/// What was tolerated while reading, reported as warnings on stderr by the tool.
struct InputStats {
  std::size_t rows{0};
  std::size_t nonfinite{0};            ///< sensor cells that were empty, NaN or Inf (passed on; flagged kInputNonFinite)
  std::string first_nonfinite;         ///< "file:line:column"
  std::string first_nonfinite_column;  ///< the file's column name and the canonical one ("'ThighAccX' (thigh_ax_g)"); empty when not a CSV
  std::size_t repeated_time{0};        ///< rows dropped because their time equals the previous row's (--repeated-time drop)
  std::string first_repeated_time;     ///< "file:line:column"
  std::string units_row;               ///< "file:line" of a units row under the header that was skipped (empty: none)
  std::string units_row_text;
  std::size_t gaps{0};                 ///< dt > max_gap_s
  double max_gap_s{0};
  std::string first_gap;
  std::size_t out_of_range{0};         ///< sensor values at or beyond the configured range (flagged as saturated)
  std::string first_out_of_range;
  std::string first_out_of_range_column;
  std::size_t implausible{0};          ///< |a| > 50 g or |gz| > 20000 °/s: wrong unit?
  std::string first_implausible;
  std::string first_implausible_column;
  std::size_t no_direction{0};         ///< a cluster's accelerometer norm below kMinPlausibleAccelNormG (a dead sensor)
  std::string first_no_direction;
  double min_dt_s{std::numeric_limits<double>::infinity()};
  std::vector<std::string> notes;      ///< other losses a loader reports (an .lcmlog's damaged bytes), one warning each
};

/// One warning line per kind of tolerated problem (empty when the input was clean).
std::vector<std::string> describe(const InputStats&, const TrialOptions&);

/// One converted row: the knee's sample (t_s, and the planar columns as thigh and shank; of a 6-axis
/// file its ax, ay, gz), what every knee estimator's update() takes as it is, and the rest of the row.
struct TrialRow : KneeSample<double> {
  ImuSample<double> thigh6{}, shank6{};     ///< 6-axis files only: all six axes, converted alike
  double ref_knee_deg{std::numeric_limits<double>::quiet_NaN()};  ///< NaN when absent
  double fes{std::numeric_limits<double>::quiet_NaN()};
  double true_knee_deg{std::numeric_limits<double>::quiet_NaN()};
  double true_knee_vel_dps{std::numeric_limits<double>::quiet_NaN()};
  double true_thigh_tilt_deg{std::numeric_limits<double>::quiet_NaN()};
  double true_shank_tilt_deg{std::numeric_limits<double>::quiet_NaN()};
  bool restart{false};  ///< the estimator restarts at this row (Trial::restarts)
};

/// Row-by-row reader of a CSV trial; memory does not grow with the file.
/// Rejects (InputError): missing or duplicate columns, non-numeric cells, t_s not finite or not
/// strictly increasing, ragged rows, no data rows.
class TrialStream {
 public:
  TrialStream(const std::string& path, const TrialOptions& opts);
  /// False at the end of the file; throws InputError at the first bad row.
  bool next(TrialRow& row);
  bool has(Column c) const noexcept { return index_[c] >= 0; }
  /// The file has the six axes of both clusters (thigh_az_g ... shank_gy_dps).
  bool six_axis() const noexcept { return six_axis_; }
  const InputStats& stats() const noexcept { return stats_; }
  const std::string& path() const noexcept { return csv_.path(); }
  std::size_t line() const noexcept { return csv_.line(); }

 private:
  ClusterSample<double> convert(int cluster, double ax, double ay, double gz);
  void check_ranges(const ClusterSample<double>& s, int first_col);
  void check_ranges6(const ImuSample<double>& s, int cluster);
  ImuSample<double> convert6(int cluster, const double* v);
  std::string where(std::size_t field) const;    ///< "file:line:column"
  std::string column_name(int canonical) const;  ///< "'ThighAccX' (thigh_ax_g)"

  TrialOptions opts_;
  CsvReader csv_;
  int index_[kColumnCount];
  std::vector<int> cells_;  ///< the columns read after t_s: present ones, in Column order
  std::vector<std::string_view> fields_;
  double last_t_{-std::numeric_limits<double>::infinity()};
  bool first_{true};
  InputStats stats_;
  PlausibilityCheck check_;   ///< its findings join stats_.notes at the end of the file
  bool checked_{false};
  double rot_c_[2]{1, 1}, rot_s_[2]{0, 0};
  bool six_axis_{false};
};

/// A whole trial in memory.
struct Trial {
  std::string path;
  std::vector<double> t_s;
  std::vector<ClusterSample<double>> thigh, shank;
  std::vector<ImuSample<double>> thigh6, shank6;  ///< 6-axis trials only (empty for planar ones)
  std::vector<double> ref_knee_deg;        ///< empty when the trial has no reference
  std::vector<double> fes;                 ///< empty when absent; 0/1 per sample
  std::vector<double> true_knee_deg, true_knee_vel_dps, true_thigh_tilt_deg, true_shank_tilt_deg;  ///< empty when absent
  std::optional<double> thigh_previous_null_dps, shank_previous_null_dps;  ///< from `<stem>.nulls.csv`
  /// Rows, ascending, at which the estimator restarts (reset() before the row's update): an .lcmlog's
  /// publisher restart after a timeout, where the live bridge re-initialises (REINIT). Empty for a CSV.
  std::vector<std::size_t> restarts;
  /// A 6-axis trial whose planar columns were replaced by the projections onto the hinge planes
  /// (tools/cli/six_axis.hpp): the axes used, in each board's axes.
  bool projected{false};
  std::array<double, 3> thigh_hinge_axis{0.0, 0.0, 1.0}, shank_hinge_axis{0.0, 0.0, 1.0};
  InputStats stats;

  std::size_t size() const noexcept { return t_s.size(); }
  /// Row i as the estimators take it: planar (KneeSample), 6-axis trials also whole (KneeImuSample).
  KneeSample<double> sample(std::size_t i) const noexcept { return {t_s[i], thigh[i], shank[i]}; }
  KneeImuSample<double> sample6(std::size_t i) const noexcept { return {t_s[i], thigh6[i], shank6[i]}; }
  bool has_reference() const noexcept { return !ref_knee_deg.empty(); }
  bool has_truth() const noexcept { return !true_knee_deg.empty(); }
  bool six_axis() const noexcept { return !thigh6.empty(); }
  /// 1 / median(dt): the nominal rate the estimators' windows are sized for.
  double sample_rate_hz() const;
};

/// 1 / median of the first (up to) `t.size()` intervals.
double median_rate_hz(const std::vector<double>& t);

/// The nominal rate measured from a trial's time stamps must be one a knee sensor has:
/// kMinDataRateHz to kMaxDataRateHz. Anything else is t_s in another unit (milliseconds give
/// 0.1 Hz at 100 Hz), an InputError at the file's first data row that says so, instead of a
/// window parameter out of range that the user never gave.
inline constexpr double kMinDataRateHz = 1.0;
inline constexpr double kMaxDataRateHz = 1e5;
void check_data_rate(const std::string& path, double rate_hz);
/// For a measured rate below PlausibilityCheck::kLowRateHz: "; the time column gives 1 Hz: in milliseconds?
/// --time-unit ms reads it as 1000 Hz" (added to a window parameter's range error); empty otherwise.
std::string time_unit_hint(double rate_hz);

/// Loads a trial, dispatching on the file's extension: ".csv" and any extension without a
/// registered loader are read as CSV; others (e.g. ".lcmlog") by the loader registered for them.
Trial load_trial(const std::string& path, const TrialOptions& opts);

/// Extension hook: `register_trial_loader(".lcmlog", fn)` from another part of the tool.
using TrialLoader = std::function<Trial(const std::string& path, const TrialOptions& opts)>;
void register_trial_loader(std::string extension, TrialLoader loader);
/// True when `path` ends in ".csv" or in an extension with a registered loader (directory expansion).
bool is_trial_file(const std::string& path);
/// True when `path` is read by a registered (non-CSV) loader rather than by TrialStream.
bool has_custom_loader(const std::string& path);

/// The CSV loader itself (what load_trial uses for ".csv").
Trial load_csv_trial(const std::string& path, const TrialOptions& opts);
/// The rest of an open stream as a trial (with its `.nulls.csv` sidecar), as load_csv_trial.
Trial load_rest(TrialStream& s);

/// `<stem>.nulls.csv` beside a trial, rows `segment,previous_day_null_dps` (methods A and D):
/// {thigh, shank}; nullopt for a segment the file does not list or when there is no file.
std::pair<std::optional<double>, std::optional<double>> read_previous_day_nulls(const std::string& trial_path);
std::string sidecar_nulls_path(const std::string& trial_path);

}  // namespace gyrogonio::io
