// SPDX-License-Identifier: MIT
#pragma once
/// @file six_axis.hpp
/// The options of a 6-axis knee file or stream (docs/six-axis.md): the stated hinge axes, online
/// identification, the inclination constants; shared by `estimate`, `eval`, `report`, `noise` and
/// `bridge`. What needs a whole trial (identifying the axes, projecting it) is tools/cli/six_axis.hpp.
#include <gyrogonio/hinge.hpp>
#include <gyrogonio/inclination.hpp>

#include <CLI/CLI.hpp>

#include <array>
#include <optional>
#include <string>

namespace gyrogonio::options {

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

/// The stated axes (--thigh-hinge-axis, --shank-hinge-axis), nullopt when neither is given; Error{kUsage}
/// for a malformed or zero axis, or only one of the two. What a live stream, with no whole trial to identify them over, can use.
std::optional<HingeChoice> stated_hinge_axes(const SixAxisOptions& o);

}  // namespace gyrogonio::options
