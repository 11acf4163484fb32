// SPDX-License-Identifier: MIT
// Sensor, goniometer and acquisition models; CSV output.
#include "sim.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace gyrogonio::sim {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRad2Deg = 180.0 / kPi;

/// One random stream per effect (and per segment): switching an effect off cannot move any
/// other effect's numbers.
enum Stream : std::uint32_t {
  kGyroNull = 10, kGyroBetweenDays, kGyroRandomWalk, kGyroThermal, kGyroNoise, kGyroScale,
  kAccelNoise = 20, kAccelOffset, kAccelScale, kAccelMisalign,
  kFesVibration = 30, kFesPickup, kImpact,
  kJitter = 40, kDrop,
  kGonioNoise = 50, kGonioNonlinearity, kGonioCrosstalk, kGonioSlip,
};
enum Segment : std::uint32_t { kThigh = 0, kShank = 1 };

double quantise(double x, double range, int bits) noexcept {
  if (bits <= 0 || !(range > 0.0)) return x;
  const double half = std::ldexp(1.0, bits - 1);
  const double lsb = range / half;
  const double code = std::clamp(std::nearbyint(x / lsb), -half, half - 1.0);
  return code * lsb;
}

double clip(double x, double range) noexcept { return range > 0.0 ? std::clamp(x, -range, range) : x; }

double smoothstep5(double tau) noexcept {
  if (tau <= 0.0) return 0.0;
  if (tau >= 1.0) return 1.0;
  return tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
}

/// Per-cluster constants drawn once per trial.
struct ClusterErrors {
  double null_dps, previous_day_null_dps, thermal_dps, gyro_scale;
  double ax_offset_g, ay_offset_g, ax_scale, ay_scale, misalign_rad;
};

ClusterErrors draw_cluster(const SimConfig& c, std::uint32_t seg) {
  ClusterErrors e{};
  e.null_dps = Rng(c.seed, kGyroNull, seg).symmetric(c.gyro_null_dps);
  Rng bd(c.seed, kGyroBetweenDays, seg);
  e.previous_day_null_dps = e.null_dps + bd.sign() * c.gyro_between_days_dps * bd.uniform(0.75, 1.25);
  Rng th(c.seed, kGyroThermal, seg);
  e.thermal_dps = th.sign() * c.gyro_thermal_dps * th.uniform(0.5, 1.0);
  e.gyro_scale = 1.0 + Rng(c.seed, kGyroScale, seg).symmetric(c.gyro_scale_error);
  Rng off(c.seed, kAccelOffset, seg);
  e.ax_offset_g = off.symmetric(c.accel_offset_g);
  e.ay_offset_g = off.symmetric(c.accel_offset_g);
  Rng sc(c.seed, kAccelScale, seg);
  e.ax_scale = 1.0 + sc.symmetric(c.accel_scale_error);
  e.ay_scale = 1.0 + sc.symmetric(c.accel_scale_error);
  e.misalign_rad = Rng(c.seed, kAccelMisalign, seg).symmetric(c.accel_misalign_deg) / kRad2Deg;
  return e;
}

/// FES artefacts on one cluster's three channels, generated at the internal high rate, passed
/// through the anti-alias filter, then read at the sample instants by linear interpolation.
struct Artefacts {
  std::array<std::vector<double>, 3> hr;  // ax, ay, gz
  double hr_rate{0};
  bool any{false};
  double at(int ch, double t) const noexcept {
    if (!any) return 0.0;
    const auto& v = hr[static_cast<std::size_t>(ch)];
    const double x = t * hr_rate;
    const double i0 = std::floor(x);
    if (i0 < 0.0) return v.front();
    const auto i = static_cast<std::size_t>(i0);
    if (i + 1 >= v.size()) return v.back();
    const double f = x - i0;
    return v[i] + f * (v[i + 1] - v[i]);
  }
};

