// SPDX-License-Identifier: MIT
// Long runs: 24 h at 100 Hz (8.64 M samples) and 1 h at 1 kHz (3.6 M samples), compute only.
//
// 1. Precision. Noise-free readings with a constant gyro offset, time stamps from 0 and on an
//    epoch-like base (t0 = 1.7e9 s, where a double still resolves 0.24 µs). The tilt must equal a
//    long-double integral of the same samples with the same dt rule: for method A from the samples
//    and the known offset, for A and C from the rate each output reports. A float time base or a
//    float integral would be off by degrees after a day.
// 2. Drift. Readings with white noise, a gyro offset drifting by ±1 °/s over the day and a random
//    walk, motion (20 s of swinging) alternating with rest (10 s), through C, F and robust: the
//    error against the simulated truth stays bounded hour after hour (auto-null and auto-reset do
//    their job; nothing explodes), in float and double.
#include "support.hpp"

#include <catch2/catch_template_test_macros.hpp>
#include <catch2/catch_test_macros.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace gyrogonio;
using namespace gyrogonio::rel;

namespace {

/// Motion of one segment: whole periods of a sine swing (tilt continuous, rate switching on and
/// off), then rest. Abrupt starts keep the stillness test of eq. (6) from firing on a slow
/// swing, which would bias method C's null by design of the method, not of the code.
struct Motion {
  double centre_deg, amp_deg, hz;
  double cycle_s{30.0}, move_s{20.0};  // hz * move_s must be a whole number
  void at(double t, double& tilt, double& rate) const noexcept {
    const double c = std::fmod(t, cycle_s);
    if (c >= move_s) {
      tilt = centre_deg;
      rate = 0.0;
      return;
    }
    const double w = 2 * kPi * hz;
    tilt = centre_deg + amp_deg * std::sin(w * c);
    rate = amp_deg * w * std::cos(w * c);
  }
};

const Motion kThigh{-20.0, 25.0, 0.5};
const Motion kShank{10.0, 40.0, 0.75};

struct Hourly {
  std::vector<double> rms, max_abs;
};

double env_double(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v ? std::atof(v) : fallback;
}

}  // namespace

