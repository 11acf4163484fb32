// SPDX-License-Identifier: MIT
#include "io/lcmlog.hpp"

#include "io/errors.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>

namespace gyrogonio::io {

namespace {

std::uint32_t be32(const std::uint8_t* p) noexcept {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
}
std::uint64_t be64(const std::uint8_t* p) noexcept { return (std::uint64_t{be32(p)} << 32) | be32(p + 4); }

/// A read-only file read by offset (pread), so that nothing it declares decides an allocation.
class ByteFile {
 public:
  explicit ByteFile(const std::string& path) : path_(path) {
    errno = 0;
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw_io_error("cannot open LCM log", path);
    struct stat st {};
    if (::fstat(fd_, &st) != 0) {
      const int e = errno;
      ::close(fd_);
      errno = e;
      throw_io_error("cannot read LCM log", path);
    }
    if (!S_ISREG(st.st_mode)) {
      ::close(fd_);
      throw IoError("cannot read LCM log '" + path + "': not a regular file");
    }
    size_ = static_cast<std::uint64_t>(st.st_size);
  }
  ~ByteFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  ByteFile(const ByteFile&) = delete;
  ByteFile& operator=(const ByteFile&) = delete;
  int release() noexcept {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }
  std::uint64_t size() const noexcept { return size_; }
  int fd() const noexcept { return fd_; }

 private:
  std::string path_;
  int fd_{-1};
  std::uint64_t size_{0};
};

/// Reads exactly n bytes at off; false when the file is shorter (it may shrink while read).
bool pread_exact(int fd, const std::string& path, std::uint64_t off, void* dst, std::size_t n) {
  auto* p = static_cast<std::uint8_t*>(dst);
  std::size_t done = 0;
  while (done < n) {
    errno = 0;
    const ssize_t r = ::pread(fd, p + done, n - done, static_cast<off_t>(off + done));
    if (r < 0) {
      if (errno == EINTR) continue;
      throw_io_error("cannot read LCM log", path);
    }
    if (r == 0) return false;
    done += static_cast<std::size_t>(r);
  }
  return true;
}

/// Offset of the first sync word at or after `from`, or `size` when there is none.
std::uint64_t find_sync(int fd, const std::string& path, std::uint64_t from, std::uint64_t size) {
  std::array<std::uint8_t, 1 << 16> buf{};
  std::uint64_t off = from;
  while (off + 4 <= size) {
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(buf.size(), size - off));
    if (!pread_exact(fd, path, off, buf.data(), n)) return size;
    for (std::size_t i = 0; i + 4 <= n; ++i) {
      if (buf[i] == 0xED && be32(&buf[i]) == kLcmLogSync) return off + i;
    }
    if (n < 4) return size;
    off += n - 3;  // a sync word may straddle two chunks
  }
  return size;
}

}  // namespace

LcmLogReader::LcmLogReader(const std::string& path) : path_(path) {
  ByteFile f(path);
  size_ = f.size();
  fd_ = f.release();
}

LcmLogReader::~LcmLogReader() {
  if (fd_ >= 0) ::close(fd_);
}

bool LcmLogReader::read_at(std::uint64_t off, void* dst, std::size_t n) { return pread_exact(fd_, path_, off, dst, n); }

std::string LcmLogReader::header_problem(std::uint64_t off, std::int32_t& chlen, std::int32_t& datalen) {
  if (off + kLcmLogHeaderBytes > size_) return fmt::format("an event header cut by the end of the file");
  std::uint8_t h[kLcmLogHeaderBytes];
  if (!read_at(off, h, sizeof h)) return "an event header cut by the end of the file";
  if (be32(h) != kLcmLogSync) return fmt::format("no sync word (0x{:08X} instead of 0xEDA1DA01)", be32(h));
  chlen = static_cast<std::int32_t>(be32(h + 20));
  datalen = static_cast<std::int32_t>(be32(h + 24));
  if (chlen < 1 || chlen > kLcmLogMaxChannel) return fmt::format("channel length {} outside 1..{}", chlen, kLcmLogMaxChannel);
  if (datalen < 0 || datalen > kLcmLogMaxData)
    return fmt::format("data length {} outside 0..{}", datalen, kLcmLogMaxData);
  const std::uint64_t end = off + kLcmLogHeaderBytes + static_cast<std::uint64_t>(chlen) + static_cast<std::uint64_t>(datalen);
  if (end > size_) {
    return fmt::format("an event of {} bytes with only {} left in the file", end - off, size_ - off);
  }
  return {};
}