double fes_envelope(const std::vector<Interval>& on, double t) noexcept {
  double e = 0.0;
  for (const auto& iv : on) {
    const double ramp = std::min(0.2, 0.25 * (iv.t1_s - iv.t0_s));
    if (ramp <= 0.0) continue;
    e += smoothstep5((t - iv.t0_s) / ramp) - smoothstep5((t - (iv.t1_s - ramp)) / ramp);
  }
  return std::clamp(e, 0.0, 1.0);
}

Artefacts make_artefacts(const SimConfig& c, const Motion& m, std::uint32_t seg, double t_end) {
  Artefacts a;
  const double factor = seg == kShank ? c.fes_shank_factor : 1.0;
  const double vib[3] = {c.fes_vib_accel_g * factor, c.fes_vib_accel_g * factor, c.fes_vib_gyro_dps * factor};
  const double pick[3] = {c.fes_pickup_accel_g * factor, c.fes_pickup_accel_g * factor,
                          c.fes_pickup_gyro_dps * factor};
  const bool any_vib = !m.fes_on.empty() && (vib[0] > 0 || vib[2] > 0);
  const bool any_pick = !m.fes_on.empty() && (pick[0] > 0 || pick[2] > 0);
  bool any_impact = false;
  for (const auto& im : m.impacts) any_impact = any_impact || (im.segment == static_cast<int>(seg) && c.impact_g > 0);
  if (!any_vib && !any_pick && !any_impact) return a;
  a.any = true;
  a.hr_rate = c.rate_hz * c.oversample;
  const double dt = 1.0 / a.hr_rate;
  const auto n = static_cast<std::size_t>(std::ceil((t_end + 0.5) * a.hr_rate)) + 2;
  for (auto& v : a.hr) v.assign(n, 0.0);

  // Muscle vibration: fundamental at the stimulation frequency plus its second harmonic, with a
  // slow amplitude modulation, under the stimulation envelope.
  Rng rv(c.seed, kFesVibration, seg);
  std::array<double, 3> amp{}, ph1{}, ph2{};
  for (int ch = 0; ch < 3; ++ch) {
    const auto k = static_cast<std::size_t>(ch);
    amp[k] = vib[ch] * rv.uniform(0.5, 1.0);
    ph1[k] = rv.uniform(0, 2 * kPi);
    ph2[k] = rv.uniform(0, 2 * kPi);
  }
  const double mod_hz = rv.uniform(0.2, 0.6), mod_ph = rv.uniform(0, 2 * kPi);
  const double w = 2.0 * kPi * c.fes_hz;
  if (any_vib) {
    for (std::size_t i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) * dt;
      const double e = fes_envelope(m.fes_on, t);
      if (e == 0.0) continue;
      const double mod = e * (1.0 + 0.3 * std::sin(2.0 * kPi * mod_hz * t + mod_ph));
      for (std::size_t ch = 0; ch < 3; ++ch)
        a.hr[ch][i] += amp[ch] * mod * (std::sin(w * t + ph1[ch]) + 0.3 * std::sin(2.0 * w * t + ph2[ch]));
    }
  }
  // Electrical pick-up: each stimulus pulse leaves a spike decaying with fes_pickup_tau_s in the
  // sensor interface; each high-rate sample holds its exact average over the sample interval.
  if (any_pick) {
    Rng rp(c.seed, kFesPickup, seg);
    std::array<double, 3> pa{};
    for (std::size_t ch = 0; ch < 3; ++ch) pa[ch] = pick[ch] * rp.sign() * rp.uniform(0.5, 1.0);
    const double tau = c.fes_pickup_tau_s;
    for (const auto& iv : m.fes_on) {
      for (double tp = iv.t0_s; tp < iv.t1_s && tp < t_end + 0.5; tp += 1.0 / c.fes_hz) {
        const auto i0 = static_cast<std::size_t>(std::max(0.0, std::floor(tp * a.hr_rate - 0.5)));
        for (std::size_t i = i0; i < n; ++i) {
          const double lo = std::max((static_cast<double>(i) - 0.5) * dt, tp), hi = (static_cast<double>(i) + 0.5) * dt;
          if (hi <= lo) continue;
          if (lo - tp > 20.0 * tau) break;
          const double avg = tau * (std::exp(-(lo - tp) / tau) - std::exp(-(hi - tp) / tau)) / dt;
          for (std::size_t ch = 0; ch < 3; ++ch) a.hr[ch][i] += pa[ch] * avg;
        }
      }
    }
  }
  // Soft-tissue wobble: the cluster rings on the soft tissue after an impact, a damped
  // translation (no rotation, so the gyro does not see it) along a random in-plane direction.
  if (any_impact) {
    Rng ri(c.seed, kImpact, seg);
    const double zeta = 0.3, wn = 2.0 * kPi * c.impact_hz, wd = wn * std::sqrt(1.0 - zeta * zeta);
    for (const auto& im : m.impacts) {
      const double dir = ri.uniform(0, 2 * kPi), peak = c.impact_g * im.scale * ri.uniform(0.7, 1.0);
      if (im.segment != static_cast<int>(seg)) continue;
      const auto i0 = static_cast<std::size_t>(std::max(0.0, std::ceil(im.t_s * a.hr_rate)));
      for (std::size_t i = i0; i < n; ++i) {
        const double tau = static_cast<double>(i) * dt - im.t_s;
        if (tau * zeta * wn > 12.0) break;
        // Normalised so that the largest swing is about amp.
        const double ring = peak * 1.2 * std::exp(-zeta * wn * tau) * std::sin(wd * tau);
        a.hr[0][i] += ring * std::cos(dir);
        a.hr[1][i] += ring * std::sin(dir);
      }
    }
  }
  if (c.aa_cutoff_hz > 0.0) {
    for (auto& v : a.hr) {
      AntiAlias f(c.aa_cutoff_hz, a.hr_rate);
      for (auto& x : v) x = f.update(x);
    }
  }
  return a;
}

}  // namespace

