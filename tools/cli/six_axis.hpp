// SPDX-License-Identifier: MIT
#pragma once
/// @file six_axis.hpp
/// Knee trials from two 6-axis IMUs (docs/six-axis.md) on the command line: the hinge axes (stated
/// with --thigh-hinge-axis/--shank-hinge-axis, or identified over the whole trial, hinge.hpp), the
/// planar trial of each cluster's projection onto its hinge plane (what methods A-F and acc run on),
/// and the 6-axis knee (six_axis_knee.hpp) that -m robust runs on a 6-axis file.
#include "io/trial.hpp"
#include "options/resolve.hpp"
#include "options/six_axis.hpp"

#include <gyrogonio/hinge.hpp>
#include <gyrogonio/inclination.hpp>
#include <gyrogonio/knee.hpp>
#include <gyrogonio/six_axis_stepper.hpp>

#include <gyrogonio/method_table.hpp>

#include <CLI/CLI.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace gyrogonio::cli {

using options::add_six_axis_options;
using options::MethodOptions;
using options::six_axis_inclination;
using options::six_axis_knee_params;
using options::make_estimator;
using options::resolve_estimator;
using options::HingeChoice;
using options::SixAxisOptions;
using options::stated_hinge_axes;

enum class Convention;

/// Stated (Error{kUsage} for a malformed or zero axis, or only one of the two), else identified over
/// the whole trial's gyros (io::InputError when the trial has too little motion for it).
HingeChoice choose_hinge_axes(const io::Trial& t, const SixAxisOptions& o);
/// "hinge axes stated: thigh (x, y, z), shank (x, y, z)" or "... identified over the trial: ...".
std::string describe_hinge(const HingeChoice& h);

/// The trial's planar columns replaced by each cluster's projection onto its hinge plane:
/// ax = f·a, ay = f·b, gz = ω·j (HingePlane; a, b, j right-handed as x, y, z). With `align`, each
/// projection is also turned in its plane so that the mean over the first align_window_s reads the
/// stated pose (shank tilt `align_shank_tilt_deg`, knee `align_knee_deg`): the mounting offset.
void project_to_hinge_planes(io::Trial& t, const HingeChoice& h, bool align, double align_window_s,
                             double align_knee_deg, double align_shank_tilt_deg);

/// -m robust on a 6-axis trial: SixAxisKnee over every sample (SixAxisStepper, restarted at the trial's
/// `restarts`), as KneeOutput rows (tilts in each hinge plane, rates about the axes, null = the
/// inclination bias along the axis). `axes` null: identified online. `final_axes` receives the axes in
/// use at the end.
std::vector<KneeOutput<double>> six_axis_knee_rows(const io::Trial& t, const MethodOptions& p, double rate_hz,
                                                   const HingeChoice* axes, HingeAxes* final_axes = nullptr);

/// Reads a 6-axis trial for eval/report/noise: the hinge axes chosen, the planar columns projected
/// (and aligned with --robust-align). Planar trials are returned as they are.
void prepare_six_axis_trial(io::Trial& t, const MethodOptions& p);

/// `gyrogonio estimate` on a 6-axis trial: -m robust runs the 6-axis knee, the paper's methods and acc the
/// hinge-plane projections; the same output columns as for planar trials.
struct SixAxisEstimate {
  Method method{Method::F};
  const MethodOptions* params{nullptr};
};
/// The rows `estimate` writes for the 6-axis trial `t` (its planar columns are replaced by the
/// projections for methods other than robust) and, in `note`, the line it prints on stderr (the path
/// taken and the hinge axes). The estimators restart at the trial's `restarts` (an .lcmlog's publisher
/// restart, where the live bridge re-initialised). Error{kUsage} / io::InputError as `estimate` reports
/// them. Shared by `estimate` and the Python package's estimate().
/// `rate_hz` (when given) receives the nominal rate used: --sample-rate-hz, else 1 / the trial's median step.
std::vector<KneeOutput<double>> six_axis_estimate_rows(io::Trial& t, const SixAxisEstimate& e, std::string& note,
                                                       double* rate_hz = nullptr);

}  // namespace gyrogonio::cli
