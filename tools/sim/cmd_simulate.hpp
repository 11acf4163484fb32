// SPDX-License-Identifier: MIT
#pragma once
// `gyrogonio simulate`, exposed so that tests can drive the subcommand in-process.
#include <CLI/CLI.hpp>

namespace gyrogonio::cli {

/// Adds the `simulate` subcommand, its options and its callback to `app`.
void setup_simulate(CLI::App& app);

}  // namespace gyrogonio::cli
