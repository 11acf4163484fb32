// SPDX-License-Identifier: MIT
// gyrogonio: knee angle and angular velocity from thigh and shank accelerometer + rate-gyro clusters.
#include "gyrogonio/registry.hpp"
#include "io/output.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <string_view>

namespace {

/// A message as it is printed: control bytes (a NUL from a cell, a CR) shown as \xNN so that
/// nothing cuts or garbles the line, and at most 2000 bytes (a message that quotes a huge input).
std::string printable(std::string_view m) {
  constexpr std::size_t kMax = 2000;
  std::string out;
  for (const char ch : m) {
    const auto c = static_cast<unsigned char>(ch);
    if (out.size() >= kMax) {
      out += fmt::format("... ({} bytes more)", m.size() - kMax);
      break;
    }
    if (c < 0x20 || c == 0x7F) {
      if (c == '\n' || c == '\t') out += static_cast<char>(c);
      else out += fmt::format("\\x{:02X}", c);
    } else {
      out += static_cast<char>(c);
    }
  }
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

/// Standard output must have taken every byte: `> /dev/full` is an I/O error, never success.
int finish(int rc) {
  errno = 0;
  if ((std::fflush(stdout) != 0 || std::ferror(stdout)) && rc == 0) {
    fmt::print(stderr, "gyrogonio: cannot write standard output: {}\n", errno != 0 ? std::strerror(errno) : "write error");
    return gyrogonio::cli::kIo;
  }
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  namespace gc = gyrogonio::cli;
  gyrogonio::io::install_cleanup_handlers();
  CLI::App app{"gyrogonio: absolute knee angle and angular velocity from two accelerometer + "
               "rate-gyroscope clusters (Williamson & Andrews, Med. Biol. Eng. Comput. 2001)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "gyrogonio 0.1.0");
  auto subs = gc::registry();
  std::stable_sort(subs.begin(), subs.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
  for (const auto& s : subs) s.setup(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return finish(app.exit(e));
  } catch (const CLI::CallForAllHelp& e) {
    return finish(app.exit(e));
  } catch (const CLI::CallForVersion& e) {
    return finish(app.exit(e));
  } catch (const CLI::ParseError& e) {
    // CLI11's own messages, in the tool's format (prefix, one line, exit 2).
    if (e.get_exit_code() == 0) return finish(app.exit(e));
    std::fflush(stdout);
    fmt::print(stderr, "gyrogonio: {} (gyrogonio --help, or gyrogonio SUBCOMMAND --help)\n", printable(e.what()));
    return gc::kUsage;
  } catch (const gc::Error& e) {
    std::fflush(stdout);
    fmt::print(stderr, "gyrogonio: {}\n", printable(e.message));
    return e.code;
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "gyrogonio: out of memory\n");
    return gc::kInternal;
  } catch (const std::exception& e) {
    fmt::print(stderr, "gyrogonio: internal error: {}\n", printable(e.what()));
    return gc::kInternal;
  }
  return finish(0);
}
