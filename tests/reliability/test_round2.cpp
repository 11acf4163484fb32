// SPDX-License-Identifier: MIT
// Reliability, round two (issue 12): the reproducers of every failure class, and variants, run
// through the built binary. Each TEST_CASE is one class; docs/reliability.md lists what each
// now does. Truths are independent of the tool: analytic trials with a known knee angle, logs
// written byte by byte from LCM's documented format, exact byte and row counts.
#include "round2_support.hpp"

#if GYROGONIO_R2_HAVE_LCM
#include <gyrogonio_lcm/raw_pair_t.hpp>
#endif

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

using namespace round2;
using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::StartsWith;

namespace {

/// The exact reproducer of class 1: an event header declaring 0x7FFFFFFF data bytes.
std::string crash_log() {
  std::string s;
  put_be(s, 0xEDA1DA01u, 4);
  put_be(s, 0, 8);
  put_be(s, 1, 8);
  put_be(s, 19, 4);
  put_be(s, 0x7FFFFFFF, 4);
  return s + "GYROGONIO_RAW_THIGHxxxx";
}

void no_signal(const Run& r) {
  INFO(r.err);
  CHECK(r.signal == 0);
}

}  // namespace

TEST_CASE("class 1: a hostile .lcmlog header is an input error in every command, never a crash", "[round2]") {
  TempDir d;
  write_file(d / "c.lcmlog", crash_log());
  write_file(d / "good.csv", trial_csv(300));
  for (const std::string cmd : {"estimate c.lcmlog", "eval c.lcmlog", "fit-chain c.lcmlog", "noise c.lcmlog",
                                "replay c.lcmlog --lcm-url memq:// --speed 0", "eval ."}) {
    INFO(cmd);
    const Run r = sh(cmd, d.path);
    no_signal(r);
    CHECK(r.rc == 3);
    CHECK_THAT(r.err, StartsWith("gyrogonio: "));
  }
  // bridge hands a file:// log to liblcm: the header is checked first, and refused.
  const Run b = sh("bridge -q --lcm-url " + q("file://" + d / "c.lcmlog" + "?speed=0") + " --publish-url memq://", d.path);
  no_signal(b);
  CHECK(b.rc == 3);
  CHECK_THAT(b.err, ContainsSubstring("c.lcmlog:byte 0: an event header declares 2147483647 data bytes"));

  // Variants: every length field out of its range, and lengths just past the end of the file.
  const std::string ch = "GYROGONIO_RAW_THIGH", data(64, 'x');
  const std::vector<std::string> variants = {
      log_event(0, 1, ch, data, 0),                    // channel length 0
      log_event(0, 1, ch, data, 1000),                 // above liblcm's 999
      log_event(0, 1, ch, data, 0xFFFFFFFF),           // -1
      log_event(0, 1, ch, data, -2, 0xFFFFFFFF),       // data length -1
      log_event(0, 1, ch, data, -2, 65),               // one byte past the end
      log_event(0, 1, ch, data, -2, 0x7FFFFFFE),       // 2 GB, no overflow in liblcm but no data either
      log_event(0, 1, ch, data) + crash_log(),         // a good-looking event, then the crash
      std::string("\xED\xA1\xDA", 3),                  // a sync word cut short
  };
  for (std::size_t k = 0; k < variants.size(); ++k) {
    INFO("variant " << k);
    write_file(d / "v.lcmlog", variants[k]);
    const Run e = sh("estimate v.lcmlog", d.path);
    no_signal(e);
    CHECK(e.rc == 3);
    const Run br = sh("bridge -q --lcm-url " + q("file://" + d / "v.lcmlog" + "?speed=0") + " --publish-url memq://", d.path);
    no_signal(br);
    CHECK(br.rc == 3);  // refused before liblcm reads it (no complete event, or a corrupt header)
    CHECK(br.err.find("Log event has invalid") == std::string::npos);  // liblcm never got to speak
  }
}

