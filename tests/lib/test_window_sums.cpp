// SPDX-License-Identifier: MIT
// The running-sum windows (WindowSums::kRunning: AutoNuller's default, and BasicAutoResetter's
// alternative) against the two-pass ones (kTwoPass) they screen: every null and reset decision, every output and every null the
// same, the auto-nuller's last SD within 1e-9°, on every shipped trial (data/), every CSV of the
// bad-input and fuzz corpora (tests/cli/bad, fuzz/corpus/csv_trial) and seeded hostile streams.
#include "csv_columns.hpp"
#include "support.hpp"

#include "gyrogonio/knee.hpp"
#include "gyrogonio/nuller.hpp"
#include "gyrogonio/resetter.hpp"

#include <catch2/catch_template_test_macros.hpp>
#include <catch2/catch_test_macros.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace gyrogonio;

template class gyrogonio::BasicAutoNuller<WindowSums::kTwoPass>;
template class gyrogonio::BasicAutoNuller<WindowSums::kRunning>;
template class gyrogonio::BasicAutoResetter<WindowSums::kTwoPass>;
template class gyrogonio::BasicAutoResetter<WindowSums::kRunning>;

namespace {

struct Stream {
  std::string name;
  std::vector<double> t;
  std::vector<ClusterSampled> thigh, shank;
};

/// The sensor columns of a CSV by header name (csv_columns.hpp: a cell that is not a number is NaN).
bool read_csv(const std::filesystem::path& path, Stream& s) {
  const auto cols = test::read_columns(path, test::sensor_columns());
  if (!cols || (*cols)[0].empty()) return false;
  const auto& c = *cols;
  s.name = path.filename().string();
  for (std::size_t k = 0; k < c[0].size(); ++k) {
    s.t.push_back(c[0][k]);
    s.thigh.push_back({c[1][k], c[2][k], c[3][k]});
    s.shank.push_back({c[4][k], c[5][k], c[6][k]});
  }
  return true;
}

/// Hostile streams: still stretches whose tilt SD sits at the stillness threshold, near ±90° and
/// ±180°, spinning segments (the unwrapped tilt runs far from any anchor), NaN and absurd values,
/// gaps and repeated times, and long runs (the running sums' re-sum period).
Stream hostile(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> z(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Stream s;
  s.name = "hostile-" + std::to_string(seed);
  double t = 0.0, th = 360.0 * (u(rng) - 0.5), sh = th + 90.0 * u(rng);
  const std::size_t n = 20000 + static_cast<std::size_t>(20000 * u(rng));
  int mode = 0;
  double sd = 0.1, spin = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    if (k % 700 == 0) {
      mode = static_cast<int>(6 * u(rng));
      // Tilt noise of SD near 0.1° over a window (the threshold): σ of the per-sample noise.
      sd = 0.1 * (0.9 + 0.2 * u(rng));
      spin = (u(rng) - 0.5) * 4000.0;
      if (u(rng) < 0.3) th = (u(rng) < 0.5 ? 90.0 : 179.9) * (u(rng) < 0.5 ? 1 : -1);
    }
    t += 0.01 * (1.0 + 0.01 * (u(rng) - 0.5));
    if (u(rng) < 0.0005) t += 0.5 + u(rng);  // a gap
    double rt = 0.0, rs = 0.0, nt = 0.0;
    switch (mode) {
      case 0: nt = sd * z(rng); break;                          // still, at the threshold
      case 1: rt = 40.0 * std::sin(0.02 * static_cast<double>(k)); rs = 2 * rt; break;  // swinging
      case 2: rt = spin; rs = -spin; break;                     // spinning
      case 3: nt = 0.03 * z(rng); rt = 0.5; break;              // still with a drifting gyro
      case 4: rt = 200.0 * z(rng); break;                       // shaking
      default: nt = 2.0 * z(rng); break;                        // noisy accelerometer
    }
    th += rt * 0.01;
    sh += rs * 0.01;
    const double a = (th + nt) * test::kDeg, b = (sh + nt) * test::kDeg;
    ClusterSampled ct{std::cos(a), -std::sin(a), rt + 0.5 + 0.2 * z(rng)};
    ClusterSampled cs{std::cos(b), -std::sin(b), rs - 0.3 + 0.2 * z(rng)};
    const double r = u(rng);
    if (r < 0.0005) ct.gz_dps = std::numeric_limits<double>::quiet_NaN();
    else if (r < 0.001) cs.ax_g = std::numeric_limits<double>::infinity();
    else if (r < 0.0012) ct.ay_g = 1e300;
    s.t.push_back(r > 0.9995 ? t - 0.02 : t);  // now and then a time that does not increase
    s.thigh.push_back(ct);
    s.shank.push_back(cs);
  }
  return s;
}

std::vector<Stream> corpus() {
  std::vector<Stream> out;
  const std::filesystem::path root = GYROGONIO_SOURCE_DIR;
  for (const char* dir : {"data", "tests/cli/bad", "fuzz/corpus/csv_trial"}) {
    if (!std::filesystem::is_directory(root / dir)) continue;
    for (const auto& e : std::filesystem::directory_iterator(root / dir)) {
      if (!e.is_regular_file()) continue;
      Stream s;
      if (read_csv(e.path(), s)) out.push_back(std::move(s));
    }
  }
  for (std::uint32_t seed = 1; seed <= 6; ++seed) out.push_back(hostile(seed));
  return out;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <class Scalar, class NF, class RF, class NR, class RR>
void compare(const Stream& s, std::size_t& checks, std::size_t& nulls, std::size_t& resets, double& worst_sd,
             const KneeParams& p = {}) {
  KneeEstimator<Scalar, NF, RF> fast(p, 100.0);
  KneeEstimator<Scalar, NR, RR> ref(p, 100.0);
  // The stream in Scalar first, in a loop of its own. Rounded in the loop that runs the estimators, GCC
  // 12.2's SLP vectorizer (here at -O3; its six-line reproducer fails at -O2 too) dropped the double ->
  // float -> double round trip of one estimator's input pair and not of the other's, and the float twins
  // differed from the first sample (a compiler bug: docs/speed.md, "The redesign's cost").
  std::vector<ClusterSample<Scalar>> th(s.t.size()), sh(s.t.size());
  for (std::size_t k = 0; k < s.t.size(); ++k) {
    th[k] = {static_cast<Scalar>(s.thigh[k].ax_g), static_cast<Scalar>(s.thigh[k].ay_g),
             static_cast<Scalar>(s.thigh[k].gz_dps)};
    sh[k] = {static_cast<Scalar>(s.shank[k].ax_g), static_cast<Scalar>(s.shank[k].ay_g),
             static_cast<Scalar>(s.shank[k].gz_dps)};
  }
  for (std::size_t k = 0; k < s.t.size(); ++k) {
    const ClusterSample<Scalar>& a = th[k];
    const ClusterSample<Scalar>& b = sh[k];
    const auto o = fast.update(s.t[k], a, b);
    const auto r = ref.update(s.t[k], a, b);
    REQUIRE(o.flags == r.flags);  // every null and reset decision (and every other flag)
    REQUIRE(same_bits(static_cast<double>(o.knee_deg), static_cast<double>(r.knee_deg)));
    REQUIRE(same_bits(static_cast<double>(o.knee_vel_dps), static_cast<double>(r.knee_vel_dps)));
    REQUIRE(same_bits(fast.thigh().tilt_deg(), ref.thigh().tilt_deg()));
    REQUIRE(same_bits(fast.shank().tilt_deg(), ref.shank().tilt_deg()));
    REQUIRE(same_bits(fast.thigh().null_dps(), ref.thigh().null_dps()));
    REQUIRE(same_bits(fast.shank().null_dps(), ref.shank().null_dps()));
    if constexpr (requires { fast.thigh().nuller().last_sd_deg(); }) {
      const double d = std::max(std::abs(fast.thigh().nuller().last_sd_deg() - ref.thigh().nuller().last_sd_deg()),
                                std::abs(fast.shank().nuller().last_sd_deg() - ref.shank().nuller().last_sd_deg()));
      worst_sd = std::max(worst_sd, d);
      REQUIRE(d <= 1e-9);
    }
    const std::uint32_t f = o.flags;
    nulls += ((f & kNullUpdated) ? 1 : 0) + ((f & (kNullUpdated << kShankShift)) ? 1 : 0);
    resets += ((f & kResetApplied) ? 1 : 0) + ((f & (kResetApplied << kShankShift)) ? 1 : 0);
    ++checks;
  }
}

}  // namespace

TEMPLATE_TEST_CASE("running-sum windows decide as the two-pass windows on every corpus", "[window_sums]", double,
                   float) {
  using S = TestType;
  using RunN = BasicAutoNuller<WindowSums::kRunning>;
  using RunR = BasicAutoResetter<WindowSums::kRunning>;
  using TwoN = BasicAutoNuller<WindowSums::kTwoPass>;
  using TwoR = BasicAutoResetter<WindowSums::kTwoPass>;
  STATIC_REQUIRE(std::is_same_v<AutoNuller, RunN>);
  STATIC_REQUIRE(std::is_same_v<AutoResetter, TwoR>);  // kRunning's resetter costs more (docs/speed.md)
  const std::vector<Stream> streams = corpus();
  REQUIRE(streams.size() >= 6);
  std::size_t samples = 0, nulls = 0, resets = 0, shipped = 0;
  double worst_sd = 0.0;
  for (const Stream& s : streams) {
    CAPTURE(s.name);
    shipped += s.name.rfind("hostile-", 0) == 0 ? 0 : 1;
    compare<S, RunN, RunR, TwoN, TwoR>(s, samples, nulls, resets, worst_sd);  // F
    compare<S, RunN, NoResetter, TwoN, NoResetter>(s, samples, nulls, resets, worst_sd);  // C
    compare<S, PreviousDayNuller, RunR, PreviousDayNuller, TwoR>(s, samples, nulls, resets, worst_sd);  // D
    // Eq. (9) literally: unstable, the history drifts from the accelerometer until the differences
    // wrap past ±180° (the running sum must then give way to the pass).
    KneeParams literal;
    literal.thigh.reset_rule = literal.shank.reset_rule = ResetRule::kLiteral;
    compare<S, RunN, RunR, TwoN, TwoR>(s, samples, nulls, resets, worst_sd, literal);
  }
  INFO("streams " << streams.size() << " (files " << shipped << "), samples " << samples << ", nulls " << nulls
                  << ", resets " << resets << ", worst last-SD difference " << worst_sd << "°");
  CHECK(worst_sd <= 1e-9);
  // The corpora exercise both outcomes of both checks (the comparison would be empty otherwise).
  CHECK(nulls > 1000);
  CHECK(resets > 100);
}

TEST_CASE("running-sum windows after set_state re-make their sums", "[window_sums]") {
  const Stream s = hostile(99);
  KneeParams p;
  KneeEstimator<double, AutoNuller, AutoResetter> a(p, 100.0), b(p, 100.0);
  KneeEstimator<double, BasicAutoNuller<WindowSums::kTwoPass>, BasicAutoResetter<WindowSums::kTwoPass>> ref(p, 100.0);
  for (std::size_t k = 0; k < s.t.size(); ++k) {
    if (k == s.t.size() / 2) {  // b continues from a's state (its running sums start unknown)
      b.thigh().set_state(a.thigh().get_state());
      b.shank().set_state(a.shank().get_state());
    }
    const auto oa = a.update(s.t[k], s.thigh[k], s.shank[k]);
    const auto ob = b.update(s.t[k], s.thigh[k], s.shank[k]);
    const auto r = ref.update(s.t[k], s.thigh[k], s.shank[k]);
    REQUIRE(oa.flags == r.flags);
    REQUIRE(same_bits(oa.knee_deg, r.knee_deg));
    if (k > s.t.size() / 2) {
      REQUIRE(ob.flags == r.flags);
      REQUIRE(same_bits(ob.knee_deg, r.knee_deg));
    }
  }
}

TEST_CASE("running-sum windows decide as the two-pass windows at the stillness threshold itself", "[window_sums]") {
  // Windows whose population SD lies within a few ulps of still_sigma_deg, far from and near the
  // anchor: only the rounding-error bound keeps the running sums from deciding these on their own.
  SegmentParams p;
  const SegmentCoefficients c(p, 100.0);
  std::size_t still = 0, checks = 0;
  for (double centre : {0.0, 1.0, 45.0, 89.9, 90.0, -120.0, 179.99, 1000.0, -3.0e4}) {
    for (int k = -60; k <= 60; ++k) {
      BasicAutoNuller<WindowSums::kRunning> run(p, c);
      BasicAutoNuller<WindowSums::kTwoPass> two(p, c);
      // Alternating ±s about the centre: population SD s·sqrt(1 − 1/N²) for an odd window.
      const double n = static_cast<double>(c.null_samples);
      const double s = p.still_sigma_deg / std::sqrt(1.0 - 1.0 / (n * n)) * (1.0 + k * 1e-15);
      for (long i = 0; i < 3 * c.null_samples + k % 7; ++i) {
        const double x = centre + ((i % 2) ? s : -s) + (i < 10 ? 5.0 : 0.0);  // the anchor off the window
        run.push(x, 0.01 * static_cast<double>(i), true, true);
        two.push(x, 0.01 * static_cast<double>(i), true, true);
        double nr = -1.0, nt = -1.0;
        const bool dr = run.check(nr), dt = two.check(nt);
        REQUIRE(dr == dt);
        REQUIRE(same_bits(nr, nt));
        REQUIRE(std::abs(run.last_sd_deg() - two.last_sd_deg()) <= 1e-9);
        ++checks;
        still += dt ? 1 : 0;
      }
    }
  }
  INFO("checks " << checks << ", still " << still);
  CHECK(still > 0);
  CHECK(still < checks);
}
