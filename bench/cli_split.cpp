// SPDX-License-Identifier: MIT
// Helper of bench/cli_bench.sh, built with the tools (it links the CLI's own CSV reader, gyrogonio_io).
//   gyrogonio_cli_split gen ROWS PATH [--ref]   write a canonical trial CSV of ROWS rows (100 Hz walking)
//   gyrogonio_cli_split split PATH [METHOD]     time `estimate`'s first two stages on PATH, in one process:
//       parse      io::TrialStream over every row (what `estimate` reads with)
//       +estimate  the same, each row through AnyKneeEstimator<double> (default method F)
//     The estimating time is the difference of the two passes; prints one JSON line. cli_bench.sh
//     takes the writing time as `gyrogonio estimate`'s own total minus these two.
#include "io/trial.hpp"

#include <gyrogonio/methods.hpp>

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iterator>
#include <numbers>
#include <random>
#include <string>

using namespace gyrogonio;

namespace {

int gen(long rows, const std::string& path, bool with_ref) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) {
    std::perror(path.c_str());
    return 1;
  }
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  fmt::memory_buffer b;
  fmt::format_to(std::back_inserter(b), "t_s,thigh_ax_g,thigh_ay_g,thigh_gz_dps,shank_ax_g,shank_ay_g,shank_gz_dps{}\n",
                 with_ref ? ",ref_knee_deg" : "");
  const double w = 2 * std::numbers::pi;  // 1 Hz gait after 2 s of standing
  for (long k = 0; k < rows; ++k) {
    const double t = static_cast<double>(k) / 100.0;
    const bool moving = t > 2.0;
    const double th = moving ? 20 * std::sin(w * t) : 0.0, thd = moving ? 20 * w * std::cos(w * t) : 0.0;
    const double sh = moving ? th - 30 * (1 - std::cos(w * t)) : 0.0, shd = moving ? thd - 30 * w * std::sin(w * t) : 0.0;
    const double rt = th * std::numbers::pi / 180, rs = sh * std::numbers::pi / 180;
    fmt::format_to(std::back_inserter(b), "{:.2f},{:.5f},{:.5f},{:.3f},{:.5f},{:.5f},{:.3f}", t,
                   std::cos(rt) + 0.01 * n01(rng), -std::sin(rt) + 0.01 * n01(rng), thd + 1.2 + 0.2 * n01(rng),
                   std::cos(rs) + 0.01 * n01(rng), -std::sin(rs) + 0.01 * n01(rng), shd - 0.7 + 0.2 * n01(rng));
    if (with_ref) fmt::format_to(std::back_inserter(b), ",{:.3f}", sh - th + 0.3 * n01(rng));
    b.push_back('\n');
    if (b.size() > (1 << 20)) {
      std::fwrite(b.data(), 1, b.size(), f);
      b.clear();
    }
  }
  std::fwrite(b.data(), 1, b.size(), f);
  return std::fclose(f) == 0 ? 0 : 1;
}

double pass(const std::string& path, bool estimate, Method m, long& rows) {
  const auto t0 = std::chrono::steady_clock::now();
  io::TrialStream s(path, io::TrialOptions{});
  AnyKneeEstimator<double> est(m, KneeParams{}, 100.0);
  io::TrialRow r;
  double sink = 0;
  rows = 0;
  while (s.next(r)) {
    ++rows;
    if (estimate) {
      sink += est.update(r.t_s, r.thigh, r.shank).knee_deg;
    } else {
      sink += r.t_s + r.thigh.gz_dps;
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  if (sink == 1.2345) std::puts("");  // keep the work
  return std::chrono::duration<double>(t1 - t0).count();
}

int split(const std::string& path, Method m) {
  long rows = 0;
  const double p = pass(path, false, m, rows);
  const double pe = pass(path, true, m, rows);
  const double mb = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
  std::printf(
      "{\"rows\": %ld, \"mb\": %.1f, \"parse_s\": %.3f, \"estimate_s\": %.3f, \"parse_mb_s\": %.1f, "
      "\"parse_ns_per_row\": %.1f, \"estimate_ns_per_row\": %.1f}\n",
      rows, mb, p, pe - p, mb / p, p / static_cast<double>(rows) * 1e9, (pe - p) / static_cast<double>(rows) * 1e9);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "gen" && argc >= 4) return gen(std::atol(argv[2]), argv[3], argc > 4 && std::string(argv[4]) == "--ref");
  if (mode == "split" && argc >= 3) return split(argv[2], argc > 3 ? parse_method(argv[3]) : Method::F);
  std::fprintf(stderr, "usage: %s gen ROWS PATH [--ref] | split PATH [METHOD]\n", argv[0]);
  return 2;
}
