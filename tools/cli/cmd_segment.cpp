// SPDX-License-Identifier: MIT
// gyrogonio segment: one segment's inclination from a single-segment CSV, planar
// (t_s, ax_g, ay_g, gz_dps) or 6-axis (t_s, ax_g, ay_g, az_g, gx_dps, gy_dps, gz_dps).
// Output: t_s, tilt_deg, rate_dps, null_dps, up_x, up_y, up_z, flags, where up is the estimated world
// up in sensor axes (a unit vector; for planar input (cos tilt, −sin tilt, 0)).
#include "cli/common.hpp"
#include "cli/segment.hpp"
#include "cli/tables.hpp"
#include "io/csv.hpp"
#include "io/output.hpp"
#include "io/trial.hpp"

#include <gyrogonio/inclination.hpp>
#include <gyrogonio/robust.hpp>

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <variant>

namespace gyrogonio::cli {

struct SegmentOptions {
  std::string input;
  std::string output{"-"};
  std::string method;  // default: inclination for 6-axis input, robust for planar
  double sample_rate_hz{0.0};
  InclinationParams incl;
  ReadingOptions reading;
  std::string config;
};

namespace {

constexpr std::size_t kFlushBytes = 1 << 16;
constexpr std::size_t kRateProbeRows = 256;

struct Row {
  double t_s{};
  std::array<double, 6> v{};  // ax ay az gx gy gz (az, gx, gy = 0 for planar input)
  std::array<double, 3> ref_up{};
  double ref_tilt_deg{};
  double movement{};
};

class SegmentReader {
 public:
  SegmentReader(const std::string& path, const io::TrialOptions& t)
      : csv_(path, io::CsvOptions{t.delimiter, t.units_row}), opts_(t) {
    if (csv_.units_row_line() > 0) {
      stats_.units_row = fmt::format("{}:{}", csv_.path(), csv_.units_row_line());
      stats_.units_row_text = csv_.units_row_text();
    }
    auto col = [&](const char* name) { return csv_.find_column(name); };
    cols_ = {col("t_s"), col("ax_g"), col("ay_g"), col("az_g"), col("gx_dps"), col("gy_dps"), col("gz_dps")};
    for (const char* need : {"t_s", "ax_g", "ay_g", "gz_dps"}) {
      if (col(need) < 0) {
        throw io::InputError(path, 1, 1,
                             fmt::format("no column '{}': a single-segment file has t_s, ax_g, ay_g, gz_dps (planar) "
                                         "or t_s, ax_g, ay_g, az_g, gx_dps, gy_dps, gz_dps (6-axis)",
                                         need));
      }
    }
    const int extra = (cols_[3] >= 0) + (cols_[4] >= 0) + (cols_[5] >= 0);
    if (extra != 0 && extra != 3) {
      throw io::InputError(path, 1, 1, "a 6-axis file needs all of az_g, gx_dps, gy_dps (some are missing)");
    }
    six_axis_ = extra == 3;
    ref_ = {col("ref_up_x"), col("ref_up_y"), col("ref_up_z"), col("ref_tilt_deg"), col("movement")};
    const int ups = (ref_[0] >= 0) + (ref_[1] >= 0) + (ref_[2] >= 0);
    if (ups != 0 && ups != 3) throw io::InputError(path, 1, 1, "ref_up needs all of ref_up_x, ref_up_y, ref_up_z");
  }
  bool six_axis() const noexcept { return six_axis_; }
  bool has_ref_up() const noexcept { return ref_[0] >= 0; }
  bool has_ref_tilt() const noexcept { return ref_[3] >= 0; }
  bool has_movement() const noexcept { return ref_[4] >= 0; }

  /// The next row; a row whose time repeats the previous one's is dropped (counted; --repeated-time
  /// drop) or an error (--repeated-time error). A time that goes back is the estimator's to flag.
  bool next(Row& r) {
    for (;;) {
      if (!csv_.next(fields_)) return false;
      if (read_row(r)) return true;
    }
  }
  /// The reading warnings so far (a skipped units row, dropped repeated times), in the knee reader's words.
  void warn_reading() const {
    for (const auto& w : io::describe(stats_, opts_)) warn(w);
  }

