// SPDX-License-Identifier: MIT
#pragma once
/// @file config.hpp
/// `--config FILE` on every subcommand: an INI/TOML file whose keys are the options' long names,
/// top-level keys shared by every subcommand and `[NAME]` sections for one.
#include <CLI/CLI.hpp>

#include <string>

namespace gyrogonio::options {

/// Adds `--config FILE` to a subcommand: INI/TOML keys are option long names; values given on the
/// command line win. CLI11 reads config files only for the main app, so apply_config() does it.
void add_config_option(CLI::App* app, std::string& path);
void apply_config(CLI::App* app, const std::string& path);

}  // namespace gyrogonio::options
