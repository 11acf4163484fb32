// SPDX-License-Identifier: MIT
#include "cli/common.hpp"

#include "io/output.hpp"

#include <fmt/format.h>

#include <glob.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <chrono>
#include <exception>
#include <thread>
#include <csignal>
#include <filesystem>
#include <limits>

namespace gyrogonio::cli {

namespace fs = std::filesystem;

std::string fmt_double(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{}", v);
}

namespace {
/// "00" "01" ... "99": two digits at a time.
struct DigitPairs {
  char c[200];
  constexpr DigitPairs() : c() {
    for (int i = 0; i < 100; ++i) {
      c[2 * i] = static_cast<char>('0' + i / 10);
      c[2 * i + 1] = static_cast<char>('0' + i % 10);
    }
  }
};
constexpr DigitPairs kDigitPairs;
}  // namespace

char* write_fixed6(char* p, double v) {
  // y = |v|·1e6 carries a rounding error below 2^-53·y <= 1.2e-4 for y < 1e12, so where the
  // fraction of y is more than 1e-3 away from one half, rounding y to the nearest integer gives
  // the correctly rounded digits of the exact value. Otherwise (and for large or non-finite v) the
  // slow, exact std::to_chars.
  const double y = std::fabs(v) * 1e6;
  const double fl = std::floor(y);
  if (y < 1e12 && std::fabs(y - fl - 0.5) > 1e-3) {
    const auto u = static_cast<std::uint64_t>(y - fl > 0.5 ? fl + 1.0 : fl);
    if (std::signbit(v) && u != 0) *p++ = '-';  // a value that rounds to zero prints 0.000000, never -0.000000
    p = std::to_chars(p, p + 24, u / 1000000).ptr;
    *p++ = '.';
    const auto f = static_cast<unsigned>(u % 1000000);
    std::memcpy(p, kDigitPairs.c + 2 * (f / 10000), 2);
    std::memcpy(p + 2, kDigitPairs.c + 2 * (f / 100 % 100), 2);
    std::memcpy(p + 4, kDigitPairs.c + 2 * (f % 100), 2);
    return p + 6;
  }
  if (!std::isfinite(v)) return fmt::format_to(p, "{:.6f}", v);
  char tmp[kFixed6MaxChars];
  const auto r = std::to_chars(tmp, tmp + sizeof tmp, v, std::chars_format::fixed, 6);
  const bool zero = std::all_of(tmp, r.ptr, [](char c) { return c == '-' || c == '0' || c == '.'; });
  const char* from = tmp + (zero && tmp[0] == '-' ? 1 : 0);
  std::memcpy(p, from, static_cast<std::size_t>(r.ptr - from));
  return p + (r.ptr - from);
}

void append_fixed6(fmt::memory_buffer& b, double v) {
  char tmp[kFixed6MaxChars];
  b.append(tmp, write_fixed6(tmp, v));
}

Convention parse_convention(const std::string& s) {
  if (s == "flexion") return Convention::kFlexion;
  if (s == "included") return Convention::kIncluded;
  throw Error{kUsage, "--convention '" + s + "': expected flexion or included"};
}

namespace {
bool has_glob_chars(const std::string& s) { return s.find_first_of("*?[") != std::string::npos; }
}  // namespace

std::vector<std::string> expand_inputs(const std::vector<std::string>& args) {
  std::vector<std::string> out;
  for (const auto& a : args) {
    std::error_code ec;
    if (fs::is_directory(a, ec)) {
      std::vector<std::string> found;
      for (auto it = fs::recursive_directory_iterator(a, fs::directory_options::skip_permission_denied, ec);
           !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (it->is_regular_file(ec) && io::is_trial_file(it->path().string())) found.push_back(it->path().string());
      }
      if (ec) throw Error{kIo, fmt::format("cannot list '{}': {}", a, ec.message())};
      std::sort(found.begin(), found.end());
      if (found.empty()) throw Error{kUsage, fmt::format("no trial files (*.csv) in directory '{}'", a)};
      out.insert(out.end(), found.begin(), found.end());
    } else if (!fs::exists(a, ec) && has_glob_chars(a)) {
      glob_t g{};
      const int rc = ::glob(a.c_str(), 0, nullptr, &g);
      std::vector<std::string> found;
      if (rc == 0) {
        for (std::size_t i = 0; i < g.gl_pathc; ++i) {
          const std::string p = g.gl_pathv[i];
          if (io::is_trial_file(p) && fs::is_regular_file(p, ec)) found.push_back(p);
        }
      }
      ::globfree(&g);
      if (found.empty()) throw Error{kUsage, fmt::format("no trial files match '{}'", a)};
      out.insert(out.end(), found.begin(), found.end());
    } else {
      if (a != "-" && !fs::exists(a, ec)) throw Error{kIo, fmt::format("cannot open '{}': No such file or directory", a)};
      out.push_back(a);
    }
  }
  // Remove repeats, keeping the first occurrence.
  std::vector<std::string> unique;
  for (const auto& p : out) {
    if (std::find(unique.begin(), unique.end(), p) == unique.end()) unique.push_back(p);
  }
  if (unique.empty()) throw Error{kUsage, "no input trials"};
  return unique;
}

TrialSet guarded_trials(const options::CommonOptions& o, const std::vector<std::string>& trials,
                        bool require_reference,
                        std::initializer_list<std::pair<std::string, const char*>> outputs) {
  TrialSet set{{}, o.in.to_trial_options(require_reference, o.params.seg)};
  set.paths = expand_inputs(trials);
  apply_guard([&](io::FileGuard& g) {
    guard_trials(g, set.paths);
    guard_common(g, o.in, o.config);
    for (const auto& [file, option] : outputs) g.output(file, option);
  });
  return set;
}

std::size_t job_threads(int jobs) {
  return jobs > 0 ? static_cast<std::size_t>(jobs) : std::max(1u, std::thread::hardware_concurrency());
}

void parallel_for(std::size_t n, int jobs, bool progress, const std::function<void(std::size_t)>& fn) {
  parallel_for_ranges(n, 1, jobs, progress, [&fn](std::size_t b, std::size_t) { fn(b); });
}

void parallel_for_ranges(std::size_t n, std::size_t chunk, int jobs, bool progress,
                         const std::function<void(std::size_t, std::size_t)>& fn) {
  if (n == 0) return;
  chunk = std::max<std::size_t>(chunk, 1);
  const std::size_t ranges = (n + chunk - 1) / chunk;
  const std::size_t threads = std::min(job_threads(jobs), ranges);
  std::vector<std::exception_ptr> errors(ranges);
  std::atomic<std::size_t> next{0}, done{0};
  auto worker = [&] {
    for (;;) {
      const std::size_t r = next.fetch_add(1);
      if (r >= ranges) return;
      const std::size_t b = r * chunk, e = std::min(n, b + chunk);
      try {
        fn(b, e);
      } catch (...) {
        errors[r] = std::current_exception();
      }
      done.fetch_add(e - b);
    }
  };
  const bool bar = progress && n >= 8 && ::isatty(2) == 1;
  std::vector<std::thread> pool;
  for (std::size_t k = 1; k < threads; ++k) pool.emplace_back(worker);
  if (bar) {
    // The calling thread draws; the pool (at least one thread) works.
    if (pool.empty()) pool.emplace_back(worker);
    std::size_t shown = static_cast<std::size_t>(-1);
    for (;;) {
      const std::size_t d = done.load();
      if (d != shown) {
        const std::size_t width = 30, filled = width * d / n;
        fmt::print(stderr, "\r[{}{}] {}/{} trials", std::string(filled, '#'), std::string(width - filled, ' '), d, n);
        std::fflush(stderr);
        shown = d;
      }
      if (d == n) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    fmt::print(stderr, "\r{}\r", std::string(60, ' '));
  } else {
    worker();
  }
  for (auto& t : pool) t.join();
  for (auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace gyrogonio::cli
