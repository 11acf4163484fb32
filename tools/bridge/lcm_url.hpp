// SPDX-License-Identifier: MIT
#pragma once
/// @file lcm_url.hpp
/// LCM URL resolution (--lcm-url, then LCM_DEFAULT_URL, then LCM's own default) and an owning
/// handle whose construction failure is a usage error that names the URL.
#include "options/error.hpp"

#include <lcm/lcm.h>

#include <cstdlib>
#include <string>
#include <string_view>

namespace gyrogonio::bridge {

/// `--lcm-url` if given, else $LCM_DEFAULT_URL, else "" (LCM's default udpm URL).
inline std::string resolve_lcm_url(const std::string& option) {
  if (!option.empty()) return option;
  const char* env = std::getenv("LCM_DEFAULT_URL");
  return env != nullptr ? std::string(env) : std::string();
}

inline bool is_file_url(std::string_view url) noexcept { return url.starts_with("file://"); }

/// The path of a file:// URL ("file:///tmp/a.lcmlog?speed=0" -> "/tmp/a.lcmlog").
inline std::string file_url_path(std::string_view url) {
  std::string_view p = url.substr(7);
  return std::string(p.substr(0, p.find('?')));
}

/// LCM 1.5.3's providers. An unknown one is refused here, in the tool's words, before liblcm
/// prints its own unprefixed message.
inline bool known_lcm_provider(std::string_view url) noexcept {
  if (url.empty()) return true;  // LCM's default
  const auto colon = url.find("://");
  if (colon == std::string_view::npos) return false;
  const std::string_view p = url.substr(0, colon);
  return p == "udpm" || p == "file" || p == "memq" || p == "tcpq" || p == "mpudpm";
}

class LcmHandle {
 public:
  explicit LcmHandle(const std::string& url) : lcm_(checked_create(url)) {
    if (lcm_ == nullptr)
      throw options::Error{options::kUsage,
                           "cannot open LCM URL '" + (url.empty() ? std::string("(LCM default)") : url) +
                               "' (bad URL, unreadable log file or no multicast route)"};
  }
  ~LcmHandle() { lcm_destroy(lcm_); }
  LcmHandle(const LcmHandle&) = delete;
  LcmHandle& operator=(const LcmHandle&) = delete;
  lcm_t* get() const noexcept { return lcm_; }

 private:
  static lcm_t* checked_create(const std::string& url) {
    if (!known_lcm_provider(url))
      throw options::Error{options::kUsage, "cannot open LCM URL '" + url +
                                                "': expected PROVIDER://..., with PROVIDER one of udpm, mpudpm, file, memq, tcpq"};
    return lcm_create(url.empty() ? nullptr : url.c_str());
  }
  lcm_t* lcm_;
};

}  // namespace gyrogonio::bridge
