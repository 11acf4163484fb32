// SPDX-License-Identifier: MIT
#pragma once
/// @file resolve.hpp
/// The one step from options to an estimator: the method, the nominal rate and the options resolve
/// to the estimator's complete configuration, validated (a value out of range is Error{kUsage}, or
/// std::invalid_argument, which run_guarded makes one, naming its option). `estimate`, the 6-axis
/// projections and the bridge build their estimators and their state files from it (`eval` resolves
/// through cli::eval_params, for the library's evaluation); no command copies a parameter by hand.
#include "options/method.hpp"
#include "options/six_axis.hpp"

#include "io/state_json.hpp"

#include <gyrogonio/methods.hpp>
#include <gyrogonio/six_axis_knee.hpp>

#include <optional>

namespace gyrogonio::options {

/// Method, nominal rate and every parameter of one estimator: what make_estimator() builds and what
/// its state file records (docs/state.md), so the two can never disagree.
using EstimatorConfig = io::StateSpec;

/// The configuration of method `m` at `rate_hz` from the options: methods A/D's previous-day nulls
/// from the options, else the trial's sidecar (`thigh_sidecar`, `shank_sidecar`), else 0; the
/// accelerometer low-pass validated for method acc (std::invalid_argument), robust's parameters for
/// robust (Error{kUsage}); each names the parameter.
EstimatorConfig resolve_estimator(const MethodOptions& p, Method m, double rate_hz,
                                  std::optional<double> thigh_sidecar = std::nullopt,
                                  std::optional<double> shank_sidecar = std::nullopt);

/// The estimator of a resolved configuration.
AnyKneeEstimator<double> make_estimator(const EstimatorConfig& c);

/// The SixAxisKneeParams of `-m robust` on a 6-axis file from the options: the inclination constants
/// (six_axis_inclination), --robust-align and its pose, and the stated or identified `axes` (nullptr:
/// identified online).
SixAxisKneeParams six_axis_knee_params(const MethodOptions& p, const HingeChoice* axes);

/// The inclination parameters of a 6-axis run: the options' filter constants, the method
/// parameters' limits (--max-gap-s, --gyro-range-dps, --accel-range-g).
InclinationParams six_axis_inclination(const MethodOptions& p);

}  // namespace gyrogonio::options