#if GYROGONIO_R2_HAVE_LCM
namespace {

/// A log of `n` raw_pair_t samples at 100 Hz (knee 30°, thigh 10°), one event each; `offsets`
/// gets each event's byte offset. Sample `nan_at` has a NaN shank gyro.
std::string pair_log(int n, std::vector<std::size_t>& offsets, int nan_at = -1) {
  const double d = M_PI / 180.0;
  std::string s;
  for (int i = 0; i < n; ++i) {
    gyrogonio_lcm::raw_pair_t m{};
    m.utime = 1'700'000'000'000'000 + std::int64_t{10'000} * i;
    m.seq = i;
    m.thigh_ax_g = std::cos(10 * d);
    m.thigh_ay_g = -std::sin(10 * d);
    m.thigh_gz_dps = 0.4;
    m.shank_ax_g = std::cos(40 * d);
    m.shank_ay_g = -std::sin(40 * d);
    m.shank_gz_dps = i == nan_at ? NAN : -0.3;
    std::string data(static_cast<std::size_t>(m.getEncodedSize()), '\0');
    m.encode(data.data(), 0, static_cast<int>(data.size()));
    offsets.push_back(s.size());
    s += log_event(i, m.utime, "GYROGONIO_RAW", data);
  }
  return s;
}

std::size_t data_rows(const std::string& csv) { return lines(csv).size() - 1; }

}  // namespace

TEST_CASE("class 1 and 6: a cut or spliced .lcmlog is read up to its damage, and the loss is reported", "[round2]") {
  TempDir d;
  std::vector<std::size_t> off;
  const std::string log = pair_log(300, off);
  write_file(d / "ok.lcmlog", log);
  const Run ok = sh("estimate ok.lcmlog -m F", d.path);
  REQUIRE(ok.rc == 0);
  CHECK(ok.err.empty());
  REQUIRE(data_rows(ok.out) == 300);
  CHECK(std::abs(std::stod(split(lines(ok.out).back())[1]) - 30.0) < 0.01);  // the analytic knee

  SECTION("cut in the middle of event 200") {
    write_file(d / "cut.lcmlog", log.substr(0, off[200] + 20));
    const Run r = sh("estimate cut.lcmlog", d.path);
    REQUIRE(r.rc == 0);
    CHECK(data_rows(r.out) == 200);
    CHECK_THAT(r.err, ContainsSubstring("cut.lcmlog:byte " + std::to_string(off[200]) + ": 20 byte(s) in 1 damaged region"));
    CHECK_THAT(r.err, ContainsSubstring("the log is cut short"));
    // liblcm (bridge) also stops there, and says so.
    const Run b = sh("bridge --lcm-url " + q("file://" + d / "cut.lcmlog" + "?speed=0") +
                         " --publish-url " + q("file://" + d / "est.lcmlog" + "?mode=w"), d.path);
    no_signal(b);
    CHECK(b.rc == 0);
    CHECK_THAT(b.err, ContainsSubstring("LCM's log reader stops here"));
  }
  SECTION("37 bytes of garbage spliced in after event 100") {
    write_file(d / "junk.lcmlog", log.substr(0, off[101]) + std::string(37, '\x5A') + log.substr(off[101]));
    const Run r = sh("estimate junk.lcmlog", d.path);
    REQUIRE(r.rc == 0);
    CHECK(data_rows(r.out) == 300);  // nothing was lost but the junk itself
    CHECK_THAT(r.err, ContainsSubstring("junk.lcmlog:byte " + std::to_string(off[101]) + ": 37 byte(s) in 1 damaged region"));
  }
  SECTION("event 150 overwritten with garbage: one sample lost, by sequence number") {
    std::string bad = log;
    for (std::size_t k = off[150]; k < off[151]; ++k) bad[k] = '\x11';
    write_file(d / "hole.lcmlog", bad);
    const Run r = sh("estimate hole.lcmlog", d.path);
    REQUIRE(r.rc == 0);
    CHECK(data_rows(r.out) == 299);
    CHECK_THAT(r.err, ContainsSubstring("1 sample(s) missing by sequence number"));
    CHECK_THAT(r.err, ContainsSubstring("hole.lcmlog:byte " + std::to_string(off[150])));
  }
  SECTION("a warning about a sample names its place in the log") {
    std::vector<std::size_t> o2;
    write_file(d / "nan.lcmlog", pair_log(300, o2, 120));
    const Run r = sh("estimate nan.lcmlog", d.path);
    REQUIRE(r.rc == 0);
    CHECK_THAT(r.err, ContainsSubstring("nan.lcmlog:byte " + std::to_string(o2[120]) + ": 1 empty, NaN or Inf"));
  }
}
#endif

