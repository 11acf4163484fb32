// SPDX-License-Identifier: MIT
#pragma once
/// @file output.hpp
/// Output that never leaves a half-written file: data go to a temporary file in the destination's
/// directory, which replaces the destination (rename(2), atomic on POSIX) only on commit(). An
/// error, an exception or a signal before commit() leaves any existing file untouched.
/// "-" writes to standard output instead; an existing non-regular file (/dev/null, a FIFO) is
/// written directly, and a symbolic link's target is replaced rather than the link. The
/// replacement keeps the permissions (and, where allowed, owner and group) of the file it replaces.
/// Every write, flush, fsync and close is checked (IoError: a full disk never passes for success).
#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

namespace gyrogonio::io {

class AtomicOutput {
 public:
  /// Creates the temporary (IoError when the directory is not writable).
  explicit AtomicOutput(std::string path);
  ~AtomicOutput();  ///< removes the temporary unless committed
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  void write(std::string_view data);
  /// Flushes, fsyncs and renames over the destination. IoError on failure (the temporary is removed).
  void commit();
  bool is_stdout() const noexcept { return path_ == "-"; }
  const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
  std::string tmp_;
  std::FILE* f_{nullptr};
  bool committed_{false};
  int slot_{-1};
  bool direct_{false};
  std::string target_;
};

/// Writes `data` to `path` atomically (or to stdout for "-").
void write_file_atomically(const std::string& path, std::string_view data);

/// True when the two paths name the same existing file (same device and inode).
bool same_file(const std::string& a, const std::string& b);

/// Removes every registered temporary (for a SIGINT handler: async-signal-safe unlink only).
void remove_temporaries_on_signal() noexcept;

/// Installs handlers that remove the temporaries on every signal whose default action ends the
/// process (SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGQUIT, SIGUSR1/2, SIGALRM, SIGXCPU, SIGXFSZ,
/// SIGVTALRM, SIGPROF). SIGINT and SIGTERM then exit 130; the others take their default action,
/// so the exit status still names the signal. Signals the parent ignores stay ignored.
void install_cleanup_handlers() noexcept;

}  // namespace gyrogonio::io
