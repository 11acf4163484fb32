#pragma once
/// @file errors.hpp
/// The two kinds of failure the I/O layer reports. The CLI maps them onto its exit codes
/// (InputError → 3 "input data", IoError → 4 "I/O").
#include <cstddef>
#include <stdexcept>
#include <string>

namespace gyrogonio::io {

/// Malformed or unusable input data. what() is "file:line:column: message" (line and column
/// 1-based; column counts bytes from the start of the line, after any BOM).
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::size_t line, std::size_t column, const std::string& message)
      : std::runtime_error(file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message),
        file_(std::move(file)), line_(line), column_(column) {}
  const std::string& file() const noexcept { return file_; }
  std::size_t line() const noexcept { return line_; }
  std::size_t column() const noexcept { return column_; }

 private:
  std::string file_;
  std::size_t line_;
  std::size_t column_;
};

/// A file could not be opened, read, written or renamed. what() names the file and the reason.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws IoError "<what> '<path>': <strerror(errno)>".
[[noreturn]] void throw_io_error(const std::string& what, const std::string& path);

}  // namespace gyrogonio::io