TEST_CASE("class 2: options that trapped or ran forever are usage errors naming the option", "[round2]") {
  TempDir d;
  write_file(d / "good.csv", trial_csv(300));
  struct Case {
    std::string args, option;
  };
  const std::vector<Case> cases = {
      {"bridge --lcm-url memq:// --status-period-s 1e-7", "--status-period-s"},
      {"bridge --lcm-url memq:// --status-period-s 4e-7", "--status-period-s"},  // rounds to 0 µs
      {"bridge --lcm-url memq:// --duration-s inf", "--duration-s"},
      {"bridge --lcm-url memq:// --duration-s nan", "--duration-s"},
      {"bridge --lcm-url memq:// --duration-s 9.3e12", "--duration-s"},
      {"bridge --lcm-url memq:// --timeout-s 1e-9", "--timeout-s"},
      {"bridge --lcm-url memq:// --pair-tolerance-ms nan", "--pair-tolerance-ms"},
      {"replay good.csv --lcm-url memq:// --speed 1e-300", "--speed"},
      {"replay good.csv --lcm-url memq:// --delay-s inf", "--delay-s"},
      {"simulate --scenario sweep --seed 1 --duration-s 1e-300 -o s.csv", "--duration-s"},
  };
  for (const auto& c : cases) {
    INFO(c.args);
    const auto t0 = std::chrono::steady_clock::now();
    const Run r = sh(c.args, d.path);
    no_signal(r);
    CHECK(r.rc == 2);
    CHECK_THAT(r.err, ContainsSubstring(c.option));
    CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10));
  }
  CHECK(!fs::exists(d / "s.csv"));
  // The boundary itself is accepted: a 1 µs status period for 0.2 s.
  const Run ok = sh("bridge -q --lcm-url memq:// --status-period-s 1e-6 --duration-s 0.2", d.path);
  CHECK(ok.rc == 0);
}

TEST_CASE("class 4: every writer checks every write: a full device is exit 4, never success", "[round2]") {
  TempDir d;
  write_file(d / "good.csv", trial_csv(300));
  const std::string walking = std::string(GYROGONIO_SOURCE_DIR) + "/data/walking.csv";
  const std::vector<std::string> to_stdout = {
      "estimate good.csv", "eval good.csv", "noise good.csv", "fit-chain " + q(walking),
      "simulate --scenario sweep --seed 1 --set shipped --out sims",
  };
  for (const auto& c : to_stdout) {
    INFO(c);
    const Run r = sh(c, d.path, ">/dev/full </dev/null");
    no_signal(r);
    CHECK(r.rc == 4);
    CHECK_THAT(r.err, ContainsSubstring("gyrogonio: cannot write"));
  }
  for (const std::string c : {"estimate good.csv -o /dev/full", "eval good.csv -o /dev/full",
                              "simulate --scenario sweep --seed 1 -o /dev/full"}) {
    INFO(c);
    const Run r = sh(c, d.path);
    no_signal(r);
    CHECK(r.rc == 4);
  }
  // A file size limit stands in for a full disk: the previous output survives whole, and no
  // temporary is left, whether the limit's signal kills the writer or is ignored (exit 4).
  write_file(d / "s.csv", "previous\n");
  const Run killed = sh("simulate --scenario sweep --seed 1 -o s.csv", d.path, "</dev/null", "ulimit -f 64;");
  CHECK(killed.rc != 0);
  const Run ignored = sh("simulate --scenario sweep --seed 1 -o s.csv", d.path, "</dev/null", "ulimit -f 64; trap '' XFSZ;");
  CHECK(ignored.rc == 4);
  CHECK(read_file(d / "s.csv") == "previous\n");
  CHECK(temporaries(d.path.string()) == 0);
}