// --- anti-alias filter ---------------------------------------------------------------------------

AntiAlias::AntiAlias(double cutoff_hz, double rate_hz) {
  if (!(cutoff_hz > 0.0) || !(cutoff_hz < 0.5 * rate_hz))
    throw std::invalid_argument(fmt::format("aa_cutoff_hz: {} Hz must be in (0, {}) Hz", cutoff_hz, 0.5 * rate_hz));
  const double K = std::tan(kPi * cutoff_hz / rate_hz);
  for (int k = 0; k < 2; ++k) {
    // Butterworth pole pairs of order 4: Q = 1 / (2 sin((2k+1)π/8)).
    const double q = 1.0 / (2.0 * std::sin((2.0 * k + 1.0) * kPi / 8.0));
    const double norm = 1.0 / (1.0 + K / q + K * K);
    auto& s = s_[static_cast<std::size_t>(k)];
    s.b0 = K * K * norm;
    s.b1 = 2.0 * s.b0;
    s.b2 = s.b0;
    s.a1 = 2.0 * (K * K - 1.0) * norm;
    s.a2 = (1.0 - K / q + K * K) * norm;
    s.z1 = s.z2 = 0.0;
  }
}

double AntiAlias::update(double x) noexcept {
  for (auto& s : s_) {
    const double y = s.b0 * x + s.z1;
    s.z1 = s.b1 * x - s.a1 * y + s.z2;
    s.z2 = s.b2 * x - s.a2 * y;
    x = y;
  }
  return x;
}

// --- simulation ------------------------------------------------------------------------------

