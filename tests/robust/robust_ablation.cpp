// SPDX-License-Identifier: MIT
// Ablation of the robust method for docs/robust.md: the knee-angle RMS error (against the
// simulator's truth) of the default RobustParams and of one change at a time, per scenario group of
// a `gyrogonio simulate --set` directory (or any directory with a manifest.txt of simulate lines).
//
//   robust_ablation SET_DIR [MANIFEST]      (MANIFEST defaults to SET_DIR/manifest.txt)
//
// Each trial is run with the gyro range its manifest line states and a 2 g accelerometer.
#include "gyrogonio/gyrogonio.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

using namespace gyrogonio;

namespace {

struct Trial {
  std::vector<double> t, knee;
  std::vector<ClusterSample<double>> thigh, shank;
};

Trial load(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  {
    std::istringstream s(line);
    std::string x;
    while (std::getline(s, x, ',')) head.push_back(x);
  }
  auto col = [&](const char* n) {
    const auto it = std::find(head.begin(), head.end(), n);
    return static_cast<std::size_t>(it - head.begin());
  };
  const std::size_t it = col("t_s"), tax = col("thigh_ax_g"), tay = col("thigh_ay_g"), tgz = col("thigh_gz_dps"),
                    sax = col("shank_ax_g"), say = col("shank_ay_g"), sgz = col("shank_gz_dps"),
                    k = col("true_knee_deg");
  Trial tr;
  while (std::getline(in, line)) {
    std::vector<double> x;
    std::istringstream s(line);
    std::string y;
    while (std::getline(s, y, ',')) x.push_back(std::stod(y));
    if (x.size() < head.size()) continue;
    tr.t.push_back(x[it]);
    tr.thigh.push_back({x[tax], x[tay], x[tgz]});
    tr.shank.push_back({x[sax], x[say], x[sgz]});
    tr.knee.push_back(x[k]);
  }
  return tr;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: robust_ablation SET_DIR [MANIFEST]\n");
    return 2;
  }
  const std::string dir = argv[1];
  const std::string manifest = argc == 3 ? argv[2] : dir + "/manifest.txt";
  std::vector<std::pair<std::string, double>> trials;  // file, gyro range
  {
    std::ifstream m(manifest);
    std::string l;
    const std::regex rg("--gyro-range-dps (\\S+)"), ro(" -o (\\S+)");
    std::smatch a, b;
    while (std::getline(m, l)) {
      if (std::regex_search(l, a, rg) && std::regex_search(l, b, ro)) trials.emplace_back(b[1], std::stod(a[1]));
    }
  }
  std::vector<std::pair<std::string, RobustParams>> variants;
  const RobustParams base;
  auto add = [&](const char* name, auto change) {
    RobustParams p = base;
    change(p);
    variants.emplace_back(name, p);
  };
  add("default", [](RobustParams&) {});
  add("chain=none", [](RobustParams& p) { p.chain = ChainModel::kNone; });
  add("chain=ankle", [](RobustParams& p) { p.chain = ChainModel::kAnkleFixed; });
  add("no clip bridge", [](RobustParams& p) { p.bridge_clipped_gyro = false; });
  add("bias tracking 60 s", [](RobustParams& p) { p.bias_motion_tau_s = 60.0; });
  add("tau_motion 0.5 s", [](RobustParams& p) { p.tau_motion_s = 0.5; });
  add("tau_motion 2 s", [](RobustParams& p) { p.tau_motion_s = 2.0; });
  add("tau_rest 0.3 s", [](RobustParams& p) { p.tau_rest_s = 0.3; });
  add("no fast recovery", [](RobustParams& p) {
    p.tau_recover_s = p.tau_motion_s;
    p.reconverge_s = 0.0;
  });
  add("rest detection off", [](RobustParams& p) {  // thresholds below any real noise
    p.rest_gyro_min_dps = p.rest_gyro_max_dps = 1e-9;
    p.rest_accel_min_g = p.rest_accel_max_g = 1e-9;
  });
  std::map<std::string, std::map<std::string, std::pair<double, int>>> res;
  std::vector<std::string> groups;
  for (const auto& [file, range] : trials) {
    const Trial tr = load(dir + "/" + file);
    if (tr.t.size() < 2) continue;
    const std::string g = std::regex_replace(file, std::regex("(_\\d+)?\\.csv$"), "");
    if (std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
    const double rate = static_cast<double>(tr.t.size() - 1) / (tr.t.back() - tr.t.front());
    for (const auto& [name, p] : variants) {
      KneeParams kp;
      kp.thigh.gyro_range_dps = kp.shank.gyro_range_dps = range;
      kp.thigh.accel_range_g = kp.shank.accel_range_g = 2.0;
      RobustKneeEstimator<double> e(kp, rate, p);
      double s = 0.0;
      for (std::size_t i = 0; i < tr.t.size(); ++i) {
        const double d = e.update(tr.t[i], tr.thigh[i], tr.shank[i]).knee_deg - tr.knee[i];
        s += d * d;
      }
      auto& r = res[g][name];
      r.first += std::sqrt(s / static_cast<double>(tr.t.size()));
      ++r.second;
    }
  }
  std::printf("| variant |");
  for (const auto& g : groups) std::printf(" %s |", g.c_str());
  std::printf(" mean |\n|---|");
  for (std::size_t i = 0; i <= groups.size(); ++i) std::printf("---|");
  std::printf("\n");
  for (const auto& [name, p] : variants) {
    std::printf("| %s |", name.c_str());
    double tot = 0.0;
    for (const auto& g : groups) {
      const auto r = res[g][name];
      std::printf(" %.2f |", r.first / r.second);
      tot += r.first / r.second;
    }
    std::printf(" %.3f |\n", tot / static_cast<double>(groups.size()));
  }
  return 0;
}
