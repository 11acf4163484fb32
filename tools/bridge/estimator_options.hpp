// SPDX-License-Identifier: MIT
#pragma once
/// @file estimator_options.hpp
/// The estimator options of `bridge`: the method and parameter options of `gyrogonio estimate`
/// (tools/cli/common.hpp), so a rig and an offline run are configured with the same words. One
/// difference: a live stream has no "median dt of the trial", so --sample-rate-hz defaults to
/// 100 Hz and must be positive.
#include "cli/common.hpp"
#include "cli/six_axis.hpp"
#include "gyrogonio/registry.hpp"
#include "io/state_json.hpp"

#include <gyrogonio/accel_only.hpp>
#include <gyrogonio/methods.hpp>

#include <CLI/CLI.hpp>

#include <fmt/core.h>

#include <optional>
#include <stdexcept>
#include <string>

namespace gyrogonio::bridge {

struct EstimatorOptions {
  std::string method{"F"};
  double accel_cutoff_hz{0.0};
  int accel_order{2};
  cli::MethodOptions params{};

  double rate_hz() const noexcept { return params.sample_rate_hz; }
};

inline void add_estimator_options(CLI::App* app, EstimatorOptions& o) {
  o.params.sample_rate_hz = 100.0;
  app->add_option("-m,--method", o.method, "One of " + method_choices("|") + ". " + cli::method_help())
      ->capture_default_str();
  app->add_option("--accel-cutoff-hz", o.accel_cutoff_hz, "Method acc: 2nd-order low-pass cut-off, 0 = unfiltered")
      ->capture_default_str();
  app->add_option("--accel-order", o.accel_order, "Method acc: Butterworth order")->capture_default_str();
  cli::add_method_options(app, o.params);
  // 6-axis streams (raw_imu_t): the hinge axes and the inclination constants of `estimate` on a 6-axis file.
  cli::add_six_axis_options(app, o.params.six);
  if (auto* r = app->get_option_no_throw("--sample-rate-hz"))
    r->description("Nominal rate of the raw streams, Hz: sizes the windows and the pairing tolerances "
                   "(dt itself is per sample); 0: measured from the first 100 sample intervals (STATUS2 "
                   "warns when the measured rate differs by more than 10 %)");
}

/// Builds the estimator; a bad method or parameter is a usage error naming it.
inline AnyKneeEstimator<double> make_estimator(const EstimatorOptions& o) {
  const double rate = o.rate_hz();
  if (!(rate > 0.0 && rate <= 1e6))
    throw cli::Error{cli::kUsage, fmt::format("--sample-rate-hz {} is out of range: the bridge needs the "
                                              "streams' nominal rate, 0 < rate <= 1e6 (or 0: measure it)", rate)};
  const Method m = cli::parse_methods({o.method}).front();
  const KneeParams kp = o.params.knee_params(std::nullopt, std::nullopt, rate);
  const AccelOnlyParams acc{o.accel_cutoff_hz, o.accel_order};
  try {
    if (m == Method::Acc) acc.validate(rate);
    const RobustParams rp = m == Method::Robust ? o.params.robust_params(rate) : RobustParams{};
    return AnyKneeEstimator<double>(m, kp, rate, acc, rp);
  } catch (const std::invalid_argument& e) {
    throw cli::Error{cli::kUsage, e.what()};
  }
}

/// The estimator of a 6-axis stream (raw_imu_t): what `estimate` runs on a 6-axis file, one sample at a
/// time (cli::SixAxisStepper). -m robust: the 6-axis knee, hinge axes stated or identified online (a live
/// stream has no whole trial to identify them over: as `estimate --hinge-online`). Other methods: on the
/// projections onto the stated hinge planes (--thigh-hinge-axis and --shank-hinge-axis needed; no
/// --robust-align, which `estimate` applies over the start of a whole trial). Usage errors name the option.
inline cli::SixAxisStepper make_six_axis_estimator(const EstimatorOptions& o) {
  const double rate = o.rate_hz();
  if (!(rate > 0.0 && rate <= 1e6))
    throw cli::Error{cli::kUsage, fmt::format("--sample-rate-hz {} is out of range: the bridge needs the "
                                              "streams' nominal rate, 0 < rate <= 1e6 (or 0: measure it)", rate)};
  const Method m = cli::parse_methods({o.method}).front();
  const std::optional<cli::HingeChoice> axes = cli::stated_hinge_axes(o.params.six);
  if (m == Method::Robust) {
    try {
      return cli::SixAxisStepper(cli::six_axis_knee_params(o.params, axes ? &*axes : nullptr), rate);
    } catch (const std::invalid_argument& e) {
      throw cli::Error{cli::kUsage, e.what()};
    }
  }
  if (o.params.six.hinge_online)
    throw cli::Error{cli::kUsage, "--hinge-online is for -m robust on a 6-axis stream (methods A-F and acc need the "
                                  "axes first: --thigh-hinge-axis and --shank-hinge-axis)"};
  if (!axes)
    throw cli::Error{cli::kUsage, fmt::format("method {} on a 6-axis stream needs --thigh-hinge-axis and "
                                              "--shank-hinge-axis (a live stream has no whole trial to identify "
                                              "them over; -m robust identifies them online)", method_name(m))};
  if (o.params.robust.align_at_start)
    throw cli::Error{cli::kUsage, "--robust-align on a 6-axis stream is for -m robust (methods A-F align over the "
                                  "start of a whole trial, which a live stream does not have)"};
  return cli::SixAxisStepper(make_estimator(o), axes->thigh, axes->shank);
}

/// What make_estimator(o) builds the estimator with, for its state file (bridge --state).
inline io::StateSpec estimator_spec(const EstimatorOptions& o) {
  const double rate = o.rate_hz();
  const Method m = cli::parse_methods({o.method}).front();
  io::StateSpec s;
  s.method = m;
  s.sample_rate_hz = rate;
  s.knee = o.params.knee_params(std::nullopt, std::nullopt, rate);
  s.accel = AccelOnlyParams{o.accel_cutoff_hz, o.accel_order};
  if (m == Method::Robust) s.robust = o.params.robust_params(rate);
  return s;
}

}  // namespace gyrogonio::bridge
