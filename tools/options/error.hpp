// SPDX-License-Identifier: MIT
#pragma once
/// @file error.hpp
/// The exit codes every subcommand documents (README, "Exit codes"), the one exception that
/// carries them out of every area of the tool (cli, bridge, sim), and run_guarded(), which maps
/// the I/O layer's and the library's exceptions onto it.
#include <functional>
#include <string>

namespace gyrogonio::options {

enum ExitCode : int {
  kOk = 0,
  kInternal = 1,   ///< a bug: please report it
  kUsage = 2,      ///< bad command line or parameter out of range
  kInputData = 3,  ///< malformed or unusable input data (file:line:column in the message)
  kIo = 4,         ///< a file could not be read or written
  kInterrupted = 130,
};

/// Thrown by every run_x() function; main() prints "gyrogonio: <message>" and exits with `code`.
struct Error {
  int code;
  std::string message;
};

/// Runs `fn`, mapping the I/O layer's and the library's exceptions onto Error with exit codes:
/// io::InputError → 3, io::IoError → 4, std::invalid_argument (a parameter out of range: the
/// library's validate() and parsers name it) → 2. Also installs the signal handlers that remove
/// temporaries (io::install_cleanup_handlers: SIGINT/SIGTERM exit 130).
void run_guarded(const std::function<void()>& fn);

}  // namespace gyrogonio::options