TEMPLATE_TEST_CASE("long runs: the time base and the integral keep their precision", "[reliability][longrun]", float,
                   double) {
  using S = TestType;
  struct Case { double rate_hz, hours; };
  for (Case c : {Case{100.0, 24.0}, Case{1000.0, 1.0}}) {
    for (double t0 : {0.0, 1.7e9}) {
      const double bias = 1.25;
      KneeParams p;
      p.thigh.previous_null_dps = p.shank.previous_null_dps = bias;
      auto ests = methods_under_test<S>(p, c.rate_hz, "A,C");
      REQUIRE(ests.size() == 2);
      const long n = std::lround(c.hours * 3600.0 * c.rate_hz);
      // References in long double, with the estimator's rule tilt += rate · (t_i − t_{i−1}):
      //  - for A, from the samples themselves and the known offset (independent of the estimator);
      //  - for A and C, from the rate each output reports it used (C's null moves).
      long double ind_th = 0, ind_sh = 0;
      std::vector<long double> own_th(ests.size(), 0), own_sh(ests.size(), 0);
      double t_prev = t0;
      std::vector<double> max_ind(ests.size(), 0.0);
      std::vector<double> max_own(ests.size(), 0.0);
      KneeOutput<S> last{};
      for (long i = 0; i < n; ++i) {
        const double tm = static_cast<double>(i) / c.rate_hz;
        const double t = t0 + tm;
        double th, w_th, sh, w_sh;
        // Still for the first 2 s (the initialisation window), then the swing cycle.
        // Motion starts half a check period after a check (see the drift test below).
        const double tc = tm < 2.0 ? 20.0 : tm - 2.0 + 20.0 + 0.5 * p.thigh.check_period_s;
        kThigh.at(tc, th, w_th);
        kShank.at(tc, sh, w_sh);
        const ClusterSample<S> a = reading<S>(th, w_th + bias), b = reading<S>(sh, w_sh + bias);
        const long double dt = static_cast<long double>(t) - static_cast<long double>(t_prev);
        t_prev = t;
        const bool check = (i & 255) == 0 || i == n - 1;
        for (std::size_t k = 0; k < ests.size(); ++k) {
          const KneeOutput<S> o = ests[k].update(t, a, b);
          if (o.thigh.flags & kInitialising) {
            own_th[k] = static_cast<long double>(o.thigh.tilt_deg);
            own_sh[k] = static_cast<long double>(o.shank.tilt_deg);
            if (k == 0) {
              ind_th = own_th[k];
              ind_sh = own_sh[k];
            }
          } else {
            own_th[k] += static_cast<long double>(o.thigh.rate_dps) * dt;
            own_sh[k] += static_cast<long double>(o.shank.rate_dps) * dt;
            if (k == 0) {
              ind_th += (static_cast<long double>(a.gz_dps) - bias) * dt;
              ind_sh += (static_cast<long double>(b.gz_dps) - bias) * dt;
            }
          }
          if (check) {
            auto err = [](S v, long double r) {
              const double e = std::abs(static_cast<double>(v) - static_cast<double>(r));
              return std::isfinite(e) ? e : 1e30;
            };
            max_own[k] = std::max({max_own[k], err(o.thigh.tilt_deg, own_th[k]), err(o.shank.tilt_deg, own_sh[k])});
            max_ind[k] = std::max({max_ind[k], err(o.thigh.tilt_deg, ind_th), err(o.shank.tilt_deg, ind_sh)});
          }
          if (i == n - 1 && k == 0) last = o;
        }
      }
      CAPTURE(c.rate_hz, c.hours, t0);
      std::printf("longrun precision: %s %5.0f Hz %3.0f h t0=%-6.3g max |tilt - reference|: A %.3g deg "
                  "(own rate %.3g), C %.3g deg (own rate %.3g)\n",
                  std::is_same_v<S, float> ? "float " : "double", c.rate_hz, c.hours, t0, max_ind[0], max_own[0],
                  max_ind[1], max_own[1]);
      // The outputs are Scalar: a float tilt near 60° has a 4e-6° ulp, and float-reported rates
      // round each increment (7 significant digits) in the own-rate reference.
      const double tol_ind = std::is_same_v<S, float> ? 1e-4 : 1e-7;
      const double tol_own = std::is_same_v<S, float> ? 1e-1 : 1e-6;  // measured: 4e-4 and 4e-10
      // C's null is the mean of still, noise-free readings: the offset itself, so C integrates
      // what A does.
      CHECK(max_ind[0] < tol_ind);
      CHECK(max_ind[1] < tol_ind);
      CHECK(max_own[0] < tol_own);
      CHECK(max_own[1] < tol_own);
      CHECK(last.t_s == t0 + static_cast<double>(n - 1) / c.rate_hz);
      CHECK(all_finite(last));
    }
  }
}

