// SPDX-License-Identifier: MIT
#pragma once
// Support of the round-two reliability tests (issue 12): a scratch directory, the built binary run
// through /bin/sh (redirections, ulimit, traps), analytic trials with a known knee angle, and
// hand-made LCM event logs (the documented format, written byte by byte here, not by liblcm).
#include "../cli/cli_support.hpp"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace round2 {

namespace fs = std::filesystem;

// The scratch directory and whole-file helpers of the CLI tests.
using clitest::read_file;
using clitest::TempDir;
using clitest::write_file;

inline std::string q(const std::string& s) {
  std::string r = "'";
  for (char c : s) {
    if (c == '\'') r += "'\\''";
    else r += c;
  }
  return r + "'";
}

struct Run {
  int rc;        ///< exit code, or 128 + signal
  int signal;    ///< the signal that ended gyrogonio itself (0: none), from the shell's status
  std::string out, err;
};

inline const std::string& exe() {
  static const std::string e = GYROGONIO_EXE;
  return e;
}

/// Runs `sh -c "<prefix> gyrogonio <args> <redirect>"`; stdout and stderr captured unless the
/// redirect sends stdout elsewhere. `redirect` defaults to stdin from /dev/null.
inline Run sh(const std::string& args, const std::string& dir, const std::string& redirect = "</dev/null",
              const std::string& prefix = "") {
  const std::string o = dir + "/.stdout", e = dir + "/.stderr";
  std::string cmd = prefix + " " + q(exe()) + " " + args + " " + redirect;
  if ((args + redirect).find(">") == std::string::npos) cmd += " >" + q(o);  // else the caller redirects stdout
  cmd += " 2>" + q(e);
  const int status = std::system(("cd " + q(dir) + " && " + cmd).c_str());
  Run r{WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), 0, read_file(o), read_file(e)};
  if (r.rc > 128) r.signal = r.rc - 128;
  std::error_code ec;
  fs::remove(o, ec);
  fs::remove(e, ec);
  return r;
}

/// A canonical trial at `rate_hz`: thigh at `thigh_deg`, shank at `thigh_deg + knee_deg`, still,
/// gyro nulls 0.4 and -0.3 deg/s; `ref_knee_deg` = the knee. Readings of conventions.md.
inline std::string trial_csv(std::size_t rows, double knee_deg = 30.0, double thigh_deg = 10.0, double rate_hz = 100.0,
                             double t_scale = 1.0) {
  const double d = M_PI / 180.0;
  const double th = thigh_deg * d, sh = (thigh_deg + knee_deg) * d;
  std::string s = "t_s,thigh_ax_g,thigh_ay_g,thigh_gz_dps,shank_ax_g,shank_ay_g,shank_gz_dps,ref_knee_deg\n";
  char buf[256];
  for (std::size_t i = 0; i < rows; ++i) {
    // A tiny deterministic wobble so that the accelerometer tilt is not exactly constant.
    const double w = 1e-4 * std::sin(0.37 * static_cast<double>(i));
    std::snprintf(buf, sizeof buf, "%.10g,%.9f,%.9f,0.4,%.9f,%.9f,-0.3,%.6f\n",
                  static_cast<double>(i) / rate_hz * t_scale, std::cos(th) + w, -std::sin(th), std::cos(sh),
                  -std::sin(sh) + w, knee_deg);
    s += buf;
  }
  return s;
}

/// Lines of a text, without the trailing empty one.
inline std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string l;
  while (std::getline(in, l)) out.push_back(l);
  return out;
}

inline std::vector<std::string> split(const std::string& line, char sep = ',') {
  std::vector<std::string> f;
  std::string cur;
  for (char c : line) {
    if (c == sep) {
      f.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  f.push_back(cur);
  return f;
}

/// Files in `dir` whose name contains ".tmp-" (the atomic writer's temporaries).
inline std::size_t temporaries(const std::string& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string().find(".tmp-") != std::string::npos;
  return n;
}

inline mode_t mode_of(const std::string& p) {
  struct stat st {};
  ::stat(p.c_str(), &st);
  return st.st_mode & 07777;
}

// ---- LCM event logs, byte by byte (LCM's "Log file format": big-endian 28-byte headers) ----

inline void put_be(std::string& s, std::uint64_t v, int bytes) {
  for (int k = bytes - 1; k >= 0; --k) s += static_cast<char>((v >> (8 * k)) & 0xFF);
}

/// One event: sync word, event number, timestamp, channel length, data length, channel, data.
inline std::string log_event(std::int64_t n, std::int64_t ts, const std::string& channel, const std::string& data,
                             std::int64_t chlen = -2, std::int64_t datalen = -2) {
  std::string s;
  put_be(s, 0xEDA1DA01u, 4);
  put_be(s, static_cast<std::uint64_t>(n), 8);
  put_be(s, static_cast<std::uint64_t>(ts), 8);
  put_be(s, static_cast<std::uint32_t>(chlen == -2 ? static_cast<std::int64_t>(channel.size()) : chlen), 4);
  put_be(s, static_cast<std::uint32_t>(datalen == -2 ? static_cast<std::int64_t>(data.size()) : datalen), 4);
  return s + channel + data;
}

}  // namespace round2
