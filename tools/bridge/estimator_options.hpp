#pragma once
/// @file estimator_options.hpp
/// The estimator options of `bridge` (method and parameters). A minimal set, named as in
/// `gyrogonio estimate`, until the CLI's own option set can be shared.
#include "gyrogonio/registry.hpp"

#include <gyrogonio/methods.hpp>

#include <CLI/CLI.hpp>

#include <exception>
#include <string>

namespace gyrogonio::bridge {

struct EstimatorOptions {
  std::string method{"F"};
  double rate_hz{100.0};
  double velocity_lowpass_hz{0.0};
  double thigh_previous_null_dps{0.0};
  double shank_previous_null_dps{0.0};
  double gyro_range_dps{0.0};  ///< 0: none
  double accel_range_g{0.0};   ///< 0: none
};

inline void add_estimator_options(CLI::App* app, EstimatorOptions& o) {
  app->add_option("--method", o.method, "Estimator: A..F (Williamson & Andrews 2001, section 3.2) or acc")
      ->capture_default_str();
  app->add_option("--rate-hz", o.rate_hz, "Nominal sample rate of the raw streams (sizes the windows), Hz")
      ->capture_default_str();
  app->add_option("--velocity-lowpass-hz", o.velocity_lowpass_hz,
                  "2nd-order low-pass on the knee velocity, Hz (0: off; the paper's option is 10)")
      ->capture_default_str();
  app->add_option("--thigh-previous-null-dps", o.thigh_previous_null_dps,
                  "Methods A/D: thigh gyro null measured on a previous day, deg/s")
      ->capture_default_str();
  app->add_option("--shank-previous-null-dps", o.shank_previous_null_dps,
                  "Methods A/D: shank gyro null measured on a previous day, deg/s")
      ->capture_default_str();
  app->add_option("--gyro-range-dps", o.gyro_range_dps, "Gyro full scale for saturation flags, deg/s (0: none)")
      ->capture_default_str();
  app->add_option("--accel-range-g", o.accel_range_g, "Accelerometer full scale for saturation flags, g (0: none)")
      ->capture_default_str();
}

/// Builds the estimator; a bad method or parameter is a usage error naming it.
inline AnyKneeEstimator<double> make_estimator(const EstimatorOptions& o) {
  try {
    const Method m = parse_method(o.method);
    KneeParams p;
    p.velocity_lowpass_hz = o.velocity_lowpass_hz;
    p.thigh.previous_null_dps = o.thigh_previous_null_dps;
    p.shank.previous_null_dps = o.shank_previous_null_dps;
    for (SegmentParams* s : {&p.thigh, &p.shank}) {
      if (o.gyro_range_dps > 0) s->gyro_range_dps = o.gyro_range_dps;
      if (o.accel_range_g > 0) s->accel_range_g = o.accel_range_g;
    }
    p.validate(o.rate_hz);
    return AnyKneeEstimator<double>(m, p, o.rate_hz);
  } catch (const std::invalid_argument& e) {
    throw cli::Error{cli::kUsage, e.what()};
  }
}

}  // namespace gyrogonio::bridge
