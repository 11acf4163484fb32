// SPDX-License-Identifier: MIT
#pragma once
/// @file state_json.hpp
/// An estimator's state as a versioned JSON document (docs/state.md): the method, the sample rate and
/// every parameter it was made with, then every value that changes. Doubles are written in their
/// shortest round-trip form and read back bit for bit, so an estimator restored from a file
/// continues exactly as the one that saved it.
#include <gyrogonio/methods.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace gyrogonio::io {

/// What a state is made with: it is refused when any of it differs.
struct StateSpec {
  Method method{Method::F};
  double sample_rate_hz{100.0};
  KneeParams knee{};
  AccelOnlyParams accel{};
  RobustParams robust{};
};

/// The format's name and version, the first two members of every state file.
inline constexpr std::string_view kStateFormat = "gyrogonio-state";
inline constexpr int kStateVersion = 1;

/// The JSON text of `est`'s state (a trailing newline included). `time_origin_utime_us`: the utime
/// the estimator's t = 0 stands for (the bridge's time base), written when given.
std::string state_to_json(const AnyKneeEstimator<double>& est, const StateSpec& spec,
                          std::optional<std::int64_t> time_origin_utime_us = std::nullopt);

/// Writes state_to_json() to `path` atomically (IoError on failure).
void save_state(const std::string& path, const AnyKneeEstimator<double>& est, const StateSpec& spec,
                std::optional<std::int64_t> time_origin_utime_us = std::nullopt);

/// Parses `text` (read from `file`, for messages) into `est`. Throws InputError "file:line:column:
/// ..." for malformed JSON, a wrong format or version, a missing or mistyped member; and
/// std::invalid_argument naming the first differing parameter ("thigh.null_window_s") when the state
/// was made with another method, rate or parameters than `spec`. `est` is unchanged on failure.
/// Returns the document's time_origin_utime_us when it has one.
std::optional<std::int64_t> state_from_json(std::string_view text, const std::string& file,
                                            AnyKneeEstimator<double>& est, const StateSpec& spec);

/// The sample rate a state was made with (InputError as state_from_json() for a malformed file).
double state_sample_rate_hz(std::string_view text, const std::string& file);

/// The text of a state file (IoError when it cannot be read).
std::string read_state_file(const std::string& path);

/// Reads `path` (IoError when it cannot be read) and calls state_from_json().
std::optional<std::int64_t> load_state(const std::string& path, AnyKneeEstimator<double>& est,
                                       const StateSpec& spec);

}  // namespace gyrogonio::io
