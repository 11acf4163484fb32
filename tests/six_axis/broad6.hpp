// SPDX-License-Identifier: MIT
#pragma once
// The ten BROAD trials of ../shared/real-data/broad-6axis/ (Laidig et al., "BROAD — A Benchmark for
// Robust Inertial Orientation Estimation", Data 6(7):72, 2021; CC BY 4.0), read as they are (.csv.gz,
// zlib) and scored as their README says: the angle between the estimated and the optical world-up in
// sensor axes, RMS over the rows with movement == 1, NaN rows skipped. Test-only code: the CLI's
// readers live in tools/io.
#include "gyrogonio/inclination.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace six_axis_test {

struct Broad6 {
  std::string name;
  std::vector<double> t;
  std::vector<std::array<double, 6>> imu;  // ax ay az (g), gx gy gz (dps)
  std::vector<std::array<double, 3>> ref_up;
  std::vector<int> movement;
  double rate_hz{0};
};

/// The trials, their VQF 6D online figure from the README (the bar), and whether the defaults were
/// chosen on them (the tuning subset; the other trials are held out).
struct TrialInfo {
  const char* file;
  double vqf_online_deg;
  double vqf_offline_deg;
  double fusion_deg;
  bool tuning;
};
inline constexpr std::array<TrialInfo, 10> kTrials{{
    {"01_undisturbed_slow_rotation_A", 0.60, 0.37, 0.68, true},
    {"04_undisturbed_slow_rotation_with_breaks_A", 0.79, 0.41, 0.76, false},
    {"06_undisturbed_fast_rotation_A", 0.80, 0.75, 1.17, false},
    {"08_undisturbed_fast_rotation_with_breaks_A", 1.76, 0.93, 1.70, true},
    {"10_undisturbed_slow_translation_A", 0.30, 0.25, 1.61, false},
    {"15_undisturbed_fast_translation_A", 0.47, 0.56, 15.16, true},
    {"21_undisturbed_fast_combined", 1.72, 0.95, 9.60, false},
    {"24_disturbed_tapping_A", 0.61, 0.51, 1.09, false},
    {"26_disturbed_phone_vibration_A", 0.56, 0.51, 1.58, false},
    {"32_disturbed_attached_magnet_1cm", 0.56, 0.37, 1.69, false},
}};

inline std::filesystem::path broad6_dir() {
  return std::filesystem::path(GYROGONIO_SOURCE_DIR) / ".." / "shared" / "real-data" / "broad-6axis";
}

inline std::string gunzip(const std::filesystem::path& p) {
  gzFile f = gzopen(p.string().c_str(), "rb");
  if (!f) throw std::runtime_error("cannot open " + p.string());
  std::string out;
  char buf[1 << 16];
  int n;
  while ((n = gzread(f, buf, sizeof buf)) > 0) out.append(buf, static_cast<std::size_t>(n));
  const bool bad = n < 0;
  gzclose(f);
  if (bad) throw std::runtime_error("corrupt gzip stream in " + p.string());
  return out;
}

inline Broad6 load_broad6(const std::filesystem::path& p) {
  const std::string text = gunzip(p);
  Broad6 b;
  b.name = p.filename().string();
  std::size_t pos = text.find('\n');
  if (text.compare(0, pos, "t_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps,ref_qw,ref_qx,ref_qy,ref_qz,ref_up_x,ref_up_y,"
                           "ref_up_z,movement") != 0)
    throw std::runtime_error(p.string() + ":1: unexpected header");
  ++pos;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    double v[15];
    const char* c = text.c_str() + pos;
    for (int i = 0; i < 15; ++i) {
      char* e = nullptr;
      v[i] = std::strtod(c, &e);
      if (e == c) throw std::runtime_error(p.string() + ": bad number");
      c = e + 1;
    }
    b.t.push_back(v[0]);
    b.imu.push_back({v[1], v[2], v[3], v[4], v[5], v[6]});
    b.ref_up.push_back({v[11], v[12], v[13]});
    b.movement.push_back(static_cast<int>(v[14]));
    pos = end + 1;
  }
  b.rate_hz = (static_cast<double>(b.t.size()) - 1) / (b.t.back() - b.t.front());
  return b;
}

/// Angle in degrees between an up estimate and the reference.
inline double up_error_deg(const std::array<double, 3>& u, const std::array<double, 3>& r) {
  const double n = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  const double c = (u[0] * r[0] + u[1] * r[1] + u[2] * r[2]) / n;
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
}

struct Score {
  double moving_deg{0};
  double all_deg{0};
};

inline Score score(const Broad6& b, const std::vector<std::array<double, 3>>& up) {
  double sm = 0, sa = 0;
  long nm = 0, na = 0;
  for (std::size_t i = 0; i < b.t.size(); ++i) {
    const auto& r = b.ref_up[i];
    if (!(std::isfinite(r[0]) && std::isfinite(r[1]) && std::isfinite(r[2]))) continue;
    const double e = up_error_deg(up[i], r);
    sa += e * e;
    ++na;
    if (b.movement[i] == 1) {
      sm += e * e;
      ++nm;
    }
  }
  return {std::sqrt(sm / static_cast<double>(nm)), std::sqrt(sa / static_cast<double>(na))};
}

template <class Scalar>
std::vector<std::array<double, 3>> run_online(const Broad6& b, const gyrogonio::InclinationParams& p,
                                              std::vector<std::uint32_t>* flags = nullptr) {
  gyrogonio::InclinationEstimator<Scalar> e(p, b.rate_hz);
  std::vector<std::array<double, 3>> up(b.t.size());
  for (std::size_t i = 0; i < b.t.size(); ++i) {
    const auto& s = b.imu[i];
    const auto o = e.update(b.t[i], gyrogonio::ImuSample<Scalar>{Scalar(s[0]), Scalar(s[1]), Scalar(s[2]),
                                                                   Scalar(s[3]), Scalar(s[4]), Scalar(s[5])});
    up[i] = {double(o.up[0]), double(o.up[1]), double(o.up[2])};
    if (flags) flags->push_back(o.flags);
  }
  return up;
}

template <class Scalar>
std::vector<std::array<double, 3>> run_offline(const Broad6& b, const gyrogonio::InclinationParams& p) {
  std::vector<gyrogonio::ImuSample<Scalar>> in(b.t.size());
  for (std::size_t i = 0; i < b.t.size(); ++i) {
    const auto& s = b.imu[i];
    in[i] = {Scalar(s[0]), Scalar(s[1]), Scalar(s[2]), Scalar(s[3]), Scalar(s[4]), Scalar(s[5])};
  }
  std::vector<gyrogonio::InclinationOutput<Scalar>> out(b.t.size());
  gyrogonio::smooth_inclination<Scalar>(p, b.rate_hz, b.t, in, out);
  std::vector<std::array<double, 3>> up(b.t.size());
  for (std::size_t i = 0; i < b.t.size(); ++i) up[i] = {double(out[i].up[0]), double(out[i].up[1]), double(out[i].up[2])};
  return up;
}

}  // namespace six_axis_test