namespace {

/// Runs `estimate FIFO -o out.csv` with rows arriving through a FIFO, waits until the writer's
/// temporary exists, sends `sig`, and returns the wait status.
int interrupt_estimate(const TempDir& d, int sig) {
  const std::string fifo = d / "in.csv";
  ::unlink(fifo.c_str());
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    // Standard signal dispositions for the child, whatever the test runner set.
    ::signal(sig, SIG_DFL);
    if (::chdir(d.path.c_str()) != 0) ::_exit(99);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 2);
    ::execl(exe().c_str(), exe().c_str(), "estimate", "in.csv", "-o", "out.csv", static_cast<char*>(nullptr));
    ::_exit(98);
  }
  const int w = ::open(fifo.c_str(), O_WRONLY);
  REQUIRE(w >= 0);
  const std::string rows = trial_csv(400);
  REQUIRE(::write(w, rows.data(), rows.size()) == static_cast<ssize_t>(rows.size()));
  for (int k = 0; k < 500 && temporaries(d.path.string()) == 0; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  CHECK(temporaries(d.path.string()) == 1);
  ::kill(pid, sig);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(w);
  return status;
}

}  // namespace

TEST_CASE("class 5 and 9: the atomic writer keeps permissions, takes long names, cleans up on signals", "[round2]") {
  TempDir d;
  write_file(d / "good.csv", trial_csv(300));
  SECTION("a 0600 file stays 0600, a 0640 one 0640") {
    for (const mode_t m : {mode_t{0600}, mode_t{0640}}) {
      write_file(d / "out.csv", "old\n");
      ::chmod((d / "out.csv").c_str(), m);
      REQUIRE(sh("estimate good.csv -o out.csv", d.path).rc == 0);
      CHECK(mode_of(d / "out.csv") == m);
      CHECK(read_file(d / "out.csv") != "old\n");
    }
  }
  SECTION("destination names of 244 to 255 bytes") {
    for (const std::size_t len : {std::size_t{244}, std::size_t{250}, std::size_t{255}}) {
      const std::string name = std::string(len - 4, 'n') + ".csv";
      INFO(len);
      const Run r = sh("estimate good.csv -o " + name, d.path);
      CHECK(r.rc == 0);
      CHECK(fs::file_size(d / name) > 1000);
      CHECK(temporaries(d.path.string()) == 0);
    }
  }
  SECTION("SIGHUP, SIGPIPE, SIGUSR1 keep their meaning; SIGINT and SIGTERM exit 130; no temporary is left") {
    write_file(d / "out.csv", "previous\n");
    for (const int sig : {SIGHUP, SIGPIPE, SIGUSR1, SIGTERM, SIGINT}) {
      INFO("signal " << sig);
      const int status = interrupt_estimate(d, sig);
      if (sig == SIGTERM || sig == SIGINT) {
        CHECK(WIFEXITED(status));
        CHECK(WEXITSTATUS(status) == 130);
      } else {
        CHECK(WIFSIGNALED(status));
        CHECK(WTERMSIG(status) == sig);
      }
      CHECK(temporaries(d.path.string()) == 0);
      CHECK(read_file(d / "out.csv") == "previous\n");
    }
  }
}