void LcmLogReader::skip_from(std::uint64_t off, const std::string& reason) {
  // The damaged run ends at the next sync word that starts a valid header.
  std::uint64_t next = off + 1;
  for (;;) {
    next = find_sync(fd_, path_, next, size_);
    if (next >= size_) break;
    std::int32_t c = 0, d = 0;
    if (header_problem(next, c, d).empty()) break;
    ++next;
  }
  if (damage_.regions++ == 0) {
    damage_.first_offset = off;
    damage_.first_reason = reason;
  }
  damage_.bytes += next - off;
  damage_.truncated = next >= size_;
  pos_ = next;
}

bool LcmLogReader::next(LcmLogEvent& ev) {
  while (pos_ < size_) {
    std::int32_t chlen = 0, datalen = 0;
    const std::string problem = header_problem(pos_, chlen, datalen);
    if (!problem.empty()) {
      skip_from(pos_, problem);
      continue;
    }
    std::uint8_t h[kLcmLogHeaderBytes];
    ev.channel.resize(static_cast<std::size_t>(chlen));
    ev.data.resize(static_cast<std::size_t>(datalen));
    if (!read_at(pos_, h, sizeof h) || !read_at(pos_ + kLcmLogHeaderBytes, ev.channel.data(), ev.channel.size()) ||
        !read_at(pos_ + kLcmLogHeaderBytes + ev.channel.size(), ev.data.data(), ev.data.size())) {
      skip_from(pos_, "the file shrank while it was read");
      continue;
    }
    ev.eventnum = static_cast<std::int64_t>(be64(h + 4));
    ev.timestamp = static_cast<std::int64_t>(be64(h + 12));
    ev.offset = pos_;
    pos_ += kLcmLogHeaderBytes + ev.channel.size() + ev.data.size();
    return true;
  }
  return false;
}

LiblcmLogCheck check_log_for_liblcm(const std::string& path) {
  ByteFile f(path);
  const std::uint64_t size = f.size();
  LiblcmLogCheck r;
  std::uint64_t delivered = 0;
  auto stop = [&](std::uint64_t at, std::string why) {
    r.stop_offset = at;
    r.stop_reason = std::move(why);
  };
  // Leading bytes up to the first sync word are skipped; after that each event must be followed
  // by one (liblcm checks the next 4 bytes and seeks back), so the scan is only ever at the start.
  std::uint64_t pos = find_sync(f.fd(), path, 0, size);
  if (pos >= size && size > 0) {
    stop(0, "no sync word (0xEDA1DA01) anywhere in the file");
  }
  while (r.stop_reason.empty() && pos < size) {
    std::uint8_t h[kLcmLogHeaderBytes];
    if (pos + kLcmLogHeaderBytes > size || !pread_exact(f.fd(), path, pos, h, sizeof h)) {
      stop(pos, "an event header cut by the end of the file");
      break;
    }
    const auto chlen = static_cast<std::int32_t>(be32(h + 20));
    const auto datalen = static_cast<std::int32_t>(be32(h + 24));
    if (chlen <= 0 || chlen >= 1000) {
      stop(pos, fmt::format("channel length {} outside 1..999", chlen));
      r.corrupt = true;
      break;
    }
    if (datalen < 0) {
      stop(pos, fmt::format("negative data length {}", datalen));
      r.corrupt = true;
      break;
    }
    const std::uint64_t end = pos + kLcmLogHeaderBytes + static_cast<std::uint64_t>(chlen) + static_cast<std::uint64_t>(datalen);
    if (end > size) {
      if (datalen > kLcmLogMaxData) {
        r.unsafe = true;
        r.corrupt = true;
        r.unsafe_reason = fmt::format("byte {}: an event header declares {} data bytes, and only {} are left in the "
                                      "file", pos, datalen, size - pos);
      }
      stop(pos, fmt::format("an event of {} bytes with only {} left in the file", end - pos, size - pos));
      break;
    }
    if (end + 4 <= size) {
      std::uint8_t m[4];
      if (!pread_exact(f.fd(), path, end, m, 4) || be32(m) != kLcmLogSync) {
        stop(pos, fmt::format("the event is followed by 0x{:08X}, not a sync word", be32(m)));
        r.corrupt = true;
        break;
      }
    } else if (end < size) {
      ++r.events;
      delivered += end - pos;
      stop(end, "trailing bytes that are not an event");
      break;
    }
    ++r.events;
    delivered += end - pos;
    pos = end;
  }
  if (r.stop_reason.empty()) r.stop_offset = size;
  r.unread_bytes = size - delivered;
  return r;
}

}  // namespace gyrogonio::io
