// SPDX-License-Identifier: MIT
#pragma once
/// @file guard.hpp
/// What every command does before it writes: refuse an output that is one of its inputs (or two
/// outputs that are one file; io/guard.hpp compares devices and inodes), and how it warns.
#include "io/guard.hpp"

#include "options/input.hpp"

#include <functional>
#include <string>
#include <vector>

namespace gyrogonio::options {

/// Fills an io::FileGuard with every file the command reads and writes, then refuses
/// (std::invalid_argument: exit 2 under run_guarded) an output that is one of the inputs, or two outputs
/// that are one file (io/guard.hpp).
void apply_guard(const std::function<void(io::FileGuard&)>& fill);
/// Registers trials (after expand_inputs) and their `.nulls.csv` sidecars as inputs.
void guard_trials(io::FileGuard& g, const std::vector<std::string>& paths);
/// Registers --calibration and --config as inputs.
void guard_common(io::FileGuard& g, const InputOptions& in, const std::string& config);

/// Prints "gyrogonio: warning: ..." lines to stderr.
void warn(const std::string& message);

}  // namespace gyrogonio::options
