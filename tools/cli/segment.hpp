// SPDX-License-Identifier: MIT
#pragma once
// `gyrogonio segment` and `gyrogonio eval --segment`: one segment's inclination from a
// single-segment CSV (planar t_s, ax_g, ay_g, gz_dps or 6-axis t_s, ax_g, ay_g, az_g, gx_dps,
// gy_dps, gz_dps), and its RMS against ref_up_x/y/z or ref_tilt_deg.
#include "cli/common.hpp"

#include <gyrogonio/inclination.hpp>

#include <string>
#include <vector>

namespace gyrogonio::cli {

/// What `eval --segment` needs beyond the trials.
struct SegmentEvalOptions {
  std::vector<std::string> trials;
  std::vector<std::string> methods;  ///< empty: inclination,inclination-offline (6-axis) or robust (planar)
  std::string format{"text"};
  std::string output{"-"};
  double sample_rate_hz{0.0};
  InclinationParams incl;
  ReadingOptions reading;  ///< --delimiter, --units-row, --time-unit, --repeated-time (eval's input options)
};

void run_eval_segment(const SegmentEvalOptions& o);

}  // namespace gyrogonio::cli
