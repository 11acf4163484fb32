// SPDX-License-Identifier: MIT
#pragma once
/// @file errors.hpp
/// The two kinds of failure the I/O layer reports. The CLI maps them onto its exit codes
/// (InputError → 3 "input data", IoError → 4 "I/O").
#include <cstddef>
#include <stdexcept>
#include <string>

namespace gyrogonio::io {

/// `s` with control bytes (a NUL or CR from a cell) written as \xNN, so that a message quoting
/// input is never cut short or garbled on a terminal.
inline std::string printable(const std::string& s) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  out.reserve(s.size());
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7F) {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    } else {
      out += ch;
    }
  }
  return out;
}

/// Malformed or unusable input data. what() is "file:line:column: message" (line and column
/// 1-based; column counts bytes from the start of the line, after any BOM), control bytes escaped.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::size_t line, std::size_t column, const std::string& message)
      : std::runtime_error(printable(file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message)),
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
