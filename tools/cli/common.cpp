// SPDX-License-Identifier: MIT
#include "cli/common.hpp"

#include "io/output.hpp"

#include <fmt/format.h>

#include <glob.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <chrono>
#include <exception>
#include <thread>
#include <csignal>
#include <filesystem>
#include <limits>

namespace gyrogonio::cli {

namespace fs = std::filesystem;

void warn(const std::string& message) { fmt::print(stderr, "gyrogonio: warning: {}\n", message); }

std::string fmt_double(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{}", v);
}

namespace {
/// "00" "01" ... "99": two digits at a time.
struct DigitPairs {
  char c[200];
  constexpr DigitPairs() : c() {
    for (int i = 0; i < 100; ++i) {
      c[2 * i] = static_cast<char>('0' + i / 10);
      c[2 * i + 1] = static_cast<char>('0' + i % 10);
    }
  }
};
constexpr DigitPairs kDigitPairs;
}  // namespace

char* write_fixed6(char* p, double v) {
  // y = |v|·1e6 carries a rounding error below 2^-53·y <= 1.2e-4 for y < 1e12, so where the
  // fraction of y is more than 1e-3 away from one half, rounding y to the nearest integer gives
  // the correctly rounded digits of the exact value. Otherwise (and for large or non-finite v) the
  // slow, exact std::to_chars.
  const double y = std::fabs(v) * 1e6;
  const double fl = std::floor(y);
  if (y < 1e12 && std::fabs(y - fl - 0.5) > 1e-3) {
    const auto u = static_cast<std::uint64_t>(y - fl > 0.5 ? fl + 1.0 : fl);
    if (std::signbit(v) && u != 0) *p++ = '-';  // a value that rounds to zero prints 0.000000, never -0.000000
    p = std::to_chars(p, p + 24, u / 1000000).ptr;
    *p++ = '.';
    const auto f = static_cast<unsigned>(u % 1000000);
    std::memcpy(p, kDigitPairs.c + 2 * (f / 10000), 2);
    std::memcpy(p + 2, kDigitPairs.c + 2 * (f / 100 % 100), 2);
    std::memcpy(p + 4, kDigitPairs.c + 2 * (f % 100), 2);
    return p + 6;
  }
  if (!std::isfinite(v)) return fmt::format_to(p, "{:.6f}", v);
  char tmp[kFixed6MaxChars];
  const auto r = std::to_chars(tmp, tmp + sizeof tmp, v, std::chars_format::fixed, 6);
  const bool zero = std::all_of(tmp, r.ptr, [](char c) { return c == '-' || c == '0' || c == '.'; });
  const char* from = tmp + (zero && tmp[0] == '-' ? 1 : 0);
  std::memcpy(p, from, static_cast<std::size_t>(r.ptr - from));
  return p + (r.ptr - from);
}

void append_fixed6(fmt::memory_buffer& b, double v) {
  char tmp[kFixed6MaxChars];
  b.append(tmp, write_fixed6(tmp, v));
}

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

io::TrialOptions InputOptions::to_trial_options(bool require_reference) const {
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
  if (!(max_gap_s > 0.0)) throw Error{kUsage, fmt::format("--max-gap-s = {} must be > 0", max_gap_s)};
  t.thigh_tilt_offset_deg = thigh_tilt_offset_deg;
  t.shank_tilt_offset_deg = shank_tilt_offset_deg;
  t.max_gap_s = max_gap_s;
  t.require_reference = require_reference;
  if (!calibration.empty()) {
    if (accel_unit != "g" || gyro_unit != "dps") {
      throw Error{kUsage, "--calibration converts raw values to g and deg/s itself: drop --accel-unit/--gyro-unit"};
    }
    t.calibration = io::read_calibration(calibration);
  }
  return t;
}

void add_input_options(CLI::App* app, InputOptions& o) {
  add_reading_options(app, o.reading);
  const char* g = "Input";
  app->add_option("--map", o.map,
                  "Read a canonical column from another header name: NAME=COLUMN, repeatable "
                  "(e.g. --map thigh_gz_dps=gyro1 --map t_s=time)")
      ->group(g)->type_name("NAME=COLUMN");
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

KneeParams MethodOptions::resolve_knee(std::optional<double> thigh_sidecar, std::optional<double> shank_sidecar) const {
  KneeParams p;
  p.thigh = seg;
  p.shank = seg;
  if (reset_rule == "cumulative") {
    p.thigh.reset_rule = p.shank.reset_rule = ResetRule::kCumulative;
  } else if (reset_rule == "literal") {
    p.thigh.reset_rule = p.shank.reset_rule = ResetRule::kLiteral;
  } else {
    throw Error{kUsage, "--reset-rule '" + reset_rule + "': expected cumulative or literal"};
  }
  p.thigh.previous_null_dps = !std::isnan(thigh_previous_null_dps) ? thigh_previous_null_dps : thigh_sidecar.value_or(0.0);
  p.shank.previous_null_dps = !std::isnan(shank_previous_null_dps) ? shank_previous_null_dps : shank_sidecar.value_or(0.0);
  p.velocity_lowpass_hz = velocity_lowpass_hz;
  return p;
}

KneeParams MethodOptions::knee_params(std::optional<double> thigh_sidecar, std::optional<double> shank_sidecar,
                                      double rate_hz) const {
  KneeParams p = resolve_knee(thigh_sidecar, shank_sidecar);
  try {
    p.validate(rate_hz);
  } catch (const std::invalid_argument& e) {
    throw Error{kUsage, e.what() + (sample_rate_hz > 0.0 ? std::string() : io::time_unit_hint(rate_hz))};
  }
  return p;
}

RobustParams MethodOptions::resolve_robust() const {
  RobustParams r = robust;
  if (robust_chain == "none") {
    r.chain = ChainModel::kNone;
  } else if (robust_chain == "hip") {
    r.chain = ChainModel::kHipFixed;
  } else if (robust_chain == "ankle") {
    r.chain = ChainModel::kAnkleFixed;
  } else {
    throw Error{kUsage, "--robust-chain '" + robust_chain + "': expected none, hip or ankle"};
  }
  return r;
}

RobustParams MethodOptions::robust_params(double rate_hz) const {
  RobustParams r = resolve_robust();
  try {
    r.validate(rate_hz);
  } catch (const std::invalid_argument& e) {
    throw Error{kUsage, e.what() + (sample_rate_hz > 0.0 ? std::string() : io::time_unit_hint(rate_hz))};
  }
  return r;
}

namespace {
void add_robust_options(CLI::App* app, MethodOptions& o) {
  const char* g = "Robust method (--method robust; docs/robust.md)";
  auto& r = o.robust;
  app->add_option("--robust-init-window-s", r.init_window_s, "Initial tilt, null and sensor noise measured over this (still)")
      ->capture_default_str()->group(g);
  app->add_option("--robust-tau-motion-s", r.tau_motion_s, "Inclination-correction time constant while moving")
      ->capture_default_str()->group(g);
  app->add_option("--robust-tau-rest-s", r.tau_rest_s, "Correction time constant at rest")->capture_default_str()->group(g);
  app->add_option("--robust-tau-recover-s", r.tau_recover_s, "Correction time constant after saturation or a gap")
      ->capture_default_str()->group(g);
  app->add_option("--robust-rest-window-s", r.rest_window_s, "Rest-detection window")->capture_default_str()->group(g);
  app->add_option("--robust-rest-noise-factor", r.rest_noise_factor,
                  "Rest if gyro and accelerometer SDs are below this times their measured noise")
      ->capture_default_str()->group(g);
  app->add_option("--robust-rest-null-tau-s", r.rest_null_tau_s, "At rest the null follows the rest estimate with this")
      ->capture_default_str()->group(g);
  app->add_option("--robust-bias-bound-dps", r.bias_bound_dps, "The null stays within this of the last trusted null")
      ->capture_default_str()->group(g);
  app->add_option("--robust-bias-motion-tau-s", r.bias_motion_tau_s, "Bias tracking during motion, time constant; 0 = off")
      ->capture_default_str()->group(g);
  app->add_flag("!--robust-no-clip-bridge", r.bridge_clipped_gyro, "Do not estimate the rate above the gyro's full scale")
      ->group(g);
  app->add_option("--robust-chain", o.robust_chain,
                  "Specific-force compensation: none, hip (hip fixed) or ankle (ankle fixed)")
      ->check(CLI::IsMember({"none", "hip", "ankle"}))->capture_default_str()->group(g);
  auto& geo = r.geometry;
  app->add_option("--thigh-length-m", geo.thigh_length_m, "Hip to knee")->capture_default_str()->group(g);
  app->add_option("--shank-length-m", geo.shank_length_m, "Knee to ankle")->capture_default_str()->group(g);
  app->add_option("--thigh-cluster-m", geo.thigh_cluster_m, "Knee to thigh cluster, along the thigh")
      ->capture_default_str()->group(g);
  app->add_option("--shank-cluster-m", geo.shank_cluster_m, "Ankle to shank cluster, along the shank")
      ->capture_default_str()->group(g);
  app->add_option("--thigh-offset-m", geo.thigh_offset_m, "Thigh cluster off the segment axis, along its y (fit-chain fits it)")
      ->capture_default_str()->group(g);
  app->add_option("--shank-offset-m", geo.shank_offset_m, "Shank cluster off the segment axis, along its y")
      ->capture_default_str()->group(g);
  app->add_flag("--robust-align", r.align_at_start,
                "Remove mounting offsets at the end of the initial window (subject in the stated pose)")
      ->group(g);
  app->add_option("--robust-align-knee-deg", r.align_knee_deg, "Knee flexion of that pose (0 = standing straight)")
      ->capture_default_str()->group(g);
  app->add_option("--robust-align-shank-tilt-deg", r.align_shank_tilt_deg, "Shank tilt of that pose (0 = vertical)")
      ->capture_default_str()->group(g);
}
}  // namespace

void add_method_options(CLI::App* app, MethodOptions& o) {
  add_robust_options(app, o);
  const char* g = "Method parameters (Williamson & Andrews 2001; the same for thigh and shank)";
  auto& s = o.seg;
  app->add_option("--init-window-s", s.init_window_s, "Initial tilt and null averaged over this, eqs. (2)-(3) [50 samples]")
      ->capture_default_str()->group(g);
  app->add_option("--check-period-s", s.check_period_s, "Auto-null and auto-reset checked this often [10 samples]")
      ->capture_default_str()->group(g);
  app->add_option("--null-window-s", s.null_window_s, "Stillness window of eq. (6), null average of eq. (7) [45 samples]")
      ->capture_default_str()->group(g);
  app->add_option("--still-sigma-deg", s.still_sigma_deg, "sigma of eq. (6): accelerometer-tilt SD that counts as still")
      ->capture_default_str()->group(g);
  app->add_option("--reset-window-s", s.reset_window_s, "Averaging window of eqs. (8)-(9) [30 samples]")
      ->capture_default_str()->group(g);
  app->add_option("--reset-threshold-deg", s.reset_threshold_deg, "lambda of eq. (8)")->capture_default_str()->group(g);
  app->add_option("--accel-filter-order", s.accel_filter_order, "Butterworth order of the accelerometer tilt used for resets")
      ->capture_default_str()->group(g);
  app->add_option("--accel-filter-hz", s.accel_filter_hz, "Its cut-off (gd = 16 samples at 100 Hz)")
      ->capture_default_str()->group(g);
  app->add_option("--reset-rule", o.reset_rule, "cumulative, or literal (eq. 9 read literally: unstable)")
      ->check(CLI::IsMember({"cumulative", "literal"}))->capture_default_str()->group(g);
  app->add_option("--max-gap-s", s.max_gap_s, "A time step above this is a gap (flag bit 4, warning)")
      ->capture_default_str()->group(g);
  app->add_option("--gyro-range-dps", s.gyro_range_dps, "Gyro full scale; |gz| at or beyond is saturated (paper: 100)")
      ->capture_default_str()->group(g);
  app->add_option("--accel-range-g", s.accel_range_g, "Accelerometer full scale (paper: 2)")->capture_default_str()->group(g);
  app->add_flag("--fast-atan2", s.fast_atan2,
                "Methods A-F: accelerometer tilt of eq. (1) by the minimax polynomial of fast_math.hpp instead of "
                "std::atan2 (|error| <= 6e-9 rad = 3.4e-7 deg); what makes `eval`'s lock-step batch fast")
      ->group(g);
  app->add_option("--velocity-lowpass-hz", o.velocity_lowpass_hz, "2nd-order low-pass on the velocity output; 0 = off (paper: 10)")
      ->capture_default_str()->group(g);
  app->add_option("--thigh-previous-null-dps", o.thigh_previous_null_dps,
                  "Methods A/D: thigh gyro null from a previous day [default: <trial>.nulls.csv, else 0]")->group(g);
  app->add_option("--shank-previous-null-dps", o.shank_previous_null_dps, "Methods A/D: shank null, as above")->group(g);
  app->add_option("--sample-rate-hz", o.sample_rate_hz,
                  "Nominal rate the windows are sized for; 0 = 1 / median dt of the trial (dt itself is per sample)")
      ->check(CLI::Range(0.0, 1e6))->capture_default_str()->group(g);
}

Convention parse_convention(const std::string& s) {
  if (s == "flexion") return Convention::kFlexion;
  if (s == "included") return Convention::kIncluded;
  throw Error{kUsage, "--convention '" + s + "': expected flexion or included"};
}

std::string method_help(bool paper_only) {
  std::string s;
  for (Method m : kEveryMethod) {
    const MethodInfo& i = method_info(m);
    if (paper_only && !i.paper) continue;
    if (!s.empty()) s += "; ";
    s += fmt::format("{}: {}", i.name, i.summary);
  }
  return s;
}

std::vector<Method> parse_methods(const std::vector<std::string>& names) {
  std::vector<Method> out;
  for (const auto& n : names) {
    Method m{};
    try {
      m = parse_method(n);
    } catch (const std::invalid_argument& e) {
      throw Error{kUsage, std::string("--methods: ") + e.what()};
    }
    if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
  }
  if (out.empty()) throw Error{kUsage, "--methods: no method given"};
  return out;
}

std::vector<double> parse_cutoffs(const std::vector<std::string>& items) {
  std::vector<double> out;
  for (const auto& s : items) {
    double v = 0;
    if (s == "none" || s == "0") {
      v = 0;
    } else {
      std::string t = s;
      if (t.size() > 2 && t.ends_with("Hz")) t.resize(t.size() - 2);
      if (!io::parse_double(t, v) || !std::isfinite(v) || v <= 0.0 || t.empty()) {
        throw Error{kUsage, "--cutoffs: '" + s + "' is neither 'none' nor a positive frequency in Hz"};
      }
      if (v < kMinCutoffHz) {
        throw Error{kUsage, fmt::format("--cutoffs: {} Hz is out of range: none, or at least {} Hz", s, kMinCutoffHz)};
      }
    }
    if (std::find(out.begin(), out.end(), v) == out.end()) out.push_back(v);
  }
  return out;
}

std::string cutoff_label(double hz) { return hz == 0.0 ? "unfiltered" : fmt::format("{} Hz", hz); }

void add_config_option(CLI::App* app, std::string& path) {
  app->add_option("--config", path,
                  "Read options from an INI/TOML file: long option names as keys (optionally under [" +
                      app->get_name() + "]); the command line wins")
      ->check(CLI::ExistingFile)->configurable(false);
}

void apply_config(CLI::App* app, const std::string& path) {
  if (path.empty()) return;
  // Read whole by CLI11, and quoted in its messages: a 256 MB file took 1 GB and printed 268 MB.
  constexpr std::uintmax_t kMaxConfigBytes = std::uintmax_t{1} << 20;
  std::error_code ec;
  const std::uintmax_t bytes = fs::file_size(path, ec);
  if (!ec && bytes > kMaxConfigBytes) {
    throw Error{kUsage, fmt::format("--config {}: {} bytes; a configuration file may have at most {} (1 MiB)", path,
                                    bytes, kMaxConfigBytes)};
  }
  std::vector<CLI::ConfigItem> items;
  try {
    items = CLI::ConfigTOML().from_file(path);
  } catch (const CLI::Error& e) {
    throw Error{kUsage, fmt::format("--config {}: {}", path, e.what())};
  }
  // Top-level keys are shared by every subcommand, `[NAME]` sections belong to subcommand NAME; a section
  // key wins over the same top-level key, the command line over both. A top-level key that only another
  // subcommand has, and another subcommand's section, are ignored; a key no subcommand has is an error.
  const CLI::App* root = app->get_parent() != nullptr ? app->get_parent() : app;
  auto subcommand_named = [&](const std::string& n) -> const CLI::App* {
    for (const CLI::App* sub : root->get_subcommands({})) {
      if (sub->get_name() == n) return sub;
    }
    return nullptr;
  };
  auto option_of = [](const CLI::App* a, const std::string& name) -> const CLI::Option* {
    const CLI::Option* o = a->get_option_no_throw("--" + name);
    return o != nullptr && o->get_configurable() ? o : nullptr;
  };
  struct Value {
    CLI::Option* opt{nullptr};
    std::string key;
    int scope{0};  // 0 top level, 1 this subcommand's section
    std::vector<std::string> inputs;
  };
  std::vector<Value> values;
  for (const auto& item : items) {
    if (item.name == "++" || item.name == "--") continue;  // section markers
    int scope = 0;
    if (!item.parents.empty()) {
      if (item.parents.size() == 1 && item.parents[0] == app->get_name()) {
        scope = 1;
      } else if (item.parents.size() == 1 && subcommand_named(item.parents[0]) != nullptr) {
        continue;  // another subcommand's section
      } else {
        std::string section;
        for (const auto& p : item.parents) section += (section.empty() ? "" : ".") + p;
        throw Error{kUsage, fmt::format("--config {}: [{}] is not a subcommand (sections are subcommand names, e.g. "
                                        "[estimate], [eval])", path, section)};
      }
    }
    std::string name = item.name;
    std::replace(name.begin(), name.end(), '_', '-');
    CLI::Option* opt = app->get_option_no_throw("--" + name);
    if (opt == nullptr || !opt->get_configurable()) {
      bool elsewhere = false;
      for (const CLI::App* sub : root->get_subcommands({})) elsewhere = elsewhere || option_of(sub, name) != nullptr;
      if (scope == 0 && elsewhere) continue;  // shared file, a key of another subcommand
      throw Error{kUsage, fmt::format("--config {}: unknown option '{}' for `gyrogonio {}`{}", path, item.name,
                                      app->get_name(), elsewhere ? " (another subcommand's: move it to its section)" : "")};
    }
    auto same = std::find_if(values.begin(), values.end(), [&](const Value& v) { return v.opt == opt; });
    if (same == values.end()) {
      values.push_back({opt, item.name, scope, item.inputs});
    } else if (scope > same->scope) {
      *same = {opt, item.name, scope, item.inputs};  // the section's value replaces the top level's
    } else if (scope == same->scope) {
      same->inputs.insert(same->inputs.end(), item.inputs.begin(), item.inputs.end());  // a repeated key
    }
  }
  for (auto& v : values) {
    try {
      if (v.opt->count() > 0) {
        if (v.opt->get_name() != "--map") continue;  // given on the command line
        // --map adds to the file's map: the file's terms for the names the command line does not map.
        std::vector<std::string> given = v.opt->results();
        auto mapped = [&](const std::string& term) {
          const std::string n = term.substr(0, term.find('='));
          return std::any_of(given.begin(), given.end(), [&](const std::string& g) { return g.substr(0, g.find('=')) == n; });
        };
        std::vector<std::string> merged;
        for (const auto& term : v.inputs) {
          if (!mapped(term)) merged.push_back(term);
        }
        merged.insert(merged.end(), given.begin(), given.end());
        v.opt->clear();
        v.opt->add_result(merged);
      } else if (v.opt->get_items_expected_max() == 1 && v.inputs.size() > 1) {
        // CLI11 splits an INI value at its commas: `thigh-axes = x=ay,y=-ax,z=gz` is one value.
        std::string joined;
        for (const auto& part : v.inputs) joined += (joined.empty() ? "" : ",") + part;
        v.opt->add_result(joined);
      } else {
        v.opt->add_result(v.inputs);
      }
      v.opt->run_callback();
    } catch (const CLI::Error& e) {
      throw Error{kUsage, fmt::format("--config {}: {}: {}", path, v.key, e.what())};
    }
  }
}

namespace {
bool has_glob_chars(const std::string& s) { return s.find_first_of("*?[") != std::string::npos; }
}  // namespace

std::vector<std::string> expand_inputs(const std::vector<std::string>& args) {
  std::vector<std::string> out;
  for (const auto& a : args) {
    std::error_code ec;
    if (fs::is_directory(a, ec)) {
      std::vector<std::string> found;
      for (auto it = fs::recursive_directory_iterator(a, fs::directory_options::skip_permission_denied, ec);
           !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (it->is_regular_file(ec) && io::is_trial_file(it->path().string())) found.push_back(it->path().string());
      }
      if (ec) throw Error{kIo, fmt::format("cannot list '{}': {}", a, ec.message())};
      std::sort(found.begin(), found.end());
      if (found.empty()) throw Error{kUsage, fmt::format("no trial files (*.csv) in directory '{}'", a)};
      out.insert(out.end(), found.begin(), found.end());
    } else if (!fs::exists(a, ec) && has_glob_chars(a)) {
      glob_t g{};
      const int rc = ::glob(a.c_str(), 0, nullptr, &g);
      std::vector<std::string> found;
      if (rc == 0) {
        for (std::size_t i = 0; i < g.gl_pathc; ++i) {
          const std::string p = g.gl_pathv[i];
          if (io::is_trial_file(p) && fs::is_regular_file(p, ec)) found.push_back(p);
        }
      }
      ::globfree(&g);
      if (found.empty()) throw Error{kUsage, fmt::format("no trial files match '{}'", a)};
      out.insert(out.end(), found.begin(), found.end());
    } else {
      if (a != "-" && !fs::exists(a, ec)) throw Error{kIo, fmt::format("cannot open '{}': No such file or directory", a)};
      out.push_back(a);
    }
  }
  // Remove repeats, keeping the first occurrence.
  std::vector<std::string> unique;
  for (const auto& p : out) {
    if (std::find(unique.begin(), unique.end(), p) == unique.end()) unique.push_back(p);
  }
  if (unique.empty()) throw Error{kUsage, "no input trials"};
  return unique;
}

std::size_t job_threads(int jobs) {
  return jobs > 0 ? static_cast<std::size_t>(jobs) : std::max(1u, std::thread::hardware_concurrency());
}

void parallel_for(std::size_t n, int jobs, bool progress, const std::function<void(std::size_t)>& fn) {
  parallel_for_ranges(n, 1, jobs, progress, [&fn](std::size_t b, std::size_t) { fn(b); });
}

void parallel_for_ranges(std::size_t n, std::size_t chunk, int jobs, bool progress,
                         const std::function<void(std::size_t, std::size_t)>& fn) {
  if (n == 0) return;
  chunk = std::max<std::size_t>(chunk, 1);
  const std::size_t ranges = (n + chunk - 1) / chunk;
  const std::size_t threads = std::min(job_threads(jobs), ranges);
  std::vector<std::exception_ptr> errors(ranges);
  std::atomic<std::size_t> next{0}, done{0};
  auto worker = [&] {
    for (;;) {
      const std::size_t r = next.fetch_add(1);
      if (r >= ranges) return;
      const std::size_t b = r * chunk, e = std::min(n, b + chunk);
      try {
        fn(b, e);
      } catch (...) {
        errors[r] = std::current_exception();
      }
      done.fetch_add(e - b);
    }
  };
  const bool bar = progress && n >= 8 && ::isatty(2) == 1;
  std::vector<std::thread> pool;
  for (std::size_t k = 1; k < threads; ++k) pool.emplace_back(worker);
  if (bar) {
    // The calling thread draws; the pool (at least one thread) works.
    if (pool.empty()) pool.emplace_back(worker);
    std::size_t shown = static_cast<std::size_t>(-1);
    for (;;) {
      const std::size_t d = done.load();
      if (d != shown) {
        const std::size_t width = 30, filled = width * d / n;
        fmt::print(stderr, "\r[{}{}] {}/{} trials", std::string(filled, '#'), std::string(width - filled, ' '), d, n);
        std::fflush(stderr);
        shown = d;
      }
      if (d == n) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    fmt::print(stderr, "\r{}\r", std::string(60, ' '));
  } else {
    worker();
  }
  for (auto& t : pool) t.join();
  for (auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

void apply_guard(const std::function<void(io::FileGuard&)>& fill) {
  io::FileGuard g;
  fill(g);
  try {
    g.check();
  } catch (const std::invalid_argument& e) {
    throw Error{kUsage, e.what()};
  }
}

void guard_trials(io::FileGuard& g, const std::vector<std::string>& paths) {
  for (const auto& p : paths) {
    g.input(p, "the input trial");
    if (p != "-") g.input(io::sidecar_nulls_path(p), "the sidecar of " + p);
  }
}

void guard_common(io::FileGuard& g, const InputOptions& in, const std::string& config) {
  g.input(in.calibration, "--calibration");
  g.input(config, "--config");
}

void run_guarded(const std::function<void()>& fn) {
  io::install_cleanup_handlers();
  try {
    fn();
  } catch (const io::InputError& e) {
    throw Error{kInputData, e.what()};
  } catch (const io::IoError& e) {
    throw Error{kIo, e.what()};
  } catch (const std::invalid_argument& e) {
    throw Error{kUsage, e.what()};
  }
}

}  // namespace gyrogonio::cli
