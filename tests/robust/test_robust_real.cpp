// SPDX-License-Identifier: MIT
// The robust method on real sensor noise: BROAD trial 02 (Laidig et al., Data 6(7):72, 2021), one
// hand-held IMU with an optical reference, converted to the project's single-segment columns in
// ../shared/real-data/broad-02/ (not part of the repository: tests/shared_data.hpp says when it may skip).
#include "shared_data.hpp"

#include "gyrogonio/gyrogonio.hpp"

#include <catch2/catch_test_macros.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace gyrogonio;

namespace {

struct Broad {
  std::vector<double> t, ax, ay, gz, ref, offplane;
  std::vector<int> movement;
};


Broad load(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);  // t_s,ax_g,ay_g,gz_dps,ref_tilt_deg,movement,ref_incl3d_deg,gyr_offplane_dps
  Broad b;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string f[8];
    for (auto& x : f) std::getline(ss, x, ',');
    auto num = [](const std::string& s) { return s == "nan" ? std::nan("") : std::stod(s); };
    b.t.push_back(num(f[0]));
    b.ax.push_back(num(f[1]));
    b.ay.push_back(num(f[2]));
    b.gz.push_back(num(f[3]));
    b.ref.push_back(num(f[4]));
    b.movement.push_back(static_cast<int>(num(f[5])));
    b.offplane.push_back(num(f[7]));
  }
  return b;
}

/// RMS of (estimate − reference) with the constant mounting offset between the optical and the
/// inertial frame removed: the offset is the mean difference over the initial rest (t < 30 s).
template <class Est>
std::pair<double, double> tilt_rms(const Broad& b, Est& e, std::vector<std::uint32_t>* flags = nullptr) {
  std::vector<double> est(b.t.size());
  for (std::size_t i = 0; i < b.t.size(); ++i) {
    const auto o = e.update(b.t[i], ClusterSample<double>{b.ax[i], b.ay[i], b.gz[i]});
    est[i] = o.tilt_deg;
    if (flags) flags->push_back(o.flags);
  }
  double off = 0;
  int n = 0;
  for (std::size_t i = 0; i < b.t.size(); ++i) {
    if (b.t[i] > 2.0 && b.t[i] < 30.0 && std::isfinite(b.ref[i])) {
      off += std::remainder(est[i] - b.ref[i], 360.0);
      ++n;
    }
  }
  off /= n;
  double all = 0, planar = 0;
  int na = 0, np = 0;
  for (std::size_t i = 0; i < b.t.size(); ++i) {
    if (!std::isfinite(b.ref[i]) || b.t[i] < 2.0) continue;
    const double d = std::remainder(est[i] - b.ref[i] - off, 360.0);
    all += d * d;
    ++na;
    if (b.offplane[i] < 5.0) {
      planar += d * d;
      ++np;
    }
  }
  return {std::sqrt(all / na), std::sqrt(planar / np)};
}

}  // namespace

TEST_CASE("BROAD trial 02: real noise, rest detection and tilt", "[robust][real]") {
  const auto path = test::real_data_or_skip("broad-02/broad_02_slow_rotation.csv");
  const Broad b = load(path);
  REQUIRE(b.t.size() > 50000);
  const double rate = (static_cast<double>(b.t.size()) - 1) / (b.t.back() - b.t.front());

  RobustSegmentEstimator<double> robust(RobustParams{}, rate);
  std::vector<std::uint32_t> flags;
  const auto [r_all, r_planar] = tilt_rms(b, robust, &flags);
  SegmentParams sp;
  SegmentEstimator<double, AutoNuller, AutoResetter> f(sp, rate);
  std::vector<std::uint32_t> fflags;
  const auto [f_all, f_planar] = tilt_rms(b, f, &fflags);
  AccelOnlySegmentEstimator<double> acc(AccelOnlyParams{}, rate);
  const auto [a_all, a_planar] = tilt_rms(b, acc);
  std::printf("BROAD 02 tilt RMS (deg): robust %.2f (near-planar rows %.2f), method F %.2f (%.2f), "
              "accelerometer %.2f (%.2f)\n", r_all, r_planar, f_all, f_planar, a_all, a_planar);
  CAPTURE(r_all, r_planar, f_all, f_planar, a_all, a_planar);

  // The initial 34 s are rest: the robust detector says so; the paper's σ = 0.1° test never fires.
  int rest = 0, n = 0, f_nulls = 0;
  for (std::size_t i = 0; i < b.t.size(); ++i) {
    if (b.t[i] > 3.0 && b.t[i] < 33.0) {
      ++n;
      rest += (flags[i] & kAtRest) ? 1 : 0;
      f_nulls += (fflags[i] & kNullUpdated) ? 1 : 0;
    }
  }
  CHECK(rest > 0.9 * n);
  CHECK(f_nulls == 0);
  // rest is not claimed through the movement phase
  int rest_moving = 0, moving = 0;
  for (std::size_t i = 0; i < b.t.size(); ++i) {
    if (b.movement[i] == 1 && std::abs(b.gz[i]) > 20.0) {
      ++moving;
      rest_moving += (flags[i] & kAtRest) ? 1 : 0;
    }
  }
  CHECK(rest_moving == 0);
  CHECK(moving > 1000);
  // the null at rest is the rest's mean gyro (0.20 °/s)
  CHECK(std::abs(robust.null_dps() - 0.2) < 0.3);
  CHECK(r_planar < f_planar);
  CHECK(r_all < f_all);
  // the figures README and docs/robust.md state ("robust 7.64°, method F 9.22°, accelerometer 7.13°;
  // near-planar 1.18°, 1.52°, 1.20°"), within two units of their last digit
  CHECK(std::abs(r_all - 7.64) <= 0.02);
  CHECK(std::abs(r_planar - 1.18) <= 0.02);
  CHECK(std::abs(f_all - 9.22) <= 0.02);
  CHECK(std::abs(f_planar - 1.52) <= 0.02);
  CHECK(std::abs(a_all - 7.13) <= 0.02);
  CHECK(std::abs(a_planar - 1.20) <= 0.02);
}

