// SPDX-License-Identifier: MIT
#include "options/guard.hpp"

#include "io/trial.hpp"

#include <fmt/format.h>

namespace gyrogonio::options {

void warn(const std::string& message) { fmt::print(stderr, "gyrogonio: warning: {}\n", message); }

void apply_guard(const std::function<void(io::FileGuard&)>& fill) {
  io::FileGuard g;
  fill(g);
  g.check();  // std::invalid_argument: a usage error (run_guarded)
}

void guard_trials(io::FileGuard& g, const std::vector<std::string>& paths) {
  for (const auto& p : paths) {
    g.input(p, "the input trial");
    if (p != "-") g.input(io::sidecar_nulls_path(p), "the sidecar of " + p);
  }
}

void guard_common(io::FileGuard& g, const InputOptions& in, const std::string& config) {
  g.input(in.calibration, "--calibration");
  g.input(config, "--config");
}

}  // namespace gyrogonio::options
