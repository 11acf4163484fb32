// SPDX-License-Identifier: MIT
#pragma once
/// @file channels.hpp
/// LCM channel names of the bridge: UPPER_SNAKE, all sharing one configurable prefix.
#include <string>
#include <string_view>

namespace gyrogonio::bridge {

inline constexpr std::string_view kDefaultPrefix = "GYROGONIO";

struct Channels {
  std::string raw_thigh, raw_shank, raw_pair;  ///< inputs: raw_cluster_t, raw_cluster_t, raw_pair_t
  std::string knee, event, status;             ///< outputs: knee_t, knee_event_t, bridge_status_t
  std::string status2;                         ///< output: bridge_status2_t (STATUS with diagnostics)
  std::string knee2;                           ///< output: knee2_t (the estimate with host receive times)
  /// 6-axis inputs: raw_imu_t, raw_imu_t, raw_imu_pair_t (docs/lcm.md, "6-axis input")
  std::string raw6_thigh, raw6_shank, raw6_pair;

  /// True when `prefix` is UPPER_SNAKE: [A-Z0-9_]+ starting with a letter. LCM subscriptions are
  /// regular expressions, so this also keeps the names literal.
  static bool valid_prefix(std::string_view prefix) noexcept {
    if (prefix.empty() || prefix.front() < 'A' || prefix.front() > 'Z') return false;
    for (char c : prefix)
      if (!((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')) return false;
    return true;
  }
  static Channels from_prefix(std::string_view prefix) {
    const std::string p(prefix);
    return Channels{p + "_RAW_THIGH", p + "_RAW_SHANK", p + "_RAW", p + "_KNEE", p + "_EVENT", p + "_STATUS",
                    p + "_STATUS2", p + "_KNEE2", p + "_RAW6_THIGH", p + "_RAW6_SHANK", p + "_RAW6"};
  }
};

}  // namespace gyrogonio::bridge
