// SPDX-License-Identifier: MIT
#include "options/six_axis.hpp"

#include "options/error.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

namespace gyrogonio::options {

namespace {

constexpr const char* kGroup = "6-axis knee files (docs/six-axis.md)";

std::array<double, 3> parse_axis(const std::string& text, const char* flag) {
  const std::string bad =
      fmt::format("{} '{}': expected X,Y,Z, three finite numbers (the axis in the board's axes)", flag, text);
  std::array<double, 3> v{};
  std::size_t at = 0;
  for (std::size_t k = 0; k < 3; ++k) {
    const std::size_t comma = text.find(',', at);
    if ((k < 2) == (comma == std::string::npos)) throw Error{kUsage, bad};
    std::string item = text.substr(at, k < 2 ? comma - at : std::string::npos);
    while (!item.empty() && item.front() == ' ') item.erase(item.begin());
    while (!item.empty() && item.back() == ' ') item.pop_back();
    const auto r = std::from_chars(item.data(), item.data() + item.size(), v[k]);
    if (item.empty() || r.ec != std::errc() || r.ptr != item.data() + item.size() || !std::isfinite(v[k])) {
      throw Error{kUsage, bad};
    }
    at = comma + 1;
  }
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (!(n > 1e-9)) throw Error{kUsage, fmt::format("{} '{}': the axis must have a length > 0", flag, text)};
  return {v[0] / n, v[1] / n, v[2] / n};
}

}  // namespace

void add_six_axis_options(CLI::App* app, SixAxisOptions& o, bool with_lead) {
  app->add_option("--thigh-hinge-axis", o.thigh_hinge_axis,
                  "6-axis files: the knee's hinge axis in the thigh board's axes, X,Y,Z (any length); with "
                  "--shank-hinge-axis, instead of identifying both from the gyros")
      ->group(kGroup)->type_name("X,Y,Z");
  app->add_option("--shank-hinge-axis", o.shank_hinge_axis, "As --thigh-hinge-axis, in the shank board's axes")
      ->group(kGroup)->type_name("X,Y,Z");
  app->add_flag("--hinge-online", o.hinge_online,
                "6-axis files, -m robust: identify the hinge axes online, causally (as on a live rig; output "
                "kUncertain until found) instead of over the whole trial")
      ->group(kGroup);
  app->add_option("--tau-acc-s", o.incl.tau_acc_s, "6-axis files: inertial-frame accelerometer low-pass time constant")
      ->capture_default_str()->group(kGroup);
  app->add_option("--bias-motion-tau-s", o.incl.bias_motion_tau_s,
                  "6-axis files: gyro bias from the correction in motion; 0 = off")
      ->capture_default_str()->group(kGroup);
  if (with_lead) {
    app->add_option("--output-lead-s", o.incl.output_lead_s,
                    "6-axis files: carry each segment's inclination this far ahead (the sensor's delay)")
        ->capture_default_str()->group(kGroup);
  }
  app->add_option("--align-window-s", o.align_window_s,
                  "6-axis files with --robust-align: the static pose at the start lasts this long")
      ->capture_default_str()->group(kGroup);
}

std::optional<HingeChoice> stated_hinge_axes(const SixAxisOptions& o) {
  if (o.thigh_hinge_axis.empty() != o.shank_hinge_axis.empty()) {
    throw Error{kUsage, "--thigh-hinge-axis and --shank-hinge-axis are given together (or neither: identified)"};
  }
  if (o.thigh_hinge_axis.empty()) return std::nullopt;
  HingeChoice h;
  h.thigh = parse_axis(o.thigh_hinge_axis, "--thigh-hinge-axis");
  h.shank = parse_axis(o.shank_hinge_axis, "--shank-hinge-axis");
  h.stated = true;
  return h;
}

}  // namespace gyrogonio::options
