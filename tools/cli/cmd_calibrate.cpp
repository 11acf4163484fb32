// SPDX-License-Identifier: MIT
// gyrogonio calibrate: the ±1 g bench calibration of section 3.1 — from static recordings with each
// accelerometer axis pointing up (+1 g) and down (−1 g), the offset and scale of every axis, written
// as the calibration file that --calibration accepts. A 6-axis board's extra axes too: az from its own
// ±1 g pair, the gx and gy offsets from still recordings (rows az, gx, gy, written only when given).
#include "cli/common.hpp"
#include "io/calibration.hpp"
#include "io/csv.hpp"
#include "io/output.hpp"

#include <fmt/format.h>

#include <map>
#include <memory>

namespace gyrogonio::cli {

struct CalibrateOptions {
  // [cluster][accelerometer axis ax, ay, az][0 = +1 g, 1 = −1 g]
  std::string files[2][3][2];
  std::string gz_still[2];
  std::string gyro_still[2][2];  ///< [cluster][gx, gy]: 6-axis boards' other gyro axes
  double gz_scale{1.0};
  std::vector<std::string> map;
  std::string output;
  double max_sd_fraction{0.02};
  std::string config;
};

namespace {

constexpr const char* kCl[2] = {"thigh", "shank"};
constexpr const char* kAccel[3] = {"ax", "ay", "az"};
constexpr io::Axis kAccelAxis[3] = {io::Axis::kAx, io::Axis::kAy, io::Axis::kAz};
constexpr const char* kGyro[3] = {"gx", "gy", "gz"};
constexpr io::Axis kGyroAxis[3] = {io::Axis::kGx, io::Axis::kGy, io::Axis::kGz};

struct ColumnStats {
  double mean{NAN}, sd{NAN};
  std::size_t n{0};
};

ColumnStats column_stats(const std::string& path, std::string column) {
  io::CsvReader csv(path);
  const int c = csv.find_column(column);
  if (c < 0) throw io::InputError(path, 1, 1, fmt::format("missing column '{}' (use --map)", column));
  std::vector<std::string_view> f;
  double sum = 0, sum2 = 0;
  std::size_t n = 0;
  std::vector<double> vals;
  while (csv.next(f)) {
    double v = 0;
    const auto i = static_cast<std::size_t>(c);
    if (!io::parse_double(f[i], v)) csv.fail(csv.column(i), fmt::format("{}: expected a number, found '{}'", column, f[i]));
    if (!std::isfinite(v)) continue;
    vals.push_back(v);
    sum += v;
    ++n;
  }
  if (n == 0) throw io::InputError(path, csv.line() + 1, 1, fmt::format("no finite values in column '{}'", column));
  ColumnStats s;
  s.n = n;
  s.mean = sum / static_cast<double>(n);
  for (double v : vals) sum2 += (v - s.mean) * (v - s.mean);
  s.sd = n > 1 ? std::sqrt(sum2 / static_cast<double>(n - 1)) : 0.0;
  return s;
}

}  // namespace

void run_calibrate(const CalibrateOptions& o) {
  const auto cmap = io::parse_column_map(o.map);
  // The column of an accelerometer axis ("thigh_az_g") or a gyro axis ("thigh_gx_dps"), after --map.
  auto col = [&](int c, const char* axis, bool gyro) {
    std::string name = std::string(kCl[c]) + "_" + axis + (gyro ? "_dps" : "_g");
    for (const auto& [k, v] : cmap) {
      if (k == name) return v;
    }
    return name;
  };
  if (!(o.gz_scale != 0.0 && std::isfinite(o.gz_scale))) throw Error{kUsage, "--gz-scale must be finite and non-zero"};
  apply_guard([&](io::FileGuard& g) {
    for (int c = 0; c < 2; ++c) {
      for (int a = 0; a < 3; ++a) {
        for (int s = 0; s < 2; ++s) {
          g.input(o.files[c][a][s], fmt::format("--{}-{}-{}", kCl[c], kAccel[a], s == 0 ? "plus" : "minus"));
        }
      }
      g.input(o.gz_still[c], fmt::format("--{}-gz-still", kCl[c]));
      for (int a = 0; a < 2; ++a) g.input(o.gyro_still[c][a], fmt::format("--{}-{}-still", kCl[c], kGyro[a]));
    }
    g.input(o.config, "--config");
    g.output(o.output, "-o");
  });
  io::Calibration cal;
  int calibrated = 0;
  for (int c = 0; c < 2; ++c) {
    for (int a = 0; a < 3; ++a) {
      const std::string& plus = o.files[c][a][0];
      const std::string& minus = o.files[c][a][1];
      if (plus.empty() != minus.empty()) {
        throw Error{kUsage, fmt::format("--{0}-{1}-plus and --{0}-{1}-minus must be given together", kCl[c], kAccel[a])};
      }
      if (plus.empty()) continue;
      const ColumnStats p = column_stats(plus, col(c, kAccel[a], false));
      const ColumnStats m = column_stats(minus, col(c, kAccel[a], false));
      AxisCalibration ac;
      try {
        ac = AxisCalibration::from_plus_minus_1g(p.mean, m.mean);
      } catch (const std::invalid_argument& e) {
        throw io::InputError(plus, 1, 1, fmt::format("{} {}: {}", kCl[c], kAccel[a], e.what()));
      }
      for (const auto* s : {&p, &m}) {
        if (s->sd > o.max_sd_fraction * std::abs(ac.scale)) {
          warn(fmt::format("{} {}: the {} g recording is not static (SD {:.4g} is {:.1f}% of 1 g)", kCl[c], kAccel[a],
                           s == &p ? "+1" : "-1", s->sd, 100 * s->sd / std::abs(ac.scale)));
        }
      }
      if (ac.scale < 0) warn(fmt::format("{} {}: the axis reads less at +1 g than at -1 g (negative scale): "
                                         "swapped files or an inverted axis?", kCl[c], kAccel[a]));
      cal.at(static_cast<Cluster>(c), kAccelAxis[a]) = ac;
      fmt::print(stderr, "{} {}: offset {:.6g}, scale {:.6g} per g (from {} and {} samples)\n", kCl[c], kAccel[a],
                 ac.offset, ac.scale, p.n, m.n);
      ++calibrated;
    }
    AxisCalibration gz{0.0, o.gz_scale};
    if (!o.gz_still[c].empty()) {
      gz.offset = column_stats(o.gz_still[c], col(c, "gz", true)).mean;
      ++calibrated;
    }
    cal.at(static_cast<Cluster>(c), io::Axis::kGz) = gz;
    // A 6-axis board's gx and gy: the offset from a still recording, the gyro scale of --gz-scale.
    for (int a = 0; a < 2; ++a) {
      if (o.gyro_still[c][a].empty()) continue;
      const ColumnStats st = column_stats(o.gyro_still[c][a], col(c, kGyro[a], true));
      cal.at(static_cast<Cluster>(c), kGyroAxis[a]) = AxisCalibration{st.mean, o.gz_scale};
      fmt::print(stderr, "{} {}: offset {:.6g}, scale {:.6g} per deg/s (from {} samples)\n", kCl[c], kGyro[a], st.mean,
                 o.gz_scale, st.n);
      ++calibrated;
    }
  }
  if (calibrated == 0) {
    throw Error{kUsage, "calibrate: give at least one pair of recordings, e.g. --thigh-ax-plus F1 --thigh-ax-minus F2"};
  }
  io::write_file_atomically(o.output, io::format_calibration(cal));
}

void setup_calibrate(CLI::App& app) {
  Command<CalibrateOptions> cmd(
      app, "calibrate", "Offset and scale of each accelerometer axis from static +1 g / -1 g recordings (calibration file)");
  CLI::App* sub = cmd.app();
  CalibrateOptions* o = &cmd.options();
  for (int c = 0; c < 2; ++c) {
    for (int a = 0; a < 3; ++a) {
      for (int s = 0; s < 2; ++s) {
        sub->add_option(fmt::format("--{}-{}-{}", kCl[c], kAccel[a], s == 0 ? "plus" : "minus"), o->files[c][a][s],
                        fmt::format("Static recording (CSV) with the {} {} axis pointing {} ({} g): column {}_{}_g{}",
                                    kCl[c], kAccel[a], s == 0 ? "up" : "down", s == 0 ? "+1" : "-1", kCl[c], kAccel[a],
                                    a == 2 ? " (6-axis boards)" : ""))
            ->check(CLI::ExistingFile)->group("Recordings");
      }
    }
    sub->add_option(fmt::format("--{}-gz-still", kCl[c]), o->gz_still[c],
                    fmt::format("Optional still recording: its mean {}_gz_dps becomes the gyro offset", kCl[c]))
        ->check(CLI::ExistingFile)->group("Recordings");
    for (int a = 0; a < 2; ++a) {
      sub->add_option(fmt::format("--{}-{}-still", kCl[c], kGyro[a]), o->gyro_still[c][a],
                      fmt::format("6-axis boards: a still recording whose mean {}_{}_dps becomes that gyro axis's "
                                  "offset (scale: --gz-scale)", kCl[c], kGyro[a]))
          ->check(CLI::ExistingFile)->group("Recordings");
    }
  }
  sub->add_option("--gz-scale", o->gz_scale,
                  "Gyro raw units per deg/s (paper: 1.1 mV per deg/s), also for gx and gy when given; 1 when "
                  "already in deg/s")
      ->capture_default_str();
  sub->add_option("--map", o->map, "Read a column from another header name: NAME=COLUMN, repeatable")->type_name("NAME=COLUMN");
  sub->add_option("--max-sd-fraction", o->max_sd_fraction, "Warn when a recording's SD exceeds this fraction of 1 g")
      ->capture_default_str();
  sub->add_option("-o,--output", o->output, "Calibration file to write (atomically)")->required();
  cmd.add_config();
  sub->footer("Format: CSV `cluster,axis,offset,scale`; calibrated = (raw - offset) / scale. Axes not calibrated "
              "keep offset 0, scale 1.");
  cmd.run(run_calibrate);
}

static const Registrar reg{50, setup_calibrate};

}  // namespace gyrogonio::cli
