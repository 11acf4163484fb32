// SPDX-License-Identifier: MIT
#pragma once
/// @file guard.hpp
/// No command writes over any of its inputs: every file a command reads is registered as an input,
/// every file it writes as an output, and check() refuses, before anything is written, an output
/// that is an input or two outputs that are one file. Files are compared by identity (device and
/// inode), so a symbolic link, a hard link or another spelling of the path is caught too; "-" is
/// standard input or output, compared by what it is connected to. Only regular files can be lost
/// this way: a device, FIFO or terminal is never a conflict.
#include <string>
#include <vector>

namespace gyrogonio::io {

class FileGuard {
 public:
  /// `what` names where the file came from, for the message ("the trial", "--config").
  void input(const std::string& path, const std::string& what);
  void output(const std::string& path, const std::string& what);
  /// std::invalid_argument (the tool's exit 2) naming both files at the first conflict.
  void check() const;

 private:
  struct Entry {
    std::string path, what;
  };
  std::vector<Entry> inputs_, outputs_;
};

}  // namespace gyrogonio::io
