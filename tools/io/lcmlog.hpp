// SPDX-License-Identifier: MIT
#pragma once
/// @file lcmlog.hpp
/// LCM event logs (lcm-logger's `.lcmlog`) read without liblcm, every length checked against the
/// file before anything is allocated. The format (LCM's documentation, "Log file format"): events
/// back to back, each a 28-byte big-endian header — sync word 0xEDA1DA01, int64 event number,
/// int64 timestamp (µs), int32 channel length, int32 data length — then the channel name and the
/// data. liblcm 1.5.3 trusts the data length (a header declaring 0x7FFFFFFF makes it read into a
/// NULL buffer: issue 12, class 1), so every log is read here, and a log that liblcm itself will
/// read (`bridge --lcm-url file://...`) is checked here first.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace gyrogonio::io {

inline constexpr std::uint32_t kLcmLogSync = 0xEDA1DA01u;
inline constexpr std::size_t kLcmLogHeaderBytes = 28;
/// liblcm's own bound on a channel name: 1 to 999 bytes.
inline constexpr std::int32_t kLcmLogMaxChannel = 999;
/// No message of ours is near this; a larger declared length is a corrupt header.
inline constexpr std::int64_t kLcmLogMaxData = std::int64_t{64} << 20;

struct LcmLogEvent {
  std::int64_t eventnum{0};
  std::int64_t timestamp{0};
  std::string channel;
  std::vector<std::uint8_t> data;
  std::uint64_t offset{0};  ///< byte offset of the event's sync word in the file
};

/// What could not be read as events.
struct LcmLogDamage {
  std::uint64_t bytes{0};      ///< bytes skipped in total
  std::size_t regions{0};      ///< runs of skipped bytes
  std::uint64_t first_offset{0};  ///< where the first run starts
  std::string first_reason;    ///< why the first run was skipped
  bool truncated{false};       ///< the last run reaches the end of the file (a cut log)
};

/// Sequential reader that resynchronises: a header that is not one (no sync word, a channel
/// length outside 1..999, a data length that is negative, above kLcmLogMaxData or past the end of
/// the file) starts a damaged run that ends at the next sync word followed by a valid header.
/// Never throws on content; IoError when the file cannot be opened or read.
class LcmLogReader {
 public:
  explicit LcmLogReader(const std::string& path);
  ~LcmLogReader();
  LcmLogReader(const LcmLogReader&) = delete;
  LcmLogReader& operator=(const LcmLogReader&) = delete;

  /// The next intact event; false at the end of the file.
  bool next(LcmLogEvent& ev);
  const LcmLogDamage& damage() const noexcept { return damage_; }
  std::uint64_t size() const noexcept { return size_; }
  const std::string& path() const noexcept { return path_; }

 private:
  /// Why the header at `off` is not a readable event ("" when it is one).
  std::string header_problem(std::uint64_t off, std::int32_t& chlen, std::int32_t& datalen);
  bool read_at(std::uint64_t off, void* dst, std::size_t n);
  void skip_from(std::uint64_t off, const std::string& reason);

  std::string path_;
  int fd_{-1};
  std::uint64_t size_{0};
  std::uint64_t pos_{0};
  LcmLogDamage damage_;
};

/// What liblcm's lcm_eventlog_read_next_event will do with a log, simulated on the bytes (its
/// algorithm: leading bytes skipped to the first sync word, then event after event; it stops at a
/// channel length outside 1..999, a negative data length, a short read, or an event not followed
/// by a sync word or the end of the file, and drops that event).
struct LiblcmLogCheck {
  std::size_t events{0};            ///< events liblcm delivers
  std::uint64_t stop_offset{0};     ///< where it stops reading (the file size when it reads everything)
  std::uint64_t unread_bytes{0};    ///< bytes from there to the end of the file
  std::string stop_reason;          ///< empty when it reads the whole file
  bool corrupt{false};              ///< it stops at a corrupt header (and prints its own message);
                                    ///< otherwise the log is only cut short, which liblcm handles quietly
  bool unsafe{false};               ///< liblcm would allocate for a data length the file cannot hold
                                    ///< and above kLcmLogMaxData (0x7FFFFFFF crashes it)
  std::string unsafe_reason;
};
/// IoError when the file cannot be read.
LiblcmLogCheck check_log_for_liblcm(const std::string& path);

}  // namespace gyrogonio::io
