// SPDX-License-Identifier: MIT
#pragma once
// Helpers of the command-line tests: a scratch directory, running the built binary, an analytic
// trial generator, and a deliberately simple CSV reader (independent of tools/io).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace clitest {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  TempDir() {
    std::string templ = (fs::temp_directory_path() / "gyrogonio-cli-XXXXXX").string();
    if (::mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path = templ;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string operator/(const std::string& name) const { return (path / name).string(); }
};

inline std::string read_file(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

inline void write_file(const std::string& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

struct Run {
  int rc;
  std::string out, err;
};

inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q += "'\\''";
    else q += c;
  }
  return q + "'";
}

/// Runs the gyrogonio binary with `args` (each quoted), capturing stdout and stderr.
inline Run run(const std::vector<std::string>& args, const std::string& scratch) {
  std::string cmd = shell_quote(GYROGONIO_EXE);
  for (const auto& a : args) {
    cmd += ' ';
    cmd += shell_quote(a);
  }
  const std::string o = scratch + "/.stdout", e = scratch + "/.stderr";
  cmd += " >";
  cmd += shell_quote(o);
  cmd += " 2>";
  cmd += shell_quote(e);
  cmd += " </dev/null";
  const int status = std::system(cmd.c_str());
  Run r{WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), read_file(o), read_file(e)};
  fs::remove(o);
  fs::remove(e);
  return r;
}

/// A simple CSV table: header names → columns of doubles (std::stod, no validation beyond it).
struct Csv {
  std::vector<std::string> names;
  std::map<std::string, std::vector<double>> col;
  const std::vector<double>& operator[](const std::string& n) const { return col.at(n); }
  std::size_t rows() const { return names.empty() ? 0 : col.at(names[0]).size(); }
};

inline std::vector<std::string> split(const std::string& line, char sep = ',') {
  std::vector<std::string> f;
  std::string cur;
  for (char c : line) {
    if (c == sep) {
      f.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  f.push_back(cur);
  return f;
}

inline double to_double(const std::string& s) {
  if (s == "nan" || s.empty()) return std::nan("");
  return std::stod(s);
}

inline Csv parse_csv(const std::string& text) {
  Csv c;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  c.names = split(line);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto f = split(line);
    for (std::size_t i = 0; i < c.names.size() && i < f.size(); ++i) c.col[c.names[i]].push_back(to_double(f[i]));
  }
  return c;
}

/// An analytic sit-to-stand: thigh tilt from −80° to −5° and shank from 10° to 0° along a
/// raised cosine between t_move and t_move + 2 s, still before and after. Accelerometers read
/// gravity only (ax = cos θ, ay = −sin θ), gyros the exact rate plus a constant offset, the
/// reference is the true knee angle plus deterministic "noise" (7.3 Hz and 23 Hz sines).
struct Analytic {
  double fs_hz{100.0};
  double duration_s{10.0};
  double t_move_s{3.0};
  double move_s{2.0};
  double thigh_offset_dps{0.8};
  double shank_offset_dps{-0.5};
  double ref_noise_deg{0.3};
  double jitter_s{0.0};  // irregular sampling: t_k = k/fs + jitter·sin(k)
  double phase{0.0};     // shifts the reference noise between trials

  struct Sample {
    double t, thigh, shank, thigh_rate, shank_rate, knee, knee_rate, ref;
  };

  static void move(double t, double t0, double T, double a, double b, double& x, double& v) {
    const double u = std::clamp((t - t0) / T, 0.0, 1.0);
    x = a + (b - a) * 0.5 * (1.0 - std::cos(std::numbers::pi * u));
    v = (u > 0.0 && u < 1.0) ? (b - a) * 0.5 * std::numbers::pi / T * std::sin(std::numbers::pi * u) : 0.0;
  }

  std::vector<Sample> samples() const {
    std::vector<Sample> s;
    const int n = static_cast<int>(std::lround(duration_s * fs_hz));
    for (int k = 0; k < n; ++k) {
      Sample x{};
      x.t = k / fs_hz + jitter_s * std::sin(static_cast<double>(k));
      move(x.t, t_move_s, move_s, -80.0, -5.0, x.thigh, x.thigh_rate);
      move(x.t, t_move_s, move_s, 10.0, 0.0, x.shank, x.shank_rate);
      x.knee = x.shank - x.thigh;
      x.knee_rate = x.shank_rate - x.thigh_rate;
      x.ref = x.knee + ref_noise_deg * std::sin(2 * std::numbers::pi * 7.3 * x.t + phase) +
              0.5 * ref_noise_deg * std::sin(2 * std::numbers::pi * 23.0 * x.t);
      s.push_back(x);
    }
    return s;
  }

  /// The canonical CSV, with truth columns; `%.17g` so the test and the tool see the same numbers.
  std::string csv() const {
    std::string o = "t_s,thigh_ax_g,thigh_ay_g,thigh_gz_dps,shank_ax_g,shank_ay_g,shank_gz_dps,ref_knee_deg,"
                    "true_knee_deg,true_knee_vel_dps,true_thigh_tilt_deg,true_shank_tilt_deg\n";
    char buf[512];
    for (const auto& x : samples()) {
      const double rt = x.thigh * std::numbers::pi / 180, rs = x.shank * std::numbers::pi / 180;
      std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", x.t,
                    std::cos(rt), -std::sin(rt), x.thigh_rate + thigh_offset_dps, std::cos(rs), -std::sin(rs),
                    x.shank_rate + shank_offset_dps, x.ref, x.knee, x.knee_rate, x.thigh, x.shank);
      o += buf;
    }
    return o;
  }
};

inline double rms_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    if (std::isnan(a[i]) || std::isnan(b[i])) continue;
    s += (a[i] - b[i]) * (a[i] - b[i]);
    ++n;
  }
  return std::sqrt(s / static_cast<double>(n));
}

}  // namespace clitest