TEST_CASE("class 6: no silent loss and no silent nonsense", "[round2]") {
  TempDir d;
  write_file(d / "good.csv", trial_csv(300));
  SECTION("a previous-day null of 1e308: option (exit 2) or sidecar (exit 3, file:line:column)") {
    const Run opt = sh("estimate good.csv -m A --thigh-previous-null-dps 1e308", d.path);
    CHECK(opt.rc == 2);
    CHECK_THAT(opt.err, ContainsSubstring("previous_null_dps"));
    write_file(d / "good.nulls.csv", "segment,previous_day_null_dps\nthigh,1e308\nshank,0\n");
    const Run side = sh("estimate good.csv -m A", d.path);
    CHECK(side.rc == 3);
    CHECK_THAT(side.err, ContainsSubstring("good.nulls.csv:2:7: previous_day_null_dps = 1e308 is out of range"));
    CHECK(side.out.empty());
  }
  SECTION("a dead accelerometer (both axes 0) is flagged and not used: the knee holds, not 0") {
    std::vector<std::string> rows = lines(trial_csv(400));
    for (std::size_t i = 201; i <= 250; ++i) {  // data rows 200..249
      auto f = split(rows[i]);
      f[4].assign(1, '0');  // not = "0": GCC 12 -Wrestrict false positive
      f[5].assign(1, '0');
      std::string l;
      for (std::size_t k = 0; k < f.size(); ++k) l += (k ? "," : "") + f[k];
      rows[i] = l;
    }
    std::string text;
    for (const auto& l : rows) text += l + "\n";
    write_file(d / "dead.csv", text);
    const Run r = sh("estimate dead.csv -m F", d.path);
    REQUIRE(r.rc == 0);
    CHECK_THAT(r.err, ContainsSubstring("dead.csv:202:"));  // the first dead row (byte column of shank_ax_g)
    CHECK_THAT(r.err, ContainsSubstring(": 50 sample(s) where a cluster's accelerometer reads under 0.05 g"));
    const auto out = lines(r.out);
    for (std::size_t i = 100; i < 400; ++i) {
      const auto f = split(out[i + 1]);
      const auto flags = std::stoul(f[9]);
      const bool dead = i >= 200 && i < 250;
      INFO("row " << i);
      CHECK(((flags & (8u << 16)) != 0) == dead);
      CHECK(std::abs(std::stod(f[1]) - 30.0) < 0.05);
    }
  }
  SECTION("cut-offs below 0.01 Hz are refused, not turned into empty columns") {
    for (const std::string c : {"eval good.csv --cutoffs 1e-10", "eval good.csv --ref-cutoff-hz 1e-7",
                                "eval good.csv --ref-cutoff-hz nan", "eval good.csv --ref-order 9",
                                "noise good.csv --cutoffs 0.001"}) {
      INFO(c);
      const Run r = sh(c, d.path);
      CHECK(r.rc == 2);
    }
  }
  SECTION("the footnote names the reference filter used, through eval and summarize") {
    const Run def = sh("eval good.csv --methods F", d.path);
    REQUIRE(def.rc == 0);
    CHECK_THAT(def.out, ContainsSubstring("reference: goniometer, 2nd-order 2.5 Hz Butterworth"));
    const Run mod = sh("eval good.csv --methods F --ref-cutoff-hz 5 --ref-order 4 --results r.jsonl", d.path);
    REQUIRE(mod.rc == 0);
    CHECK_THAT(mod.out, ContainsSubstring("reference: goniometer, 4th-order 5 Hz Butterworth"));
    const Run sum = sh("summarize r.jsonl", d.path);
    REQUIRE(sum.rc == 0);
    CHECK_THAT(sum.out, ContainsSubstring("reference: goniometer, 4th-order 5 Hz Butterworth"));
    REQUIRE(sh("eval good.csv --methods F --results r2.jsonl", d.path).rc == 0);
    CHECK(sh("summarize r.jsonl r2.jsonl", d.path).rc == 3);  // two reference filters in one table
  }
}

TEST_CASE("class 7: bounded memory for configs, columns and report markers", "[round2]") {
  TempDir d;
  write_file(d / "good.csv", trial_csv(300));
  std::string big = "method = \"F\"\n# " + std::string(2 << 20, 'x') + "\n";
  write_file(d / "big.toml", big);
  const Run c = sh("estimate good.csv --config big.toml", d.path);
  CHECK(c.rc == 2);
  CHECK_THAT(c.err, ContainsSubstring("at most 1048576"));
  CHECK(c.err.size() < 400);

  std::string wide = "t_s";
  for (int k = 0; k < 200000; ++k) wide += ",c" + std::to_string(k);
  write_file(d / "wide.csv", wide + "\n0\n");
  const Run w = sh("estimate wide.csv", d.path);
  CHECK(w.rc == 3);
  CHECK_THAT(w.err, ContainsSubstring("wide.csv:1:"));
  CHECK_THAT(w.err, ContainsSubstring("more than 100000 columns"));

  // 20 minutes still at 100 Hz: methods C and F re-null at every check (12 000 events each).
  write_file(d / "long.csv", trial_csv(120000));
  const Run rep = sh("report long.csv -o r.html --methods E,F", d.path);
  REQUIRE(rep.rc == 0);
  const std::string html = read_file(d / "r.html");
  std::size_t markers = 0;
  for (std::size_t p = html.find("</title></path>"); p != std::string::npos; p = html.find("</title></path>", p + 1)) ++markers;
  CHECK(markers <= 4 * 100);  // at most one per colour and 10 px (a triangle's width) in each plot: 91 measured
  CHECK(html.find(" x") != std::string::npos);
  CHECK(html.size() < 1'000'000);  // 2.4 MB before (11 995 markers); 293 kB one per pixel column; 77 kB measured now
}

