// SPDX-License-Identifier: MIT
// libFuzzer: the CSV trial reader (tools/io/csv.cpp, trial.cpp), streaming and whole-file.
// The first byte picks the reading options (units, a column map, axis maps, a tilt offset); the
// rest is the file. Accepted rows must satisfy what trial.hpp promises: t_s finite and strictly
// increasing, the same number of rows streamed as loaded. Errors must be InputError, IoError or
// std::invalid_argument (the tool maps them onto exit codes 3, 4 and 2).
#include "io/errors.hpp"
#include "io/trial.hpp"
#include "memfile.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace {

gyrogonio::io::TrialOptions options(std::uint8_t b) {
  using namespace gyrogonio::io;
  TrialOptions o;
  if (b & 1) o.accel_unit = AccelUnit::kMps2;
  if (b & 2) o.gyro_unit = GyroUnit::kRads;
  if (b & 4) o.column_map = parse_column_map({"thigh_gz_dps=g1", "shank_gz_dps=g2"});
  if (b & 8) o.thigh_axes = gyrogonio::AxisMap::parse("x=-ay,y=ax,z=-gz");
  if (b & 16) o.shank_tilt_offset_deg = 7.5;
  if (b & 32) o.require_reference = true;
  if (b & 64) {
    o.accel_range_g = 2.0;
    o.gyro_range_dps = 100.0;
  }
  return o;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static gg_fuzz::MemFile file;
  const gyrogonio::io::TrialOptions opts = options(data[0]);
  const std::string& path = file.write(data + 1, size - 1);
  std::size_t streamed = 0;
  bool stream_ok = false;
  try {
    gyrogonio::io::TrialStream s(path, opts);
    gyrogonio::io::TrialRow row;
    double last = -INFINITY;
    while (s.next(row)) {
      if (!std::isfinite(row.t_s) || !(row.t_s > last)) std::abort();
      last = row.t_s;
      ++streamed;
    }
    stream_ok = true;
  } catch (const gyrogonio::io::InputError&) {
  } catch (const gyrogonio::io::IoError&) {
  } catch (const std::invalid_argument&) {
  }
  try {
    const gyrogonio::io::Trial t = gyrogonio::io::load_csv_trial(path, opts);
    if (!stream_ok || t.size() != streamed || t.thigh.size() != t.size() || t.shank.size() != t.size()) std::abort();
    for (std::size_t i = 0; i < t.size(); ++i)
      if (!std::isfinite(t.t_s[i]) || (i > 0 && !(t.t_s[i] > t.t_s[i - 1]))) std::abort();
    if (t.has_reference() && t.ref_knee_deg.size() != t.size()) std::abort();
    if (t.size() >= 2) (void)t.sample_rate_hz();
  } catch (const gyrogonio::io::InputError&) {
    if (stream_ok) std::abort();  // the two readers must agree
  } catch (const gyrogonio::io::IoError&) {
  } catch (const std::invalid_argument&) {
    if (stream_ok) std::abort();
  }
  return 0;
}
