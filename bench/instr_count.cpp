// SPDX-License-Identifier: MIT
// One method over a fixed synthetic trial, built against two trees of the library to compare them:
// instructions (run under `valgrind --tool=callgrind` or `perf stat -e instructions`;
// bench/compare_trees.sh) and wall time (bench/time_trees.sh, which interleaves the two builds).
//   instr_count METHOD SAMPLES          estimate once (for the instruction counters)
//   instr_count METHOD SAMPLES REPS     estimate REPS times, print each one's ns per knee sample
// METHOD: A..F, acc, robust (through AnyKneeEstimator, the CLI's runtime choice), static:A..F,
// static:acc, static:robust (the same estimator through its own type, inside one std::visit), batchF.
// Kept to the API that d892163 (before issue 11's redesign) has too, so it builds against both trees.
#include <gyrogonio/batch.hpp>
#include <gyrogonio/methods.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <variant>
#include <vector>

/// The estimator over the whole trial, and nothing else: bench/compare_trees.sh counts the
/// instructions inside this function only (callgrind --toggle-collect), so the trial's synthesis
/// (sin, cos, fmod per sample) is not counted.
[[gnu::noinline]] double estimate_all(const std::string& m, const std::vector<double>& t,
                                      const std::vector<gyrogonio::ClusterSample<double>>& th,
                                      const std::vector<gyrogonio::ClusterSample<double>>& sh) {
  using namespace gyrogonio;
  double acc = 0.0;
  if (m == "batchF") {
    // Four trials in every tree (two groups of 2 SSE2 lanes, or one of 4 AVX2 lanes where the tree
    // dispatches): bench/compare_trees.sh divides by 4 for the instructions per trial-sample.
    std::vector<BatchTrial<double>> trials(4, BatchTrial<double>{t, th, sh});
    std::vector<std::vector<double>> knee(4, std::vector<double>(t.size()));
    std::vector<BatchOutput<double>> outs;
    for (auto& k : knee) outs.push_back({k, {}, {}, {}, {}});
    estimate_batch<double>(Method::F, KneeParams{}, 100.0, trials, outs);
    for (auto& k : knee) acc += k.back();
  } else if (m.starts_with("static:")) {
    AnyKneeEstimator<double> any(parse_method(m.substr(7)), KneeParams{}, 100.0);
    std::visit(
        [&](auto& e) {
          for (std::size_t k = 0; k < t.size(); ++k) acc += e.update(t[k], th[k], sh[k]).knee_deg;
        },
        any.variant());
  } else {
    AnyKneeEstimator<double> e(parse_method(m), KneeParams{}, 100.0);
    for (std::size_t k = 0; k < t.size(); ++k) acc += e.update(t[k], th[k], sh[k]).knee_deg;
  }
  return acc;
}

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) return 2;
  const std::string m = argv[1];
  const long n = std::atol(argv[2]);
  const long reps = argc == 4 ? std::atol(argv[3]) : 0;
  using namespace gyrogonio;
  std::vector<double> t(static_cast<std::size_t>(n));
  std::vector<ClusterSample<double>> th(t.size()), sh(t.size());
  for (long k = 0; k < n; ++k) {
    const double s = static_cast<double>(k) / 100.0;
    const double a = 0.5 * std::sin(1.1 * s) * (std::fmod(s, 10.0) > 4.0 ? 1.0 : 0.0);
    const double b = a + 0.6 * std::sin(2.3 * s) * (std::fmod(s, 10.0) > 4.0 ? 1.0 : 0.0);
    t[static_cast<std::size_t>(k)] = s;
    th[static_cast<std::size_t>(k)] = {std::cos(a), -std::sin(a), 0.4 + 30.0 * std::cos(1.1 * s)};
    sh[static_cast<std::size_t>(k)] = {std::cos(b), -std::sin(b), -0.2 + 80.0 * std::cos(2.3 * s)};
  }
  if (reps > 0) {
    // Wall time of each pass, per knee sample (batchF: per trial-sample of its 4 trials).
    const double per = static_cast<double>(n) * (m == "batchF" ? 4.0 : 1.0);
    double acc = 0.0;
    std::printf("%s", m.c_str());
    for (long r = 0; r < reps; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      acc += estimate_all(m, t, th, sh);
      const std::chrono::duration<double, std::nano> dt = std::chrono::steady_clock::now() - t0;
      std::printf(" %.3f", dt.count() / per);
    }
    std::printf(" # %.9f\n", acc / static_cast<double>(reps));
    return 0;
  }
  const double acc = estimate_all(m, t, th, sh);
  std::printf("%s %.9f\n", m.c_str(), acc);
  return 0;
}