TEST_CASE("class 8: eval --keep-going skips a bad trial and writes the rest; without it nothing is written", "[round2]") {
  TempDir d;
  fs::create_directory(d / "batch");
  for (int k = 0; k < 3; ++k) write_file(d / ("batch/t" + std::to_string(k) + ".csv"), trial_csv(300, 20.0 + 5 * k));
  write_file(d / "batch/junk.csv", "this is not a trial\n");
  const Run fast = sh("eval batch -o t.txt --results r.jsonl", d.path);
  CHECK(fast.rc == 3);
  CHECK(!fs::exists(d / "t.txt"));
  CHECK(!fs::exists(d / "r.jsonl"));
  const Run keep = sh("eval batch --keep-going -o t.txt --results r.jsonl", d.path);
  CHECK(keep.rc == 3);
  CHECK_THAT(keep.err, ContainsSubstring("warning: skipped: batch/junk.csv:1:1:"));
  CHECK_THAT(keep.err, ContainsSubstring("1 of 4 trials skipped"));
  CHECK_THAT(read_file(d / "t.txt"), ContainsSubstring("over 3 trials"));
  CHECK(lines(read_file(d / "r.jsonl")).size() == 3);
  // All bad: exit 3 and still nothing written.
  const Run none = sh("eval batch/junk.csv --keep-going -o t2.txt", d.path);
  CHECK(none.rc == 3);
  CHECK(!fs::exists(d / "t2.txt"));
}

TEST_CASE("class 9: messages say what is wrong, where, with the tool's prefix", "[round2]") {
  TempDir d;
  SECTION("t_s in milliseconds") {
    write_file(d / "ms.csv", trial_csv(300, 30.0, 10.0, 100.0, 1000.0));
    const Run r = sh("estimate ms.csv", d.path);
    CHECK(r.rc == 3);
    CHECK_THAT(r.err, ContainsSubstring("ms.csv:2:1: t_s: the median time step is 10 s"));
    CHECK_THAT(r.err, ContainsSubstring("milliseconds"));
    CHECK(r.err.find("init_window_s") == std::string::npos);
    CHECK(sh("eval ms.csv", d.path).rc == 3);
  }
  SECTION("CR-only line ends") {
    std::string t = trial_csv(50);
    for (auto& c : t) c = c == '\n' ? '\r' : c;
    write_file(d / "mac.csv", t);
    const Run r = sh("estimate mac.csv", d.path);
    CHECK(r.rc == 3);
    CHECK_THAT(r.err, ContainsSubstring("mac.csv:1:"));
    CHECK_THAT(r.err, ContainsSubstring("CR-only"));
  }
  SECTION("a NUL in a cell does not cut the message") {
    std::string t = trial_csv(10);
    const auto p = t.find("0.4");
    t.replace(p, 3, std::string("ab\0cd", 5));
    write_file(d / "nul.csv", t);
    const Run r = sh("estimate nul.csv", d.path);
    CHECK(r.rc == 3);
    CHECK_THAT(r.err, ContainsSubstring("found 'ab\\x00cd'"));
  }
  SECTION("CLI11's messages carry the prefix") {
    const Run r = sh("estimate --no-such-option x", d.path);
    CHECK(r.rc == 2);
    CHECK_THAT(r.err, StartsWith("gyrogonio: "));
    CHECK(lines(r.err).size() == 1);
  }
  SECTION("liblcm never speaks for the tool: an unknown provider, a missing log") {
    const Run p = sh("bridge --lcm-url nosuchprovider://x", d.path);
    CHECK(p.rc == 2);
    CHECK_THAT(p.err, StartsWith("gyrogonio: cannot open LCM URL 'nosuchprovider://x'"));
    CHECK(lines(p.err).size() == 1);
    const Run m = sh("bridge --lcm-url file:///nonexistent-dir/none.lcmlog --publish-url memq://", d.path);
    CHECK(m.rc == 4);
    CHECK_THAT(m.err, StartsWith("gyrogonio: cannot open LCM log '/nonexistent-dir/none.lcmlog'"));
    CHECK(lines(m.err).size() == 1);
  }
  SECTION("summarize: negative RMS values and numbers written as strings are input errors") {
    const std::string good = R"({"trial":"a.csv","samples":300,"rate_hz":100,"duration_s":2.99,"rows":[{"row":"F","angle_ref":0.5,"vel_ref":1,"angle_raw":0.5,"vel_raw":1,"angle_true":null,"vel_true":null}]})";
    write_file(d / "ok.jsonl", good + "\n");
    CHECK(sh("summarize ok.jsonl", d.path).rc == 0);
    std::string neg = good;
    neg.replace(neg.find("\"angle_ref\":0.5"), 15, "\"angle_ref\":-0.5");
    write_file(d / "neg.jsonl", neg + "\n");
    const Run n = sh("summarize neg.jsonl", d.path);
    CHECK(n.rc == 3);
    CHECK_THAT(n.err, ContainsSubstring("neg.jsonl:1:1: angle_ref of row \"F\" = -0.5 is out of range"));
    std::string str = good;
    str.replace(str.find("\"vel_ref\":1"), 11, "\"vel_ref\":\"1\"");
    write_file(d / "str.jsonl", str + "\n");
    const Run s = sh("summarize str.jsonl", d.path);
    CHECK(s.rc == 3);
    CHECK_THAT(s.err, ContainsSubstring("vel_ref of row \"F\": expected a number or null, found a string"));
  }
}