 private:
  bool read_row(Row& r) {
    auto get = [&](int c, double& out) {
      if (c < 0) {
        out = 0.0;
        return;
      }
      if (!io::parse_double(fields_[static_cast<std::size_t>(c)], out)) {
        csv_.fail(csv_.column(static_cast<std::size_t>(c)),
                  fmt::format("'{}' is not a number", fields_[static_cast<std::size_t>(c)]));
      }
    };
    const auto tc = static_cast<std::size_t>(cols_[0]);
    if (!io::parse_double(fields_[tc], r.t_s)) {
      csv_.fail(csv_.column(tc), fmt::format("t_s: expected a number, found '{}'{}", fields_[tc].substr(0, 40),
                                             csv_.rows() == 1 ? "; a units row under the header? --units-row skips it"
                                                              : ""));
    }
    // Divided, not multiplied by 1e-3: the quotient is the correctly rounded number of seconds.
    if (opts_.time_unit == io::TimeUnit::kMs) r.t_s /= 1e3;
    else if (opts_.time_unit == io::TimeUnit::kUs) r.t_s /= 1e6;
    if (have_last_ && r.t_s == last_t_) {
      if (opts_.repeated_time == io::RepeatedTime::kError) {
        csv_.fail(csv_.column(tc), fmt::format("t_s: time must increase strictly: {} after {} (a repeated time "
                                               "stamp: --repeated-time drop drops such rows)", fields_[tc], last_t_));
      }
      if (stats_.repeated_time++ == 0) stats_.first_repeated_time = fmt::format("{}:{}:{}", csv_.path(), csv_.line(), csv_.column(tc));
      return false;
    }
    if (std::isfinite(r.t_s)) {
      last_t_ = r.t_s;
      have_last_ = true;
    }
    get(cols_[1], r.v[0]);
    get(cols_[2], r.v[1]);
    get(cols_[3], r.v[2]);
    get(cols_[4], r.v[3]);
    get(cols_[5], r.v[4]);
    get(cols_[6], r.v[5]);
    get(ref_[0], r.ref_up[0]);
    get(ref_[1], r.ref_up[1]);
    get(ref_[2], r.ref_up[2]);
    get(ref_[3], r.ref_tilt_deg);
    get(ref_[4], r.movement);
    return true;
  }

 public:
  const std::string& path() const noexcept { return csv_.path(); }

 private:
  io::CsvReader csv_;
  io::TrialOptions opts_;
  io::InputStats stats_;  ///< only the reading fields: units row, repeated times
  double last_t_{0.0};
  bool have_last_{false};
  std::array<int, 7> cols_{};
  std::array<int, 5> ref_{};
  std::vector<std::string_view> fields_;
  bool six_axis_{false};
};

struct OutRow {
  double t_s, tilt_deg, rate_dps, null_dps;
  std::array<double, 3> up;
  std::uint32_t flags;
};

void write_row(fmt::memory_buffer& b, const OutRow& o) {
  if (std::isfinite(o.t_s)) {
    fmt::format_to(std::back_inserter(b), "{}", o.t_s);
  } else {
    const std::string t = fmt_double(o.t_s);
    b.append(t.data(), t.data() + t.size());
  }
  for (double v : {o.tilt_deg, o.rate_dps, o.null_dps, o.up[0], o.up[1], o.up[2]}) {
    b.push_back(',');
    append_fixed6(b, v);
  }
  fmt::format_to(std::back_inserter(b), ",{}\n", o.flags);
}

ImuSample<double> imu(const Row& r) { return {r.v[0], r.v[1], r.v[2], r.v[3], r.v[4], r.v[5]}; }

OutRow from_inclination(double t, const InclinationOutput<double>& o) {
  return {t, o.sagittal_tilt_deg, o.rate_dps[2], o.bias_dps[2], o.up, o.flags};
}

std::string default_method(bool six_axis) { return six_axis ? "inclination" : "robust"; }

void check_method(const std::string& m) {
  if (m != "inclination" && m != "inclination-offline" && m != "robust") {
    throw Error{kUsage, fmt::format("segment method {}: expected inclination, inclination-offline or robust", m)};
  }
}

/// A causal method, one row at a time.
class OnlineSegment {
 public:
  OnlineSegment(const std::string& method, const InclinationParams& p, double rate) {
    if (method == "inclination") {
      est_.emplace<InclinationEstimator<double>>(p, rate);
    } else {
      RobustParams rp;
      rp.chain = ChainModel::kNone;  // one segment: no chain to compensate
      est_.emplace<RobustSegmentEstimator<double>>(rp, rate, RobustLimits::from(p), "segment");
    }
  }
  OutRow update(const Row& r) {
    if (auto* e = std::get_if<InclinationEstimator<double>>(&est_)) return from_inclination(r.t_s, e->update(r.t_s, imu(r)));
    auto& e = std::get<RobustSegmentEstimator<double>>(est_);
    const auto res = e.update(r.t_s, ClusterSample<double>{r.v[0], r.v[1], r.v[5]});
    const double th = res.tilt_deg * std::numbers::pi / 180.0;
    return {r.t_s, res.tilt_deg, res.rate_dps, res.null_dps, {std::cos(th), -std::sin(th), 0.0}, res.flags};
  }

