// SPDX-License-Identifier: MIT
// libFuzzer: LCM event logs (`.lcmlog`), the input that crashed liblcm (issue 12, class 1). The
// bytes are a log, read three ways:
//  - io::LcmLogReader: every event lies inside the file, offsets increase, channel and data
//    lengths are within bounds, and intact events plus skipped (damaged) bytes account for every
//    byte of the file exactly;
//  - io::check_log_for_liblcm (what `bridge` runs before liblcm opens a file:// log): never more
//    events than the reader finds, "unsafe" only for a declared length the file cannot hold;
//  - the `.lcmlog` trial loader (load_trial, as estimate/eval/replay/fit-chain use it): only the
//    tool's own errors escape (InputError, IoError, std::invalid_argument), and a trial's columns
//    have one length and finite time stamps.
#include "io/errors.hpp"
#include "io/lcmlog.hpp"
#include "io/trial.hpp"
#include "memfile.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace {

void fail(const char* what) {
  std::fprintf(stderr, "fuzz_lcmlog: %s\n", what);
  std::abort();
}

/// The loader is chosen by extension: a symbolic link named *.lcmlog to the memfd.
const std::string& log_path(const std::string& memfd) {
  static const std::string link = [&] {
    std::string p = "/tmp/gg_fuzz_lcmlog_" + std::to_string(::getpid()) + ".lcmlog";
    ::unlink(p.c_str());
    if (::symlink(memfd.c_str(), p.c_str()) != 0) std::abort();
    std::atexit([] { ::unlink(("/tmp/gg_fuzz_lcmlog_" + std::to_string(::getpid()) + ".lcmlog").c_str()); });
    return p;
  }();
  return link;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace io = gyrogonio::io;
  static gg_fuzz::MemFile file;
  const std::string& memfd = file.write(data, size);
  const std::string& path = log_path(memfd);

  std::size_t events = 0;
  {
    io::LcmLogReader r(path);
    if (r.size() != size) fail("reader size != input size");
    io::LcmLogEvent ev;
    std::uint64_t accounted = 0, last_end = 0;
    while (r.next(ev)) {
      const std::uint64_t len = io::kLcmLogHeaderBytes + ev.channel.size() + ev.data.size();
      if (ev.offset < last_end) fail("event overlaps the previous one");
      if (ev.offset + len > size) fail("event past the end of the file");
      if (ev.channel.empty() || ev.channel.size() > static_cast<std::size_t>(io::kLcmLogMaxChannel))
        fail("channel length out of bounds");
      if (ev.data.size() > static_cast<std::size_t>(io::kLcmLogMaxData)) fail("data length out of bounds");
      last_end = ev.offset + len;
      accounted += len;
      ++events;
    }
    if (accounted + r.damage().bytes != size) fail("events + damaged bytes != file size");
    if ((r.damage().bytes > 0) != (r.damage().regions > 0)) fail("damage bytes without regions or the reverse");
  }
  {
    const io::LiblcmLogCheck c = io::check_log_for_liblcm(path);
    if (c.events > events) fail("liblcm check delivers events the reader does not find");
    if (c.unread_bytes > size || c.stop_offset > size) fail("liblcm check offsets past the end");
    if (c.unsafe && c.stop_reason.empty()) fail("unsafe without a stop");
  }
  try {
    const io::Trial t = io::load_trial(path, io::TrialOptions{});
    if (t.thigh.size() != t.size() || t.shank.size() != t.size() || t.size() == 0) fail("trial columns differ");
    for (double v : t.t_s)
      if (!std::isfinite(v)) fail("non-finite t_s");
  } catch (const io::InputError&) {
  } catch (const io::IoError&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