TEST_CASE("issue 14 item 6: .csv.gz trials read as their CSV, in every trial-reading command", "[round2]") {
  TempDir d;
  const std::string csv = trial_csv(500);
  write_file(d / "t.csv", csv);
  {
    gzFile g = gzopen((d / "z.csv.gz").c_str(), "wb");
    REQUIRE(g != nullptr);
    REQUIRE(gzwrite(g, csv.data(), static_cast<unsigned>(csv.size())) == static_cast<int>(csv.size()));
    REQUIRE(gzclose(g) == Z_OK);
  }
  write_file(d / "z.nulls.csv", "segment,previous_day_null_dps\nthigh,0.25\nshank,-0.125\n");
  write_file(d / "t.nulls.csv", "segment,previous_day_null_dps\nthigh,0.25\nshank,-0.125\n");
  for (const std::string m : {"A", "F", "robust"}) {
    const Run a = sh("estimate t.csv -m " + m, d.path), b = sh("estimate z.csv.gz -m " + m, d.path);
    REQUIRE(a.rc == 0);
    REQUIRE(b.rc == 0);
    CHECK(a.out == b.out);
  }
  // Method A takes the sidecar's null (the x.nulls.csv of x.csv.gz).
  CHECK(split(lines(sh("estimate z.csv.gz -m A", d.path).out)[1])[7] == "0.250000");
  // From a pipe, compressed.
  CHECK(sh("estimate - -m F", d.path, "<z.csv.gz").out == sh("estimate t.csv -m F", d.path).out);
  // Directories find them; eval, noise, report, fit-chain, replay read them.
  fs::create_directory(d / "dir");
  fs::copy_file(d / "z.csv.gz", d / "dir/z.csv.gz");
  const Run e = sh("eval dir --methods F", d.path);
  CHECK(e.rc == 0);
  CHECK_THAT(e.out, ContainsSubstring("over 1 trial"));
  CHECK(sh("noise z.csv.gz", d.path).rc == 0);
  CHECK(sh("report z.csv.gz -o r.html --methods F", d.path).rc == 0);
  CHECK(sh("replay z.csv.gz --lcm-url memq:// --speed 0", d.path).rc == 0);
  // A truncated or corrupt stream is an input error.
  const std::string gz = read_file(d / "z.csv.gz");
  write_file(d / "cut.csv.gz", gz.substr(0, gz.size() / 2));
  const Run cut = sh("estimate cut.csv.gz", d.path);
  CHECK(cut.rc == 3);
  CHECK_THAT(cut.err, ContainsSubstring("truncated"));
  std::string bad = gz;
  for (std::size_t k = 20; k < 60; ++k) bad[k] = static_cast<char>(bad[k] ^ 0x5A);
  write_file(d / "bad.csv.gz", bad);
  const Run b = sh("estimate bad.csv.gz", d.path);
  no_signal(b);
  CHECK(b.rc == 3);
}
