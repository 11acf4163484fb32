// SPDX-License-Identifier: MIT
#include "options/resolve.hpp"


namespace gyrogonio::options {

EstimatorConfig resolve_estimator(const MethodOptions& p, Method m, double rate_hz, std::optional<double> thigh_sidecar,
                                  std::optional<double> shank_sidecar) {
  EstimatorConfig c;
  c.method = m;
  c.sample_rate_hz = rate_hz;
  c.knee = p.knee_params(thigh_sidecar, shank_sidecar, rate_hz);
  c.accel = p.accel;
  if (m == Method::Acc) p.accel.validate(rate_hz);  // std::invalid_argument: a usage error (run_guarded)
  if (m == Method::Robust) c.robust = p.robust_params(rate_hz);
  return c;
}

AnyKneeEstimator<double> make_estimator(const EstimatorConfig& c) {
  return AnyKneeEstimator<double>(c.method, c.knee, c.sample_rate_hz, c.accel, c.robust);
}

InclinationParams six_axis_inclination(const MethodOptions& p) {
  InclinationParams q = p.six.incl;
  q.max_gap_s = p.seg.max_gap_s;
  q.gyro_range_dps = p.seg.gyro_range_dps;
  q.accel_range_g = p.seg.accel_range_g;
  return q;
}

SixAxisKneeParams six_axis_knee_params(const MethodOptions& p, const HingeChoice* axes) {
  SixAxisKneeParams kp;
  kp.thigh = kp.shank = six_axis_inclination(p);
  if (axes) {
    kp.thigh_hinge_axis = axes->thigh;
    kp.shank_hinge_axis = axes->shank;
  }
  kp.align_at_start = p.robust.align_at_start;
  kp.align_knee_deg = p.robust.align_knee_deg;
  kp.align_window_s = p.six.align_window_s;
  return kp;
}

}  // namespace gyrogonio::options
