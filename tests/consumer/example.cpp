// Knee angle with method F (auto-nulling + auto-resetting, Williamson & Andrews 2001).
// Thigh still, shank swinging; in a real program the samples come from your sensors.
#include <gyrogonio/gyrogonio.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>

int main() {
  constexpr double rate_hz = 100.0;
  gyrogonio::KneeParams params;  // the paper's defaults (4th-order 2.5 Hz accel filter, ...)
  gyrogonio::MethodF<double> knee(params, rate_hz);

  constexpr double deg = std::numbers::pi / 180.0;
  for (int k = 0; k < 1000; ++k) {
    const double t_s = k / rate_hz;
    // Tilt in degrees and rate in deg/s of each segment (conventions.md: ax = cos, ay = -sin).
    const double thigh_deg = 5.0;
    const double swing = t_s < 2.0 ? 0.0 : 2.0 * std::numbers::pi * 0.25 * (t_s - 2.0);
    const double shank_deg = 5.0 + 30.0 * (1.0 - std::cos(swing));
    const double shank_dps = t_s < 2.0 ? 0.0 : 30.0 * std::sin(swing) * 2.0 * std::numbers::pi * 0.25;
    const gyrogonio::ClusterSample<double> thigh{std::cos(thigh_deg * deg), -std::sin(thigh_deg * deg),
                                                 0.4};  // a gyro offset of 0.4 deg/s, nulled at rest
    const gyrogonio::ClusterSample<double> shank{std::cos(shank_deg * deg), -std::sin(shank_deg * deg),
                                                 shank_dps - 0.3};
    const auto out = knee.update(t_s, thigh, shank);
    if (k % 50 == 0) std::printf("t_s=%.2f knee_deg=%.2f true=%.2f\n", t_s, out.knee_deg, shank_deg - thigh_deg);
  }
}