 private:
  std::variant<std::monostate, InclinationEstimator<double>, RobustSegmentEstimator<double>> est_;
};

/// Every row of a loaded trial through `method` (the offline one needs them all).
std::vector<OutRow> estimate_rows(const std::string& method, const InclinationParams& p, double rate,
                                  const std::vector<Row>& rows) {
  std::vector<OutRow> out;
  out.reserve(rows.size());
  if (method == "inclination-offline") {
    std::vector<double> t(rows.size());
    std::vector<ImuSample<double>> in(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      t[i] = rows[i].t_s;
      in[i] = imu(rows[i]);
    }
    std::vector<InclinationOutput<double>> res(rows.size());
    smooth_inclination<double>(p, rate, t, in, res);
    for (std::size_t i = 0; i < rows.size(); ++i) out.push_back(from_inclination(t[i], res[i]));
    return out;
  }
  OnlineSegment est(method, p, rate);
  for (const auto& r : rows) out.push_back(est.update(r));
  return out;
}

double rate_of(const std::vector<Row>& rows, double given, const std::string& path) {
  if (given > 0.0) return given;
  std::vector<double> t;
  for (std::size_t i = 0; i < std::min(rows.size(), kRateProbeRows); ++i) t.push_back(rows[i].t_s);
  const double rate = io::median_rate_hz(t);
  if (!std::isfinite(rate) || rate <= 0.0) {
    throw io::InputError(path, 2, 1, "the first rows give no sample rate: give --sample-rate-hz");
  }
  io::check_data_rate(path, rate);  // t_s in ms or us: an error that names --time-unit
  return rate;
}

}  // namespace

void run_segment(const SegmentOptions& o) {
  apply_guard([&](io::FileGuard& g) {
    g.input(o.input, "the input trial");
    g.input(o.config, "--config");
    g.output(o.output, "-o");
  });
  io::TrialOptions topts;
  o.reading.apply(topts);
  SegmentReader reader(o.input, topts);
  const std::string method = o.method.empty() ? default_method(reader.six_axis()) : o.method;
  check_method(method);
  if (method == "robust" && reader.six_axis()) {
    warn("-m robust on a 6-axis file uses ax_g, ay_g and gz_dps only (the planar method)");
  }
  std::vector<Row> rows;
  Row row;
  const bool batch = method == "inclination-offline";
  while ((batch || rows.size() < kRateProbeRows) && reader.next(row)) rows.push_back(row);
  if (rows.empty()) throw io::InputError(o.input, 2, 1, "no data rows after the header");
  const double rate = rate_of(rows, o.sample_rate_hz, o.input);

  io::AtomicOutput out(o.output);
  fmt::memory_buffer buf;
  const std::string_view header = "t_s,tilt_deg,rate_dps,null_dps,up_x,up_y,up_z,flags\n";
  buf.append(header.data(), header.data() + header.size());
  std::size_t faults = 0;
  auto emit = [&](const OutRow& r) {
    write_row(buf, r);
    faults += (r.flags & (kInputNonFinite | kTimeNonIncreasing)) ? 1 : 0;
    if (buf.size() >= kFlushBytes) {
      out.write({buf.data(), buf.size()});
      buf.clear();
    }
  };
  // Parameters out of range throw std::invalid_argument: a usage error (run_guarded).
  if (batch) {
    for (const auto& r : estimate_rows(method, o.incl, rate, rows)) emit(r);
  } else {
    OnlineSegment est(method, o.incl, rate);
    for (const auto& r : rows) emit(est.update(r));
    while (reader.next(row)) emit(est.update(row));
  }
  out.write({buf.data(), buf.size()});
  out.commit();
  reader.warn_reading();
  if (faults > 0) {
    warn(fmt::format("{}: {} row(s) with a non-finite value or a time that did not increase (flagged, held)",
                     o.input, faults));
  }
}

void run_eval_segment(const SegmentEvalOptions& o) {
  const Format format = parse_format(o.format);
  if (format == Format::kJson) throw Error{kUsage, "--segment: --format text, markdown or csv"};
  for (const auto& m : o.methods) check_method(m);
  const auto paths = expand_inputs(o.trials);
  apply_guard([&](io::FileGuard& g) {
    for (const auto& p : paths) g.input(p, "the input trial");
    g.output(o.output, "-o");
  });
  struct Line {
    std::string trial, method, reference;
    double moving{NAN}, all{NAN};
  };
  std::vector<Line> lines;
  // Parameters out of range throw std::invalid_argument: a usage error (run_guarded).
  for (const auto& path : paths) {
    io::TrialOptions topts;
    o.reading.apply(topts);
    SegmentReader reader(path, topts);
    if (!reader.has_ref_up() && !reader.has_ref_tilt()) {
      throw io::InputError(path, 1, 1, "no reference: --segment needs ref_up_x, ref_up_y, ref_up_z or ref_tilt_deg");
    }
    std::vector<Row> rows;
    Row row;
    while (reader.next(row)) rows.push_back(row);
    if (rows.empty()) throw io::InputError(path, 2, 1, "no data rows after the header");
    reader.warn_reading();
    const double rate = rate_of(rows, o.sample_rate_hz, path);
    std::vector<std::string> methods = o.methods;
    if (methods.empty()) {
      methods = reader.six_axis() ? std::vector<std::string>{"inclination", "inclination-offline"}
                                  : std::vector<std::string>{"robust"};
    }
    const bool by_up = reader.has_ref_up();
    for (const auto& m : methods) {
      const auto est = estimate_rows(m, o.incl, rate, rows);
      double sm = 0, sa = 0;
      long nm = 0, na = 0;
      for (std::size_t i = 0; i < rows.size(); ++i) {
        double e;
        if (by_up) {
          const auto& r = rows[i].ref_up;
          const double n = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
          if (!std::isfinite(n) || n <= 0.0) continue;
          const auto& u = est[i].up;
          const double c = (u[0] * r[0] + u[1] * r[1] + u[2] * r[2]) / n;
          e = std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / std::numbers::pi;
        } else {
          if (!std::isfinite(rows[i].ref_tilt_deg)) continue;
          e = std::remainder(est[i].tilt_deg - rows[i].ref_tilt_deg, 360.0);
        }
        if (!std::isfinite(e)) continue;
        sa += e * e;
        ++na;
        if (rows[i].movement == 1.0) {
          sm += e * e;
          ++nm;
        }
      }
      lines.push_back({path, m, by_up ? "ref_up" : "ref_tilt_deg",
                       reader.has_movement() && nm > 0 ? std::sqrt(sm / static_cast<double>(nm)) : NAN,
                       na > 0 ? std::sqrt(sa / static_cast<double>(na)) : NAN});
    }
  }
  // Mean per method over the trials, in the order the methods first appear.
  std::vector<std::string> order;
  for (const auto& l : lines) {
    if (std::find(order.begin(), order.end(), l.method) == order.end()) order.push_back(l.method);
  }
  auto num = [](double v) { return std::isfinite(v) ? fmt::format("{:.3f}", v) : std::string("-"); };
  std::string text;
  if (format == Format::kCsv) {
    text = "trial,method,reference,rms_moving_deg,rms_all_deg\n";
    for (const auto& l : lines) {
      text += fmt::format("{},{},{},{},{}\n", io::csv_quote(l.trial), l.method, l.reference,
                          std::isfinite(l.moving) ? fmt_double(l.moving) : "", fmt_double(l.all));
    }
  } else {
    const bool md = format == Format::kMarkdown;
    text = md ? "| trial | method | reference | RMS, movement == 1 (deg) | RMS, all rows (deg) |\n|---|---|---|---:|---:|\n"
              : fmt::format("{:<48} {:<20} {:<13} {:>14} {:>12}\n", "trial", "method", "reference",
                            "RMS moving", "RMS all");
    auto line = [&](const std::string& a, const std::string& b, const std::string& c, double d, double e) {
      text += md ? fmt::format("| {} | {} | {} | {} | {} |\n", a, b, c, num(d), num(e))
                 : fmt::format("{:<48} {:<20} {:<13} {:>14} {:>12}\n", a, b, c, num(d), num(e));
    };
    for (const auto& l : lines) line(l.trial, l.method, l.reference, l.moving, l.all);
    for (const auto& m : order) {
      double sm = 0, sa = 0;
      int nm = 0, na = 0;
      for (const auto& l : lines) {
        if (l.method != m) continue;
        if (std::isfinite(l.moving)) sm += l.moving, ++nm;
        if (std::isfinite(l.all)) sa += l.all, ++na;
      }
      line(fmt::format("mean over {} trial(s)", na), m, "", nm ? sm / nm : NAN, na ? sa / na : NAN);
    }
    if (!md) text += "angle between the estimated and the reference world-up in sensor axes (ref_up), or |tilt - ref_tilt_deg|\n";
  }
  io::write_file_atomically(o.output, text);
}

void setup_segment(CLI::App& app) {
  Command<SegmentOptions> cmd(app, "segment", "One segment's inclination from a single-segment CSV (planar or 6-axis)");
  CLI::App* sub = cmd.app();
  SegmentOptions* o = &cmd.options();
  sub->add_option("trial", o->input,
                  "Single-segment CSV: t_s,ax_g,ay_g,gz_dps (planar) or t_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps "
                  "(6-axis); - reads standard input")
      ->required();
  sub->add_option("-o,--output", o->output,
                  "Output CSV: t_s,tilt_deg,rate_dps,null_dps,up_x,up_y,up_z,flags (- = stdout; written atomically)")
      ->capture_default_str();
  sub->add_option("-m,--method", o->method,
                  "inclination (3-D, online; the default for 6-axis input), inclination-offline (forward-backward, "
                  "batch) or robust (planar; the default for planar input)")
      ->check(CLI::IsMember({"inclination", "inclination-offline", "robust"}));
  sub->add_option("--sample-rate-hz", o->sample_rate_hz, "Nominal rate; 0 = 1 / median dt of the first rows")
      ->capture_default_str();
  const char* g = "Inclination parameters (include/gyrogonio/inclination.hpp)";
  sub->add_option("--tau-acc-s", o->incl.tau_acc_s, "Inertial-frame accelerometer low-pass time constant")
      ->capture_default_str()->group(g);
  sub->add_option("--bias-motion-tau-s", o->incl.bias_motion_tau_s, "Bias from the correction in motion; 0 = off")
      ->capture_default_str()->group(g);
  sub->add_option("--rest-gyro-dps", o->incl.rest_gyro_dps, "Rest: |gyro - its low-pass| below this")
      ->capture_default_str()->group(g);
  sub->add_option("--rest-accel-g", o->incl.rest_accel_g, "Rest: |acc - its low-pass| below this")
      ->capture_default_str()->group(g);
  sub->add_option("--rest-min-s", o->incl.rest_min_s, "The rest test must hold this long")
      ->capture_default_str()->group(g);
  sub->add_option("--output-lead-s", o->incl.output_lead_s,
                  "Carry the output this far ahead by the current rate (the sensor's delay; BROAD's IMU: 0.004)")
      ->capture_default_str()->group(g);
  sub->add_option("--max-gap-s", o->incl.max_gap_s, "A dt above this is a gap")->capture_default_str()->group(g);
  sub->add_option("--gyro-range-dps", o->incl.gyro_range_dps, "Gyro full scale (inf: none)")->group(g);
  sub->add_option("--accel-range-g", o->incl.accel_range_g, "Accelerometer full scale (inf: none)")->group(g);
  add_reading_options(sub, o->reading);
  cmd.add_config();
  sub->footer(
      "tilt_deg: atan2(-up_y, up_x), the sagittal tilt of conventions.md (planar: the tilt itself). "
      "rate_dps, null_dps: about the sensor's z axis. flags: 1 initialising, 8 non-finite input, 16 time gap, "
      "32 time not increasing, 64 gyro saturated, 128 accel saturated, 256 uncertain, 512 at rest. "
      "Method and defaults: docs/six-axis.md.");
  cmd.run(run_segment);
}

static const Registrar reg{25, setup_segment};

}  // namespace gyrogonio::cli
