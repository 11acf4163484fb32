// SPDX-License-Identifier: MIT
#pragma once
/// @file six_axis.hpp
/// Knee trials from two 6-axis IMUs (docs/six-axis.md) on the command line: the hinge axes (stated
/// with --thigh-hinge-axis/--shank-hinge-axis, or identified over the whole trial, hinge.hpp), the
/// planar trial of each cluster's projection onto its hinge plane (what methods A-F and acc run on),
/// and the 6-axis knee (six_axis_knee.hpp) that -m robust runs on a 6-axis file.
#include "io/trial.hpp"

#include <gyrogonio/hinge.hpp>
#include <gyrogonio/inclination.hpp>
#include <gyrogonio/knee.hpp>
#include "cli/six_axis_stepper.hpp"

#include <gyrogonio/method_table.hpp>

#include <CLI/CLI.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace gyrogonio::cli {

struct MethodOptions;
enum class Convention;

/// Options of a 6-axis knee file (ignored for planar files).
struct SixAxisOptions {
  std::string thigh_hinge_axis;  ///< "X,Y,Z" in the thigh board's axes; empty: identified
  std::string shank_hinge_axis;
  bool hinge_online{false};      ///< -m robust: identify the axes online (causal) instead of over the trial
  InclinationParams incl{};      ///< tau_acc_s, bias_motion_tau_s, output_lead_s from the options; the
                                 ///< limits (gaps, ranges) come from the method parameters
  double align_window_s{1.0};    ///< --robust-align on a 6-axis file: the static pose lasts this long
};

/// Adds --thigh-hinge-axis, --shank-hinge-axis, --hinge-online, --tau-acc-s, --bias-motion-tau-s,
/// --align-window-s and (with `with_lead`) --output-lead-s.
void add_six_axis_options(CLI::App* app, SixAxisOptions& o, bool with_lead = true);

/// The hinge axes a 6-axis trial is read with.
struct HingeChoice {
  std::array<double, 3> thigh{0.0, 0.0, 1.0}, shank{0.0, 0.0, 1.0};
  bool stated{false};
  HingeAxes found{};  ///< when identified
};

/// Stated (Error{kUsage} for a malformed or zero axis, or only one of the two), else identified over
/// the whole trial's gyros (io::InputError when the trial has too little motion for it).
HingeChoice choose_hinge_axes(const io::Trial& t, const SixAxisOptions& o);
/// The stated axes (--thigh-hinge-axis, --shank-hinge-axis), nullopt when neither is given; Error{kUsage}
/// as choose_hinge_axes. What a live stream, with no whole trial to identify them over, can use.
std::optional<HingeChoice> stated_hinge_axes(const SixAxisOptions& o);
/// "hinge axes stated: thigh (x, y, z), shank (x, y, z)" or "... identified over the trial: ...".
std::string describe_hinge(const HingeChoice& h);

/// The trial's planar columns replaced by each cluster's projection onto its hinge plane:
/// ax = f·a, ay = f·b, gz = ω·j (HingePlane; a, b, j right-handed as x, y, z). With `align`, each
/// projection is also turned in its plane so that the mean over the first align_window_s reads the
/// stated pose (shank tilt `align_shank_tilt_deg`, knee `align_knee_deg`): the mounting offset.
void project_to_hinge_planes(io::Trial& t, const HingeChoice& h, bool align, double align_window_s,
                             double align_knee_deg, double align_shank_tilt_deg);

/// The SixAxisKneeParams of `-m robust` on a 6-axis file from the options: the inclination constants
/// (six_axis_inclination), --robust-align and its pose, and the stated or identified `axes` (nullptr:
/// identified online).
SixAxisKneeParams six_axis_knee_params(const MethodOptions& p, const HingeChoice* axes);

/// The inclination parameters of a 6-axis run: the options' filter constants, the method
/// parameters' limits (--max-gap-s, --gyro-range-dps, --accel-range-g).
InclinationParams six_axis_inclination(const MethodOptions& p);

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
  double accel_cutoff_hz{0.0};
  int accel_order{2};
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
