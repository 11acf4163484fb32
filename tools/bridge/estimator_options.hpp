// SPDX-License-Identifier: MIT
#pragma once
/// @file estimator_options.hpp
/// The estimator options of `bridge`: the method and parameter options of `gyrogonio estimate`, from
/// the same options layer (tools/options), so a rig and an offline run are configured with the same
/// words and resolved by the same step (options::resolve_estimator). One difference: a live stream
/// has no "median dt of the trial", so --sample-rate-hz defaults to 100 Hz and must be positive.
#include "options/error.hpp"
#include "options/method.hpp"
#include "options/resolve.hpp"
#include "options/six_axis.hpp"

#include <gyrogonio/methods.hpp>
#include <gyrogonio/six_axis_stepper.hpp>

#include <CLI/CLI.hpp>

#include <fmt/core.h>

#include <optional>
#include <string>

namespace gyrogonio::bridge {

struct EstimatorOptions {
  std::string method{"F"};
  options::MethodOptions params{};  ///< method acc's low-pass in params.accel

  double rate_hz() const noexcept { return params.sample_rate_hz; }
};

inline void add_estimator_options(CLI::App* app, EstimatorOptions& o) {
  o.params.sample_rate_hz = 100.0;
  options::add_method_choice(app, o.method);
  options::add_accel_options(app, o.params.accel, "Method acc: 2nd-order low-pass cut-off, 0 = unfiltered");
  options::add_method_options(app, o.params);
  // 6-axis streams (raw_imu_t): the hinge axes and the inclination constants of `estimate` on a 6-axis file.
  options::add_six_axis_options(app, o.params.six);
  if (auto* r = app->get_option_no_throw("--sample-rate-hz"))
    r->description("Nominal rate of the raw streams, Hz: sizes the windows and the pairing tolerances "
                   "(dt itself is per sample); 0: measured from the first 100 sample intervals (STATUS2 "
                   "warns when the measured rate differs by more than 10 %)");
}

/// The streams' nominal rate, checked: Error{kUsage} when out of range.
inline double checked_rate_hz(const EstimatorOptions& o) {
  const double rate = o.rate_hz();
  if (!(rate > 0.0 && rate <= 1e6))
    throw options::Error{options::kUsage,
                         fmt::format("--sample-rate-hz {} is out of range: the bridge needs the streams' nominal rate, "
                                     "0 < rate <= 1e6 (or 0: measure it)", rate)};
  return rate;
}

/// The method, its rate and its parameters (what the estimator is built with and what its state file
/// records, bridge --state); a bad method or parameter is a usage error naming it.
inline options::EstimatorConfig estimator_config(const EstimatorOptions& o) {
  const double rate = checked_rate_hz(o);
  return options::resolve_estimator(o.params, options::parse_methods({o.method}).front(), rate);
}

/// Builds the planar estimator.
inline AnyKneeEstimator<double> make_estimator(const EstimatorOptions& o) {
  return options::make_estimator(estimator_config(o));
}

/// The estimator of a 6-axis stream (raw_imu_t): what `estimate` runs on a 6-axis file, one sample at a
/// time (SixAxisStepper). -m robust: the 6-axis knee, hinge axes stated or identified online (a live
/// stream has no whole trial to identify them over: as `estimate --hinge-online`). Other methods: on the
/// projections onto the stated hinge planes (--thigh-hinge-axis and --shank-hinge-axis needed; no
/// --robust-align, which `estimate` applies over the start of a whole trial). Usage errors name the option.
inline SixAxisStepper make_six_axis_estimator(const EstimatorOptions& o) {
  const double rate = checked_rate_hz(o);
  const Method m = options::parse_methods({o.method}).front();
  const std::optional<options::HingeChoice> axes = options::stated_hinge_axes(o.params.six);
  // Parameters out of range throw std::invalid_argument: a usage error (run_guarded).
  if (m == Method::Robust) return SixAxisStepper(options::six_axis_knee_params(o.params, axes ? &*axes : nullptr), rate);
  using options::Error;
  using options::kUsage;
  if (o.params.six.hinge_online)
    throw Error{kUsage, "--hinge-online is for -m robust on a 6-axis stream (methods A-F and acc need the "
                        "axes first: --thigh-hinge-axis and --shank-hinge-axis)"};
  if (!axes)
    throw Error{kUsage, fmt::format("method {} on a 6-axis stream needs --thigh-hinge-axis and "
                                    "--shank-hinge-axis (a live stream has no whole trial to identify "
                                    "them over; -m robust identifies them online)", method_name(m))};
  if (o.params.robust.align_at_start)
    throw Error{kUsage, "--robust-align on a 6-axis stream is for -m robust (methods A-F align over the "
                        "start of a whole trial, which a live stream does not have)"};
  return SixAxisStepper(make_estimator(o), axes->thigh, axes->shank);
}

}  // namespace gyrogonio::bridge
