// SPDX-License-Identifier: MIT
// Throughput of the trial reader: `bench_cli_read FILE [REPEATS]` loads FILE with load_trial (the
// path eval takes) and streams it with TrialStream (the path estimate takes), printing MB/s and
// rows/s of the faster of REPEATS runs. Compare with scripts in docs/cli.md (pandas.read_csv).
#include "io/trial.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_cli_read FILE [REPEATS]\n");
    return 2;
  }
  const std::string path = argv[1];
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;
  const double mb = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
  using clk = std::chrono::steady_clock;
  double best_load = 1e300, best_stream = 1e300;
  std::size_t rows = 0;
  double sink = 0;
  for (int r = 0; r < repeats; ++r) {
    auto t0 = clk::now();
    const auto trial = gyrogonio::io::load_trial(path, {});
    rows = trial.size();
    sink += trial.t_s.back();
    best_load = std::min(best_load, std::chrono::duration<double>(clk::now() - t0).count());
    t0 = clk::now();
    gyrogonio::io::TrialStream s(path, {});
    gyrogonio::io::TrialRow row;
    while (s.next(row)) sink += row.thigh.gz_dps;
    best_stream = std::min(best_stream, std::chrono::duration<double>(clk::now() - t0).count());
  }
  std::printf("%s: %.1f MB, %zu rows\n", path.c_str(), mb, rows);
  std::printf("load_trial : %.3f s  %.0f MB/s  %.2f Mrows/s\n", best_load, mb / best_load, static_cast<double>(rows) / best_load / 1e6);
  std::printf("TrialStream: %.3f s  %.0f MB/s  %.2f Mrows/s\n", best_stream, mb / best_stream, static_cast<double>(rows) / best_stream / 1e6);
  return sink == 42.0 ? 1 : 0;
}
