// SPDX-License-Identifier: MIT
#include "io/guard.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <utility>

namespace gyrogonio::io {

namespace {

struct Identity {
  dev_t dev;
  ino_t ino;
  bool operator==(const Identity&) const = default;
};

/// The regular file `path` is (or "-" is connected to), if any.
std::optional<Identity> identity(const std::string& path, bool is_output) {
  struct stat st {};
  const int rc = path == "-" ? ::fstat(is_output ? 1 : 0, &st) : ::stat(path.c_str(), &st);
  if (rc != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
  return Identity{st.st_dev, st.st_ino};
}

std::string describe(const std::string& path, const std::string& what, bool is_output) {
  if (path == "-") return what + " (standard " + (is_output ? "output" : "input") + ")";
  return what + " '" + path + "'";
}

/// Where a file that does not exist yet will be: the canonical form of its directory plus its name.
std::string future_path(const std::string& path) {
  std::error_code ec;
  const auto p = std::filesystem::weakly_canonical(std::filesystem::absolute(path, ec), ec);
  return ec ? path : p.string();
}

}  // namespace

void FileGuard::input(const std::string& path, const std::string& what) {
  if (!path.empty()) inputs_.push_back({path, what});
}

void FileGuard::output(const std::string& path, const std::string& what) {
  if (!path.empty()) outputs_.push_back({path, what});
}

void FileGuard::check() const {
  for (std::size_t k = 0; k < outputs_.size(); ++k) {
    const auto& out = outputs_[k];
    const auto oid = identity(out.path, true);
    if (oid) {
      for (const auto& in : inputs_) {
        if (identity(in.path, false) == oid) {
          throw std::invalid_argument(describe(out.path, out.what, true) + " is " + describe(in.path, in.what, false) +
                                      " (the same file): refusing to overwrite an input");
        }
      }
    }
    for (std::size_t j = 0; j < k; ++j) {
      const auto& other = outputs_[j];
      // Two outputs that do not exist yet are one file when they resolve to the same place.
      struct stat st {};
      const bool neither_exists = out.path != "-" && other.path != "-" && ::stat(out.path.c_str(), &st) != 0 &&
                                  ::stat(other.path.c_str(), &st) != 0;
      const bool same = (oid && identity(other.path, true) == oid) ||
                        (neither_exists && future_path(out.path) == future_path(other.path));
      if (same) {
        throw std::invalid_argument(describe(out.path, out.what, true) + " and " + describe(other.path, other.what, true) +
                                    " are the same file: one would overwrite the other");
      }
    }
  }
}

}  // namespace gyrogonio::io