TEMPLATE_TEST_CASE("long runs: error against truth stays bounded with noise and a drifting gyro offset",
                   "[reliability][longrun]", float, double) {
  using S = TestType;
  struct Case { double rate_hz, hours; };
  const double t0 = 1.7e9;
  const double noise_dps = env_double("GYROGONIO_LONGRUN_GYRO_NOISE_DPS", 0.05);
  for (Case c : {Case{100.0, 24.0}, Case{1000.0, 1.0}}) {
    const KneeParams p;
    auto ests = methods_under_test<S>(p, c.rate_hz, "C,F,robust");
    REQUIRE(ests.size() >= 2);
    const long n = std::lround(c.hours * 3600.0 * c.rate_hz);
    const long per_hour = std::lround(3600.0 * c.rate_hz);
    Rng r(2001);
    double walk_th = 0, walk_sh = 0;
    const double walk_step = 0.002 / std::sqrt(c.rate_hz);  // 0.002 °/s/√s random walk
    std::vector<Hourly> hourly(ests.size());
    std::vector<double> ss(ests.size(), 0.0), mx(ests.size(), 0.0);
    std::vector<long> cnt(ests.size(), 0);
    std::vector<long> nonfinite(ests.size(), 0);
    // The first 2 s are still (initialisation), then the 30 s cycle.
    for (long i = 0; i < n; ++i) {
      const double tm = static_cast<double>(i) / c.rate_hz;
      const double t = t0 + tm;
      // Motion starts half a check period after a check: a full rate at a sample whose tilt has not
      // moved yet (an onset of zero duration, unphysical) would otherwise fool eq. (6) every cycle.
      const double tc = tm < 2.0 ? 20.0 : tm - 2.0 + 20.0 + 0.5 * p.thigh.check_period_s;
      double th, w_th, sh, w_sh;
      kThigh.at(tc, th, w_th);
      kShank.at(tc, sh, w_sh);
      walk_th += walk_step * r.noise();
      walk_sh += walk_step * r.noise();
      const double drift = 1.0 * std::sin(2 * kPi * tm / (8 * 3600.0));
      ClusterSample<double> a = reading<double>(th, w_th + 1.5 + drift + walk_th + noise_dps * r.noise());
      ClusterSample<double> b = reading<double>(sh, w_sh - 0.8 - drift + walk_sh + noise_dps * r.noise());
      a.ax_g += 0.0008 * r.noise();
      a.ay_g += 0.0008 * r.noise();
      b.ax_g += 0.0008 * r.noise();
      b.ay_g += 0.0008 * r.noise();
      const ClusterSample<S> as{static_cast<S>(a.ax_g), static_cast<S>(a.ay_g), static_cast<S>(a.gz_dps)};
      const ClusterSample<S> bs{static_cast<S>(b.ax_g), static_cast<S>(b.ay_g), static_cast<S>(b.gz_dps)};
      const double true_knee = sh - th;
      // Score at rest, 2 s after the motion stops (methods with resets have had time to act).
      const double cyc = std::fmod(tc, 30.0);
      const bool score = tm > 2.0 && cyc >= 22.0 && cyc < 29.9;
      for (std::size_t k = 0; k < ests.size(); ++k) {
        const KneeOutput<S> o = ests[k].update(t, as, bs);
        if (!all_finite(o)) ++nonfinite[k];
        if (score) {
          const double e = wrap180(static_cast<double>(o.knee_deg) - true_knee);
          ss[k] += e * e;
          mx[k] = std::max(mx[k], std::abs(e));
          ++cnt[k];
        }
      }
      if ((i + 1) % per_hour == 0) {
        for (std::size_t k = 0; k < ests.size(); ++k) {
          hourly[k].rms.push_back(cnt[k] ? std::sqrt(ss[k] / static_cast<double>(cnt[k])) : 0.0);
          hourly[k].max_abs.push_back(mx[k]);
          ss[k] = mx[k] = 0.0;
          cnt[k] = 0;
        }
      }
    }
    for (std::size_t k = 0; k < ests.size(); ++k) {
      const Hourly& h = hourly[k];
      CAPTURE(ests[k].name, c.rate_hz, c.hours);
      REQUIRE(!h.rms.empty());
      const double worst_rms = *std::max_element(h.rms.begin(), h.rms.end());
      const double worst_max = *std::max_element(h.max_abs.begin(), h.max_abs.end());
      std::printf("longrun drift: %-6s %-6s %5.0f Hz %4.0f h: hourly knee RMS at rest first %.3g last %.3g worst %.3g, "
                  "max |err| %.3g deg\n",
                  ests[k].name.c_str(), std::is_same_v<S, float> ? "float" : "double", c.rate_hz, c.hours, h.rms.front(),
                  h.rms.back(), worst_rms, worst_max);
      CHECK(nonfinite[k] == 0);
      // Method C has no absolute reference: its error is a random walk of the null estimates'
      // errors times 20 s of motion per 30 s cycle, which reaches tens of degrees in a day (the
      // paper's reason for auto-resetting); bounded here well below the 104° RMS of an error that
      // has exploded and wraps uniformly. F and robust are held to the accelerometer and stay
      // within a few degrees all day.
      if (ests[k].name == "C") {
        CHECK(worst_rms < 40.0);  // measured 22°; a drifting, unnulled knee is uniform: 104° RMS
      } else {
        CHECK(worst_rms < 3.0);
        CHECK(worst_max < 8.0);
      }
    }
  }
}
