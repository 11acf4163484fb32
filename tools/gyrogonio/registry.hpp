// SPDX-License-Identifier: MIT
#pragma once
// Subcommand registry: each tools/*/cmd_*.cpp registers its setup_x() with a static Registrar,
// so the areas of the tool are built and linked independently into the one `gyrogonio` binary.
#include "options/error.hpp"

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace gyrogonio::cli {

// The exit codes and Error live in the options layer (tools/options/error.hpp), which every area
// stands on; these names keep the areas' spelling `cli::Error{cli::kUsage, ...}`.
using options::Error;
using options::ExitCode;
using options::kInputData;
using options::kInternal;
using options::kInterrupted;
using options::kIo;
using options::kOk;
using options::kUsage;

struct Subcommand {
  int order;                                  ///< position in --help
  std::function<void(CLI::App&)> setup;       ///< adds the subcommand and its callback to the app
};

inline std::vector<Subcommand>& registry() {
  static std::vector<Subcommand> r;
  return r;
}

struct Registrar {
  Registrar(int order, std::function<void(CLI::App&)> setup) {
    registry().push_back({order, std::move(setup)});
  }
};

}  // namespace gyrogonio::cli
