// SPDX-License-Identifier: MIT
#pragma once
// Subcommand registry: each tools/*/cmd_*.cpp registers its setup_x() with a static Registrar,
// so the areas of the tool are built and linked independently into the one `gyrogonio` binary.
#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace gyrogonio::cli {

/// Documented exit codes of every subcommand (README, "Exit codes").
enum ExitCode : int {
  kOk = 0,
  kInternal = 1,   ///< a bug: please report it
  kUsage = 2,      ///< bad command line or parameter out of range
  kInputData = 3,  ///< malformed or unusable input data (file:line:column in the message)
  kIo = 4,         ///< a file could not be read or written
  kInterrupted = 130,
};

/// Thrown by run_x() functions; main() prints "gyrogonio: <message>" and exits with `code`.
struct Error {
  int code;
  std::string message;
};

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