TEST_CASE("BROAD trial 02: a shorter correction time constant follows the accelerometer more", "[robust][real][tau]") {
  // docs/robust.md: "τ = 0.5 s: 6.29 / 0.81 °; τ = 2 s: 8.80 / 1.33 °" (tau_motion_s; all rows / near-planar rows),
  // within two units of the last digit; the default 1 s lies between them.
  const auto path = test::real_data_or_skip("broad-02/broad_02_slow_rotation.csv");
  const Broad b = load(path);
  REQUIRE(b.t.size() > 50000);
  const double rate = (static_cast<double>(b.t.size()) - 1) / (b.t.back() - b.t.front());
  auto run = [&](double tau) {
    RobustParams p;
    p.tau_motion_s = tau;
    RobustSegmentEstimator<double> e(p, rate);
    return tilt_rms(b, e);
  };
  const auto [s_all, s_planar] = run(0.5);
  const auto [d_all, d_planar] = run(1.0);
  const auto [l_all, l_planar] = run(2.0);
  std::printf("BROAD 02 robust tilt RMS by tau_motion_s (deg): 0.5 s %.2f / %.2f, 1 s %.2f / %.2f, 2 s %.2f / %.2f\n",
              s_all, s_planar, d_all, d_planar, l_all, l_planar);
  CAPTURE(s_all, s_planar, d_all, d_planar, l_all, l_planar);
  CHECK(s_all < d_all);
  CHECK(d_all < l_all);
  CHECK(std::abs(s_all - 6.29) <= 0.02);
  CHECK(std::abs(s_planar - 0.81) <= 0.02);
  CHECK(std::abs(l_all - 8.80) <= 0.02);
  CHECK(std::abs(l_planar - 1.33) <= 0.02);
}

TEST_CASE("BROAD trial 02 cut 45 s in (in motion): robust as good as the still start from 10 s on", "[robust][real][start]") {
  const auto path = test::real_data_or_skip("broad-02/broad_02_slow_rotation.csv");
  const Broad b = load(path);
  REQUIRE(b.t.size() > 50000);
  const double rate = (static_cast<double>(b.t.size()) - 1) / (b.t.back() - b.t.front());
  std::size_t cut = 0;
  while (b.t[cut] < 45.0) ++cut;
  REQUIRE(b.movement[cut] == 1);  // the recording is in motion where it is cut
  auto run = [&](std::size_t from, std::vector<double>& est, std::uint32_t& flags_after_init) {
    RobustSegmentEstimator<double> e(RobustParams{}, rate);
    est.assign(b.t.size(), std::nan(""));
    for (std::size_t i = from; i < b.t.size(); ++i) {
      const auto o = e.update(b.t[i], ClusterSample<double>{b.ax[i], b.ay[i], b.gz[i]});
      est[i] = o.tilt_deg;
      if (b.t[i] < b.t[from] + 1.2) flags_after_init = o.flags;
    }
  };
  std::vector<double> still, moving;
  std::uint32_t f_still = 0, f_moving = 0;
  run(0, still, f_still);
  run(cut, moving, f_moving);
  // The still start's mounting offset (its initial rest), applied to both.
  double off = 0;
  int n = 0;
  for (std::size_t i = 0; i < b.t.size(); ++i) {
    if (b.t[i] > 2.0 && b.t[i] < 30.0 && std::isfinite(b.ref[i])) {
      off += std::remainder(still[i] - b.ref[i], 360.0);
      ++n;
    }
  }
  off /= n;
  auto rms = [&](const std::vector<double>& est) {
    double s = 0;
    int k = 0;
    for (std::size_t i = cut; i < b.t.size(); ++i) {
      if (b.t[i] < b.t[cut] + 10.0 || !std::isfinite(b.ref[i])) continue;
      const double d = std::remainder(est[i] - b.ref[i] - off, 360.0);
      s += d * d;
      ++k;
    }
    return std::sqrt(s / k);
  };
  const double r_still = rms(still), r_moving = rms(moving);
  std::printf("BROAD 02 from 55 s: robust started still %.2f deg RMS, started in motion at 45 s %.2f deg\n", r_still,
              r_moving);
  CAPTURE(r_still, r_moving);
  CHECK((f_moving & kInitInMotion) != 0);
  CHECK((f_moving & kUncertain) != 0);
  CHECK((f_still & kInitInMotion) == 0);
  CHECK((r_moving <= 1.5 * r_still || r_moving <= r_still + 0.3));
  // docs/robust.md: "9.01° RMS from 55 s on against 9.01° for the same stretch of the still start"
  CHECK(std::abs(r_moving - 9.01) <= 0.02);
  CHECK(std::abs(r_still - 9.01) <= 0.02);
}