Trial simulate(const SimConfig& c) {
  c.validate();
  const Motion m = make_motion(c);
  const auto n = static_cast<std::size_t>(std::floor(m.duration_s * c.rate_hz + 1e-9)) + 1;

  // Sample instants (jittered, rounded to the microsecond written to the file) and drops.
  std::vector<double> t(n);
  std::vector<char> keep(n, 1);
  {
    Rng rj(c.seed, kJitter), rd(c.seed, kDrop);
    const double lim = 0.45 / c.rate_hz;
    for (std::size_t k = 0; k < n; ++k) {
      const double jit = std::clamp(c.jitter_s * rj.normal(), -lim, lim);
      const double nominal = static_cast<double>(k) / c.rate_hz;
      t[k] = std::nearbyint((nominal + (k == 0 ? 0.0 : jit)) * 1e6) / 1e6;
      const double u = rd.uniform();
      if (k > 0 && u < c.drop_prob) keep[k] = 0;
    }
  }

  const ClusterErrors err[2] = {draw_cluster(c, kThigh), draw_cluster(c, kShank)};
  const Artefacts art[2] = {make_artefacts(c, m, kThigh, t.back()), make_artefacts(c, m, kShank, t.back())};

  Rng gyro_noise[2] = {Rng(c.seed, kGyroNoise, kThigh), Rng(c.seed, kGyroNoise, kShank)};
  Rng gyro_rw[2] = {Rng(c.seed, kGyroRandomWalk, kThigh), Rng(c.seed, kGyroRandomWalk, kShank)};
  Rng acc_noise[2] = {Rng(c.seed, kAccelNoise, kThigh), Rng(c.seed, kAccelNoise, kShank)};
  double rw[2] = {0.0, 0.0};

  // Electrogoniometer: non-linearity zero at the two calibration postures (0° and 90°),
  // cross-talk growing with flexion (out-of-plane knee motion), optional slip in one movement.
  Rng gn(c.seed, kGonioNoise);
  const double nl_sign = Rng(c.seed, kGonioNonlinearity).sign();
  Rng gc(c.seed, kGonioCrosstalk);
  const double ct_hz = gc.uniform(0.02, 0.08), ct_ph = gc.uniform(0, 2 * kPi), ct_sign = gc.sign();
  Rng gs(c.seed, kGonioSlip);
  double slip_t = gs.uniform(0.2, 0.8) * m.duration_s;
  if (!m.moving.empty()) {
    const auto& iv = m.moving[static_cast<std::size_t>(gs.uniform() * static_cast<double>(m.moving.size()))];
    slip_t = iv.t0_s + gs.uniform(0.2, 0.8) * (iv.t1_s - iv.t0_s);
  }
  const double slip = gs.sign() * c.gonio_slip_deg;

  Trial out;
  out.thigh_previous_day_null_dps = err[kThigh].previous_day_null_dps;
  out.shank_previous_day_null_dps = err[kShank].previous_day_null_dps;
  out.thigh_null_at_start_dps = err[kThigh].null_dps;
  out.shank_null_at_start_dps = err[kShank].null_dps;
  out.rows.reserve(n);
  const double dt = 1.0 / c.rate_hz;
  for (std::size_t k = 0; k < n; ++k) {
    const double tk = t[k];
    const ChainKinematics ck = evaluate(m, c.body, tk);
    Row r{};
    r.t_s = tk;
    double sensor[2][3];
    for (std::uint32_t s = 0; s < 2; ++s) {
      const SegmentKinematics& sk = s == kThigh ? ck.thigh : ck.shank;
      const ClusterErrors& e = err[s];
      // In-plane misalignment: the cluster's axes are the segment's turned by δ about z.
      const double cd = std::cos(e.misalign_rad), sd = std::sin(e.misalign_rad);
      const double fx = cd * sk.fx_g + sd * sk.fy_g, fy = -sd * sk.fx_g + cd * sk.fy_g;
      const double nax = acc_noise[s].normal(), nay = acc_noise[s].normal();
      double ax = e.ax_scale * fx + e.ax_offset_g + c.accel_noise_g * nax + art[s].at(0, tk);
      double ay = e.ay_scale * fy + e.ay_offset_g + c.accel_noise_g * nay + art[s].at(1, tk);
      ax = quantise(clip(ax, c.accel_range_g), c.accel_range_g, c.accel_adc_bits);
      ay = quantise(clip(ay, c.accel_range_g), c.accel_range_g, c.accel_adc_bits);
      // Gyro null: today's null + thermal warm-up ramp + random walk (advanced per nominal sample).
      if (k > 0) rw[s] += c.gyro_rw_dps_per_sqrt_s * std::sqrt(dt) * gyro_rw[s].normal();
      const double null = e.null_dps + e.thermal_dps * (1.0 - std::exp(-tk / c.gyro_thermal_tau_s)) + rw[s];
      double gz = e.gyro_scale * sk.rate_rps * kRad2Deg + null + c.gyro_noise_dps * gyro_noise[s].normal() +
                  art[s].at(2, tk);
      gz = quantise(clip(gz, c.gyro_range_dps), c.gyro_range_dps, c.gyro_adc_bits);
      sensor[s][0] = ax;
      sensor[s][1] = ay;
      sensor[s][2] = gz;
    }
    r.thigh_ax_g = sensor[kThigh][0];
    r.thigh_ay_g = sensor[kThigh][1];
    r.thigh_gz_dps = sensor[kThigh][2];
    r.shank_ax_g = sensor[kShank][0];
    r.shank_ay_g = sensor[kShank][1];
    r.shank_gz_dps = sensor[kShank][2];
    r.true_thigh_tilt_deg = ck.thigh.tilt_rad * kRad2Deg;
    r.true_shank_tilt_deg = ck.shank.tilt_rad * kRad2Deg;
    r.true_knee_deg = (ck.shank.tilt_rad - ck.thigh.tilt_rad) * kRad2Deg;
    r.true_knee_vel_dps = (ck.shank.rate_rps - ck.thigh.rate_rps) * kRad2Deg;
    const double knee = r.true_knee_deg;
    const double gnoise = gn.normal();
    r.ref_knee_deg = knee + nl_sign * c.gonio_nonlinearity_deg * std::sin(kPi * knee / 90.0) +
                     ct_sign * c.gonio_crosstalk_deg * (knee / 90.0) * std::cos(2.0 * kPi * ct_hz * tk + ct_ph) +
                     c.gonio_noise_deg * gnoise + slip * smoothstep5((tk - slip_t) / 0.2);
    r.fes = fes_envelope(m.fes_on, tk) > 0.0 ? 1 : 0;
    if (keep[k] && static_cast<double>(k) >= c.start_s * c.rate_hz - 1e-9) out.rows.push_back(r);
  }
  if (out.rows.empty()) {
    throw std::invalid_argument(fmt::format("--start-s = {} is out of range: below the trial's duration, {} s",
                                            c.start_s, m.duration_s));
  }
  return out;
}

