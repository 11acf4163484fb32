// SPDX-License-Identifier: MIT
#include "io/calibration.hpp"

#include "io/csv.hpp"

#include <fmt/format.h>

#include <cmath>

namespace gyrogonio::io {

namespace {
constexpr const char* kClusterNames[] = {"thigh", "shank"};
constexpr const char* kAxisNames[] = {"ax", "ay", "gz", "az", "gx", "gy"};
}  // namespace

Calibration read_calibration(const std::string& path) {
  CsvReader csv(path);
  const char* names[] = {"cluster", "axis", "offset", "scale"};
  std::size_t col[4];
  for (int k = 0; k < 4; ++k) {
    const int i = csv.find_column(names[k]);
    if (i < 0) {
      throw InputError(path, 1, 1, std::string("calibration file: missing column '") + names[k] +
                                       "' (expected the header cluster,axis,offset,scale)");
    }
    col[k] = static_cast<std::size_t>(i);
  }
  Calibration cal;
  bool seen[2][kAxisCount] = {};
  std::vector<std::string_view> f;
  while (csv.next(f)) {
    const auto cl = f[col[0]];
    const auto ax = f[col[1]];
    int ci = -1, ai = -1;
    for (int i = 0; i < 2; ++i) {
      if (cl == kClusterNames[i]) ci = i;
    }
    for (int i = 0; i < kAxisCount; ++i) {
      if (ax == kAxisNames[i]) ai = i;
    }
    if (ci < 0) csv.fail(csv.column(col[0]), "expected cluster 'thigh' or 'shank', found '" + std::string(cl) + "'");
    if (ai < 0) csv.fail(csv.column(col[1]), "expected axis 'ax', 'ay', 'gz' (or for 6-axis 'az', 'gx', 'gy'), found '" + std::string(ax) + "'");
    bool& s = seen[ci][ai];
    if (s) csv.fail(1, fmt::format("{} {} appears twice", kClusterNames[ci], kAxisNames[ai]));
    s = true;
    double off = 0, sc = 0;
    if (!parse_double(f[col[2]], off) || !std::isfinite(off)) {
      csv.fail(csv.column(col[2]), "expected a finite offset, found '" + std::string(f[col[2]]) + "'");
    }
    if (!parse_double(f[col[3]], sc) || !std::isfinite(sc) || sc == 0.0) {
      csv.fail(csv.column(col[3]), "expected a finite non-zero scale, found '" + std::string(f[col[3]]) + "'");
    }
    cal.axes[static_cast<std::size_t>(ci)][static_cast<std::size_t>(ai)] = AxisCalibration{off, sc};
  }
  return cal;
}

std::string format_calibration(const Calibration& c) {
  std::string s = "cluster,axis,offset,scale\n";
  for (std::size_t ci = 0; ci < 2; ++ci) {
    for (std::size_t ai = 0; ai < static_cast<std::size_t>(kAxisCount); ++ai) {
      const auto& a = c.axes[ci][ai];
      // The 6-axis extras only when set: a planar calibration's file stays as it was.
      if (ai >= 3 && a.offset == 0.0 && a.scale == 1.0) continue;
      s += fmt::format("{},{},{},{}\n", kClusterNames[ci], kAxisNames[ai], a.offset, a.scale);
    }
  }
  return s;
}

}  // namespace gyrogonio::io
