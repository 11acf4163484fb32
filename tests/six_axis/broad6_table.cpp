// SPDX-License-Identifier: MIT
// Not a test: the table of docs/six-axis.md. Runs the inclination estimator on the ten BROAD
// trials and prints its RMS beside VQF's and Fusion's published figures.
//   six_axis_table [--offline] [KEY=VALUE ...]   (InclinationParams members, for the tuning record)
#include "broad6.hpp"

#include <cstdio>
#include <cstring>
#include <string>

using namespace six_axis_test;

int main(int argc, char** argv) {
  gyrogonio::InclinationParams p;
  bool offline = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--offline") {
      offline = true;
      continue;
    }
    const auto eq = a.find('=');
    if (eq == std::string::npos) {
      std::fprintf(stderr, "usage: six_axis_table [--offline] [KEY=VALUE ...]\n");
      return 2;
    }
    const std::string k = a.substr(0, eq);
    const double v = std::stod(a.substr(eq + 1));
    if (k == "tau_acc_s") p.tau_acc_s = v;
    else if (k == "rest_filter_tau_s") p.rest_filter_tau_s = v;
    else if (k == "rest_gyro_dps") p.rest_gyro_dps = v;
    else if (k == "rest_accel_g") p.rest_accel_g = v;
    else if (k == "rest_min_s") p.rest_min_s = v;
    else if (k == "rest_bias_tau_s") p.rest_bias_tau_s = v;
    else if (k == "bias_motion_tau_s") p.bias_motion_tau_s = v;
    else if (k == "bias_max_dps") p.bias_max_dps = v;
    else if (k == "output_lead_s") p.output_lead_s = v;
    else {
      std::fprintf(stderr, "six_axis_table: unknown parameter %s\n", k.c_str());
      return 2;
    }
  }
  double sum = 0, sum_t = 0, sum_h = 0;
  int n_t = 0, n_h = 0;
  std::printf(offline ? "| trial | set | offline, moving | offline, all rows |" : "| trial | set | online, moving | online, all rows |");
  std::printf(" VQF online | VQF offline | Fusion |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|\n");
  for (const auto& t : kTrials) {
    const auto b = load_broad6(broad6_dir() / (std::string(t.file) + ".csv.gz"));
    const auto s = score(b, offline ? run_offline<double>(b, p) : run_online<double>(b, p));
    std::printf("| %.2s | %s | %.2f | %.2f | %.2f | %.2f | %.2f |\n", t.file, t.tuning ? "tuning" : "held out",
                s.moving_deg, s.all_deg, t.vqf_online_deg, t.vqf_offline_deg, t.fusion_deg);
    std::fflush(stdout);
    sum += s.moving_deg;
    (t.tuning ? sum_t : sum_h) += s.moving_deg;
    ++(t.tuning ? n_t : n_h);
  }
  std::printf("| mean | | %.3f | | 0.82 | 0.56 | 3.50 |\n", sum / 10);
  std::printf("tuning mean %.3f (%d trials), held-out mean %.3f (%d trials)\n", sum_t / n_t, n_t, sum_h / n_h, n_h);
  return 0;
}