// --- output ------------------------------------------------------------------------------------

std::string trial_csv(const Trial& tr) {
  fmt::memory_buffer b;
  fmt::format_to(std::back_inserter(b),
                 "t_s,thigh_ax_g,thigh_ay_g,thigh_gz_dps,shank_ax_g,shank_ay_g,shank_gz_dps,ref_knee_deg,fes,"
                 "true_knee_deg,true_knee_vel_dps,true_thigh_tilt_deg,true_shank_tilt_deg\n");
  for (const Row& r : tr.rows) {
    fmt::format_to(std::back_inserter(b), "{:.6f},{:.6f},{:.6f},{:.4f},{:.6f},{:.6f},{:.4f},{:.4f},{},{:.5f},{:.4f},{:.5f},{:.5f}\n",
                   r.t_s, r.thigh_ax_g, r.thigh_ay_g, r.thigh_gz_dps, r.shank_ax_g, r.shank_ay_g, r.shank_gz_dps,
                   r.ref_knee_deg, r.fes, r.true_knee_deg, r.true_knee_vel_dps, r.true_thigh_tilt_deg,
                   r.true_shank_tilt_deg);
  }
  return fmt::to_string(b);
}

std::string nulls_csv(const Trial& tr) {
  return fmt::format("segment,previous_day_null_dps\nthigh,{:.4f}\nshank,{:.4f}\n", tr.thigh_previous_day_null_dps,
                     tr.shank_previous_day_null_dps);
}

}  // namespace gyrogonio::sim
