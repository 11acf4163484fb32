// SPDX-License-Identifier: MIT
// gyrogonio calibrate: the ±1 g bench calibration of section 3.1 — from static recordings with each
// accelerometer axis pointing up (+1 g) and down (−1 g), the offset and scale of every axis, written
// as the calibration file that --calibration accepts.
#include "cli/common.hpp"
#include "io/calibration.hpp"
#include "io/csv.hpp"
#include "io/output.hpp"

#include <fmt/format.h>

#include <map>
#include <memory>

namespace gyrogonio::cli {

struct CalibrateOptions {
  // [cluster][axis][0 = +1 g, 1 = −1 g]
  std::string files[2][2][2];
  std::string gz_still[2];
  double gz_scale{1.0};
  std::vector<std::string> map;
  std::string output;
  double max_sd_fraction{0.02};
  std::string config;
};

namespace {

constexpr const char* kCl[2] = {"thigh", "shank"};
constexpr const char* kAx[3] = {"ax", "ay", "gz"};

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
  auto col = [&](int c, int a) {
    std::string name = std::string(kCl[c]) + "_" + kAx[a] + (a < 2 ? "_g" : "_dps");
    for (const auto& [k, v] : cmap) {
      if (k == name) return v;
    }
    return name;
  };
  if (!(o.gz_scale != 0.0 && std::isfinite(o.gz_scale))) throw Error{kUsage, "--gz-scale must be finite and non-zero"};
  apply_guard([&](io::FileGuard& g) {
    for (int c = 0; c < 2; ++c) {
      for (int a = 0; a < 2; ++a) {
        for (int s = 0; s < 2; ++s) {
          g.input(o.files[c][a][s], fmt::format("--{}-{}-{}", kCl[c], kAx[a], s == 0 ? "plus" : "minus"));
        }
      }
      g.input(o.gz_still[c], fmt::format("--{}-gz-still", kCl[c]));
    }
    g.input(o.config, "--config");
    g.output(o.output, "-o");
  });
  io::Calibration cal;
  int calibrated = 0;
  for (int c = 0; c < 2; ++c) {
    for (int a = 0; a < 2; ++a) {
      const std::string& plus = o.files[c][a][0];
      const std::string& minus = o.files[c][a][1];
      if (plus.empty() != minus.empty()) {
        throw Error{kUsage, fmt::format("--{0}-{1}-plus and --{0}-{1}-minus must be given together", kCl[c], kAx[a])};
      }
      if (plus.empty()) continue;
      const ColumnStats p = column_stats(plus, col(c, a));
      const ColumnStats m = column_stats(minus, col(c, a));
      AxisCalibration ac;
      try {
        ac = AxisCalibration::from_plus_minus_1g(p.mean, m.mean);
      } catch (const std::invalid_argument& e) {
        throw io::InputError(plus, 1, 1, fmt::format("{} {}: {}", kCl[c], kAx[a], e.what()));
      }
      for (const auto* s : {&p, &m}) {
        if (s->sd > o.max_sd_fraction * std::abs(ac.scale)) {
          warn(fmt::format("{} {}: the {} g recording is not static (SD {:.4g} is {:.1f}% of 1 g)", kCl[c], kAx[a],
                           s == &p ? "+1" : "-1", s->sd, 100 * s->sd / std::abs(ac.scale)));
        }
      }
      if (ac.scale < 0) warn(fmt::format("{} {}: the axis reads less at +1 g than at -1 g (negative scale): "
                                         "swapped files or an inverted axis?", kCl[c], kAx[a]));
      cal.at(static_cast<io::Cluster>(c), static_cast<io::Axis>(a)) = ac;
      fmt::print(stderr, "{} {}: offset {:.6g}, scale {:.6g} per g (from {} and {} samples)\n", kCl[c], kAx[a],
                 ac.offset, ac.scale, p.n, m.n);
      ++calibrated;
    }
    AxisCalibration gz{0.0, o.gz_scale};
    if (!o.gz_still[c].empty()) {
      gz.offset = column_stats(o.gz_still[c], col(c, 2)).mean;
      ++calibrated;
    }
    cal.at(static_cast<io::Cluster>(c), io::Axis::kGz) = gz;
  }
  if (calibrated == 0) {
    throw Error{kUsage, "calibrate: give at least one pair of recordings, e.g. --thigh-ax-plus F1 --thigh-ax-minus F2"};
  }
  io::write_file_atomically(o.output, io::format_calibration(cal));
}

void setup_calibrate(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  auto* sub = app.add_subcommand(
      "calibrate", "Offset and scale of each accelerometer axis from static +1 g / -1 g recordings (calibration file)");
  for (int c = 0; c < 2; ++c) {
    for (int a = 0; a < 2; ++a) {
      for (int s = 0; s < 2; ++s) {
        sub->add_option(fmt::format("--{}-{}-{}", kCl[c], kAx[a], s == 0 ? "plus" : "minus"), o->files[c][a][s],
                        fmt::format("Static recording (CSV) with the {} {} axis pointing {} ({} g): column {}_{}_g",
                                    kCl[c], kAx[a], s == 0 ? "up" : "down", s == 0 ? "+1" : "-1", kCl[c], kAx[a]))
            ->check(CLI::ExistingFile)->group("Recordings");
      }
    }
    sub->add_option(fmt::format("--{}-gz-still", kCl[c]), o->gz_still[c],
                    fmt::format("Optional still recording: its mean {}_gz_dps becomes the gyro offset", kCl[c]))
        ->check(CLI::ExistingFile)->group("Recordings");
  }
  sub->add_option("--gz-scale", o->gz_scale, "Gyro raw units per deg/s (paper: 1.1 mV per deg/s); 1 when already in deg/s")
      ->capture_default_str();
  sub->add_option("--map", o->map, "Read a column from another header name: NAME=COLUMN, repeatable")->type_name("NAME=COLUMN");
  sub->add_option("--max-sd-fraction", o->max_sd_fraction, "Warn when a recording's SD exceeds this fraction of 1 g")
      ->capture_default_str();
  sub->add_option("-o,--output", o->output, "Calibration file to write (atomically)")->required();
  add_config_option(sub, o->config);
  sub->footer("Format: CSV `cluster,axis,offset,scale`; calibrated = (raw - offset) / scale. Axes not calibrated "
              "keep offset 0, scale 1.");
  sub->callback([sub, o] {
    apply_config(sub, o->config);
    run_guarded([&] { run_calibrate(*o); });
  });
}

static const Registrar reg{50, setup_calibrate};

}  // namespace gyrogonio::cli
