// SPDX-License-Identifier: MIT
#pragma once
// Where the tests find the shared real recordings (../shared/real-data/, beside the clone; never copied
// into the project) and what happens when they are absent: a test skips, unless
// GYROGONIO_REQUIRE_SHARED is set in the environment (.ci/run sets it whenever ../shared/ exists), in
// which case it fails. So a real-data test can never pass by silently not running in CI.
#include <catch2/catch_test_macros.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace test {

/// ../shared beside the clone, or $GYROGONIO_SHARED_DIR (the tests of this rule point it elsewhere).
inline std::filesystem::path shared_root() {
  if (const char* d = std::getenv("GYROGONIO_SHARED_DIR"); d != nullptr && *d != '\0') return d;
  return std::filesystem::path(GYROGONIO_SOURCE_DIR) / ".." / "shared";
}

inline bool shared_required() {
  const char* v = std::getenv("GYROGONIO_REQUIRE_SHARED");
  return v != nullptr && *v != '\0' && std::string(v) != "0";
}

/// ../shared/real-data/<rel>: its path when it exists; otherwise SKIP, or FAIL when required.
inline std::filesystem::path real_data_or_skip(const std::string& rel) {
  const auto p = shared_root() / "real-data" / rel;
  if (std::filesystem::exists(p)) return p;
  if (shared_required()) FAIL("../shared/real-data/" + rel + " is missing, and GYROGONIO_REQUIRE_SHARED is set");
  SKIP("../shared/real-data/" + rel + " not present");
  return {};
}

}  // namespace test
