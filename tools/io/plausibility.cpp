// SPDX-License-Identifier: MIT
#include "io/plausibility.hpp"

#include <gyrogonio/tilt.hpp>

#include <fmt/format.h>

#include <cmath>

namespace gyrogonio::io {

namespace {
constexpr const char* kNames[2] = {"thigh", "shank"};
constexpr const char* kAxesOption[2] = {"--thigh-axes", "--shank-axes"};
constexpr double kDegPerRadValue = 180.0 / 3.14159265358979323846;

double tilt_deg(double ax, double ay) noexcept { return std::atan2(-ay, ax) * kDegPerRadValue; }
}  // namespace

void PlausibilityCheck::add_segment(Segment& s, const ClusterSample<double>& c, double dt, double alpha,
                                    bool in_window) noexcept {
  if (!std::isfinite(c.ax_g) || !std::isfinite(c.ay_g) || !std::isfinite(c.gz_dps)) return;
  if (in_window) {
    ++s.n;
    s.sum_norm += std::hypot(c.ax_g, c.ay_g);
    s.sum_ax += c.ax_g;
    s.sum_ay += c.ay_g;
    s.sum_ax2 += c.ax_g * c.ax_g;
    s.sum_ay2 += c.ay_g * c.ay_g;
    s.sum_gz += c.gz_dps;
  }
  double tilt = tilt_deg(c.ax_g, c.ay_g);
  const double norm = std::hypot(c.ax_g, c.ay_g);
  if (!s.started) {
    s.started = true;
    s.first_tilt = s.last_tilt = s.lp_tilt = tilt;
    s.lp_norm = norm;
    return;
  }
  // Unwrapped, so that a turn through ±180° is a change of a few degrees, not of 360.
  tilt = s.last_tilt + std::remainder(tilt - s.last_tilt, 360.0);
  s.last_tilt = tilt;
  s.integral += c.gz_dps * dt;
  s.elapsed += dt;
  s.lp_integral += alpha * (s.integral - s.lp_integral);
  s.lp_elapsed += alpha * (s.elapsed - s.lp_elapsed);
  s.lp_tilt += alpha * (tilt - s.lp_tilt);
  s.lp_dev2 += alpha * ((tilt - s.lp_tilt) * (tilt - s.lp_tilt) - s.lp_dev2);
  s.lp_norm += alpha * (norm - s.lp_norm);
  const bool still = s.lp_dev2 < kStillTiltDeg * kStillTiltDeg && std::abs(s.lp_norm - 1.0) < 0.1;
  const double change = std::abs(s.lp_tilt - s.first_tilt);
  if (still && change > s.best_change) {
    s.best_change = change;
    s.best_lp_integral = s.lp_integral;
    s.best_lp_elapsed = s.lp_elapsed;
    s.best_lp_tilt = s.lp_tilt;
    s.best_t = last_t_;
  }
}

void PlausibilityCheck::add(double t_s, const ClusterSample<double>& thigh, const ClusterSample<double>& shank) noexcept {
  if (!std::isfinite(t_s)) return;
  double dt = 0.0;
  if (!any_) {
    any_ = true;
    t0_ = t_s;
  } else {
    dt = t_s - last_t_;
    if (!(dt > 0.0)) return;
    if (steps_ < 1000) {
      ++steps_;
      sum_dt_ += dt;
    }
  }
  last_t_ = t_s;
  if (t_s - t0_ > kHorizonS) return;
  const bool in_window = t_s - t0_ <= kStartWindowS;
  const double alpha = dt > 0.0 ? 1.0 - std::exp(-dt / kSmoothS) : 0.0;
  add_segment(seg_[0], thigh, dt, alpha, in_window);
  add_segment(seg_[1], shank, dt, alpha, in_window);
}

std::vector<std::string> PlausibilityCheck::findings(const std::string& what) const {
  std::vector<std::string> out;
  for (auto& f : findings_by_kind(what)) out.push_back(std::move(f.text));
  return out;
}

std::vector<PlausibilityCheck::Finding> PlausibilityCheck::findings_by_kind(const std::string& what) const {
  std::vector<Finding> out;
  if (!any_) return out;
  if (steps_ > 0) {
    const double rate = static_cast<double>(steps_) / sum_dt_;
    if (rate < kLowRateHz) {
      out.push_back({Kind::kSampleRate, fmt::format(
          "{}: the time column gives {:.4g} samples/s, not a rate a knee sensor records at: in milliseconds? "
          "--time-unit ms reads it as {:.4g} Hz{}",
          what, rate, rate * 1e3, rate < 0.1 ? fmt::format(", --time-unit us as {:.4g} Hz", rate * 1e6) : "")});
    }
  }
  constexpr std::size_t kMinSamples = 5;
  // Accelerometer magnitude at the start.
  {
    std::string norms;
    double worst = 1.0;
    for (int k = 0; k < 2; ++k) {
      const Segment& s = seg_[static_cast<std::size_t>(k)];
      if (s.n < kMinSamples) continue;
      const double m = s.sum_norm / static_cast<double>(s.n);
      if (m < kAccelNormLowG || m > kAccelNormHighG) {
        norms += fmt::format("{}{} {:.3g} g", norms.empty() ? "" : ", ", kNames[k], m);
        if (std::abs(std::log(m)) > std::abs(std::log(worst))) worst = m;
      }
    }
    if (!norms.empty()) {
      const double g = kStandardGravity_mps2;
      std::string hint = "check --accel-unit and --calibration";
      if (worst > kAccelNormLowG * g && worst < kAccelNormHighG * g) {
        hint = "m/s^2 read as g? --accel-unit mps2";
      } else if (worst > kAccelNormLowG / g && worst < kAccelNormHighG / g) {
        hint = "g read as m/s^2? --accel-unit g";
      }
      out.push_back({Kind::kAccelMagnitude,
                     fmt::format("{}: the accelerometer magnitude over the first {} s is {} (at rest it is 1 g): {}",
                                 what, kStartWindowS, norms, hint)});
    }
  }
  // Gyro against accelerometer: size and sign; a large rate while still.
  {
    std::string found;
    for (int k = 0; k < 2; ++k) {
      const Segment& s = seg_[static_cast<std::size_t>(k)];
      if (s.n < kMinSamples) continue;
      const double n = static_cast<double>(s.n);
      const double null = s.sum_gz / n;
      const double sd = std::sqrt(std::max(0.0, s.sum_ax2 / n - (s.sum_ax / n) * (s.sum_ax / n)) +
                                  std::max(0.0, s.sum_ay2 / n - (s.sum_ay / n) * (s.sum_ay / n)));
      if (sd < kStillAccelSdG && std::abs(null) > kRestRateDps) {
        found += fmt::format("{}{} reads {:.4g} deg/s while its accelerometer is still (deg/s read as rad/s? "
                             "--gyro-unit dps)", found.empty() ? "" : "; ", kNames[k], null);
        continue;
      }
      if (s.best_change < kMinTiltChangeDeg || sd >= kStillAccelSdG) continue;
      const double gyro = s.best_lp_integral - null * s.best_lp_elapsed;
      const double start_tilt = s.first_tilt + std::remainder(tilt_deg(s.sum_ax / n, s.sum_ay / n) - s.first_tilt, 360.0);
      const double acc = s.best_lp_tilt - start_tilt;
      const double ratio = gyro / acc;
      std::string hint;
      if (std::abs(ratio) < 0.15) hint = "rad/s read as deg/s? --gyro-unit rads";
      else if (std::abs(ratio) > 7.0) hint = "deg/s read as rad/s? --gyro-unit dps";
      else if (ratio < -0.5 && ratio > -2.0) hint = fmt::format("a flipped z axis? {} with z=-gz", kAxesOption[k]);
      else if (ratio < 0.5 || ratio > 2.0) hint = "check --gyro-unit and the axis maps";
      if (hint.empty()) continue;
      found += fmt::format("{}{}: the gyro turns {:.3g} deg where the accelerometer tilt changes {:.3g} deg "
                           "(by t = {:.4g} s; ratio {:.3g}, expected 1): {}",
                           found.empty() ? "" : "; ", kNames[k], gyro, acc, s.best_t, ratio, hint);
    }
    if (!found.empty()) out.push_back({Kind::kGyro, fmt::format("{}: gyro implausible for its unit or axes: {}", what, found)});
  }
  // Tilt at rest at the start.
  {
    std::string found;
    for (int k = 0; k < 2; ++k) {
      const Segment& s = seg_[static_cast<std::size_t>(k)];
      if (s.n < kMinSamples) continue;
      const double n = static_cast<double>(s.n);
      const double sd = std::sqrt(std::max(0.0, s.sum_ax2 / n - (s.sum_ax / n) * (s.sum_ax / n)) +
                                  std::max(0.0, s.sum_ay2 / n - (s.sum_ay / n) * (s.sum_ay / n)));
      if (sd >= kStillAccelSdG) continue;
      const double tilt = tilt_deg(s.sum_ax / n, s.sum_ay / n);
      const auto& range = k == 0 ? kThighTiltDeg : kShankTiltDeg;
      if (tilt >= range[0] && tilt <= range[1]) continue;
      found += fmt::format("{}{} {:.1f} deg (a {} at rest standing or sitting: {:g} to {:g} deg; {} or "
                           "--{}-tilt-offset-deg)",
                           found.empty() ? "" : "; ", kNames[k], tilt, kNames[k], range[0], range[1], kAxesOption[k],
                           kNames[k]);
    }
    if (!found.empty()) {
      out.push_back({Kind::kRestTilt,
                     fmt::format("{}: segment tilt at rest over the first {} s implausible: {}; a board mounted "
                                 "turned by 90 deg reads its x axis as y (e.g. x=ay,y=-ax,z=gz)",
                                 what, kStartWindowS, found)});
    }
  }
  return out;
}

}  // namespace gyrogonio::io
