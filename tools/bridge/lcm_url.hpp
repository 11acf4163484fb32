#pragma once
/// @file lcm_url.hpp
/// LCM URL resolution (--lcm-url, then LCM_DEFAULT_URL, then LCM's own default) and an owning
/// handle whose construction failure is a usage error that names the URL.
#include "gyrogonio/registry.hpp"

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

class LcmHandle {
 public:
  explicit LcmHandle(const std::string& url) : lcm_(lcm_create(url.empty() ? nullptr : url.c_str())) {
    if (lcm_ == nullptr)
      throw cli::Error{cli::kUsage, "cannot open LCM URL '" + (url.empty() ? std::string("(LCM default)") : url) +
                                        "' (bad URL, unreadable log file or no multicast route)"};
  }
  ~LcmHandle() { lcm_destroy(lcm_); }
  LcmHandle(const LcmHandle&) = delete;
  LcmHandle& operator=(const LcmHandle&) = delete;
  lcm_t* get() const noexcept { return lcm_; }

 private:
  lcm_t* lcm_;
};

}  // namespace gyrogonio::bridge
