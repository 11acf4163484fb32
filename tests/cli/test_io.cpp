// SPDX-License-Identifier: MIT
// In-process tests of tools/io (CSV, trials, calibration, atomic output) and of the results
// file round trip used by `eval --results` / `summarize`.
#include "cli_support.hpp"

#include "cli/common.hpp"
#include "cli/results.hpp"
#include "io/calibration.hpp"
#include "io/csv.hpp"
#include "io/output.hpp"
#include "io/plausibility.hpp"
#include "io/trial.hpp"

#include <gyrogonio/methods.hpp>

#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <type_traits>
#include <vector>

using namespace gyrogonio;
using Catch::Approx;
using Catch::Matchers::ContainsSubstring;
using clitest::TempDir;
using clitest::write_file;

TEST_CASE("parse_double accepts what the documentation says and nothing else", "[io][csv]") {
  double v = 0;
  SECTION("numbers") {
    CHECK((io::parse_double("1.5", v) && v == 1.5));
    CHECK((io::parse_double("+2e3", v) && v == 2000.0));
    CHECK((io::parse_double("-.25", v) && v == -0.25));
    CHECK((io::parse_double("7", v) && v == 7.0));
    CHECK((io::parse_double("1e-400", v) && v == 0.0));
    CHECK((io::parse_double("1e400", v) && std::isinf(v)));
  }
  SECTION("non-finite and missing") {
    CHECK((io::parse_double("nan", v) && std::isnan(v)));
    CHECK((io::parse_double("NaN", v) && std::isnan(v)));
    CHECK((io::parse_double("-inf", v) && std::isinf(v) && v < 0));
    CHECK((io::parse_double("Infinity", v) && std::isinf(v)));
    CHECK((io::parse_double("", v) && std::isnan(v)));
  }
  SECTION("garbage") {
    for (const char* s : {"abc", "1.5x", "--1", "+-1", "1,5", "0x10", "nan(1)", "e5", " 1"}) {
      INFO(s);
      CHECK_FALSE(io::parse_double(s, v));
    }
  }
  SECTION("round trip of random doubles") {
    std::mt19937_64 rng{42};
    std::uniform_real_distribution<double> u(-1e6, 1e6);
    for (int i = 0; i < 1000; ++i) {
      const double x = u(rng);
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.17g", x);
      REQUIRE(io::parse_double(buf, v));
      CHECK(v == x);
    }
  }
}

TEST_CASE("CsvReader handles BOM, CRLF, blanks, quotes and long files", "[io][csv]") {
  TempDir d;
  SECTION("BOM, CRLF, blank lines, spaces and quotes") {
    write_file(d / "a.csv", "\xEF\xBB\xBF" "a, b ,\"c,d\"\r\n\r\n1, 2 ,\"x\"\"y\"\r\n  \r\n3,4,5");
    io::CsvReader r(d / "a.csv");
    REQUIRE(r.header() == std::vector<std::string>{"a", "b", "c,d"});
    std::vector<std::string_view> f;
    REQUIRE(r.next(f));
    CHECK(r.line() == 3);
    CHECK(f[0] == "1");
    CHECK(f[1] == "2");
    CHECK(f[2] == "x\"y");
    CHECK(r.column(1) == 4);
    REQUIRE(r.next(f));
    CHECK(r.line() == 5);
    CHECK(f[2] == "5");
    CHECK_FALSE(r.next(f));
  }
  SECTION("ragged rows are errors with line and column") {
    write_file(d / "r.csv", "a,b,c\n1,2,3\n1,2\n");
    io::CsvReader r(d / "r.csv");
    std::vector<std::string_view> f;
    REQUIRE(r.next(f));
    try {
      r.next(f);
      FAIL("no error");
    } catch (const io::InputError& e) {
      CHECK(e.line() == 3);
      CHECK(e.column() == 4);
      CHECK_THAT(e.what(), ContainsSubstring("ragged row: 2 field(s), the header has 3"));
    }
  }
  SECTION("rows spanning many buffer refills keep their line numbers") {
    std::string text = "t,x\n";
    for (int i = 0; i < 20000; ++i) text += std::to_string(i) + "," + std::to_string(i * 0.5) + "\n";
    write_file(d / "big.csv", text);
    io::CsvReader r(d / "big.csv", 4096);  // the smallest buffer: forces refills and carries
    std::vector<std::string_view> f;
    int i = 0;
    double v = 0;
    while (r.next(f)) {
      REQUIRE(io::parse_double(f[1], v));
      REQUIRE(v == i * 0.5);
      REQUIRE(r.line() == static_cast<std::size_t>(i + 2));
      ++i;
    }
    CHECK(i == 20000);
  }
  SECTION("a line longer than the buffer grows it") {
    std::string text = "a,b\n" + std::string(10000, '7') + ",1\n";
    write_file(d / "long.csv", text);
    io::CsvReader r(d / "long.csv", 4096);
    std::vector<std::string_view> f;
    REQUIRE(r.next(f));
    CHECK(f[0].size() == 10000);
  }
}

namespace {
const char* kHeader = "t_s,thigh_ax_g,thigh_ay_g,thigh_gz_dps,shank_ax_g,shank_ay_g,shank_gz_dps";
}

TEST_CASE("TrialStream converts units, maps columns and axes, applies tilt offsets", "[io][trial]") {
  TempDir d;
  SECTION("canonical") {
    write_file(d / "c.csv", std::string(kHeader) + ",extra\n0,1,0,2,0.5,-0.5,3,9\n0.01,1,0,2,0.5,-0.5,3,9\n");
    io::TrialStream s(d / "c.csv", {});
    io::TrialRow r;
    REQUIRE(s.next(r));
    CHECK(r.thigh.ax_g == 1.0);
    CHECK(r.shank.gz_dps == 3.0);
    CHECK(std::isnan(r.ref_knee_deg));
    CHECK_FALSE(s.has(io::kRefKnee));
  }
  SECTION("m/s², rad/s, renamed columns and a remounted cluster") {
    write_file(d / "m.csv", "time,gx,a1,a2,s_ax,s_ay,s_gz\n0,0.5,9.80665,-4.903325,0,0,1\n");
    io::TrialOptions o;
    o.column_map = io::parse_column_map({"t_s=time", "thigh_gz_dps=gx", "thigh_ax_g=a1", "thigh_ay_g=a2",
                                         "shank_ax_g=s_ax", "shank_ay_g=s_ay", "shank_gz_dps=s_gz"});
    o.accel_unit = io::AccelUnit::kMps2;
    o.gyro_unit = io::GyroUnit::kRads;
    o.thigh_axes = AxisMap::parse("x=-ay,y=ax,z=-gz");
    io::TrialStream s(d / "m.csv", o);
    io::TrialRow r;
    REQUIRE(s.next(r));
    CHECK(r.thigh.ax_g == Approx(0.5));    // x = −ay = 4.903325 m/s² = 0.5 g
    CHECK(r.thigh.ay_g == Approx(1.0));    // y = ax = 1 g
    CHECK(r.thigh.gz_dps == Approx(-0.5 * 180 / std::numbers::pi));
    CHECK(r.shank.gz_dps == Approx(180 / std::numbers::pi));
  }
  SECTION("a static tilt offset is subtracted from the accelerometer tilt") {
    const double theta = 30.0, offset = 12.0;
    const double r0 = (theta + offset) * std::numbers::pi / 180;
    char line[256];
    std::snprintf(line, sizeof line, "0,%.17g,%.17g,0,1,0,0\n", std::cos(r0), -std::sin(r0));
    write_file(d / "o.csv", std::string(kHeader) + "\n" + line);
    io::TrialOptions o;
    o.thigh_tilt_offset_deg = offset;
    io::TrialStream s(d / "o.csv", o);
    io::TrialRow r;
    REQUIRE(s.next(r));
    CHECK(accel_tilt_deg(r.thigh.ax_g, r.thigh.ay_g) == Approx(theta).margin(1e-9));
    CHECK(std::hypot(r.thigh.ax_g, r.thigh.ay_g) == Approx(1.0));
  }
  SECTION("errors and tolerated problems") {
    write_file(d / "dup.csv", std::string(kHeader) + ",t_s\n");
    CHECK_THROWS_WITH(io::TrialStream(d / "dup.csv", {}), ContainsSubstring("duplicate column 't_s'"));
    write_file(d / "two.csv", "t_s,a,b,c,d,e\n");
    io::TrialOptions o;
    o.column_map = io::parse_column_map({"thigh_ax_g=a", "thigh_ay_g=a"});
    CHECK_THROWS_WITH(io::TrialStream(d / "two.csv", o), ContainsSubstring("missing column"));
    CHECK_THROWS_AS(io::parse_column_map({"nonsense=x"}), std::invalid_argument);
    CHECK_THROWS_AS(io::parse_column_map({"t_s"}), std::invalid_argument);
    write_file(d / "t.csv", std::string(kHeader) + "\n0,1,0,0,1,0,0\n1,1,0,nan,1,0,0\n2,1,0,0,1,0,0\n1.5,1,0,0,1,0,0\n");
    io::TrialStream s(d / "t.csv", {});
    io::TrialRow r;
    REQUIRE(s.next(r));
    REQUIRE(s.next(r));
    REQUIRE(s.next(r));
    CHECK(s.stats().nonfinite == 1);
    CHECK(s.stats().gaps == 2);
    CHECK(s.stats().max_gap_s == 1.0);
    try {
      s.next(r);
      FAIL("no error");
    } catch (const io::InputError& e) {
      CHECK(e.line() == 5);
      CHECK(e.column() == 1);
    }
  }
}

TEST_CASE("reading lab files: delimiter, units row, time unit, repeated time, named columns", "[io][trial]") {
  TempDir d;
  SECTION("the delimiter is the header's most frequent of , ; tab, or the one given") {
    write_file(d / "semi.csv", "t_s;thigh_ax_g;thigh_ay_g;thigh_gz_dps;shank_ax_g;shank_ay_g;shank_gz_dps\r\n"
                               "0;1;0;2;0.5;-0.5;3\r\n0.01;1;0;2;0.5;-0.5;3\r\n");
    io::TrialStream s(d / "semi.csv", {});
    io::TrialRow r;
    REQUIRE(s.next(r));
    CHECK(r.shank.gz_dps == 3.0);
    write_file(d / "tab.csv", "t_s\tthigh_ax_g\tthigh_ay_g\tthigh_gz_dps\tshank_ax_g\tshank_ay_g\tshank_gz_dps\n"
                              "0\t1\t\t2\t0.5\t-0.5\t3\n");
    io::TrialStream t(d / "tab.csv", {});
    REQUIRE(t.next(r));
    CHECK(std::isnan(r.thigh.ay_g));  // an empty cell between two tabs, not a trimmed blank
    CHECK(r.shank.ax_g == 0.5);
    io::TrialOptions comma;
    comma.delimiter = io::Delimiter::kComma;
    CHECK_THROWS_WITH(io::TrialStream(d / "semi.csv", comma), ContainsSubstring("missing column 't_s'"));
    // A quoted ; inside a comma-separated header does not count.
    io::CsvReader q(d / "semi.csv", io::CsvOptions{io::Delimiter::kAuto, io::UnitsRow::kNone});
    CHECK(q.delimiter() == ';');
    write_file(d / "q.csv", "\"a;b;c\",d\n1,2\n");
    CHECK(io::CsvReader(d / "q.csv", io::CsvOptions{io::Delimiter::kAuto, io::UnitsRow::kNone}).delimiter() == ',');
    CHECK_THROWS_AS(io::parse_delimiter("|"), std::invalid_argument);
  }
  SECTION("a units row: detected when no cell is a number, or skipped when told") {
    write_file(d / "u.csv", std::string(kHeader) + "\ns,g,g,deg/s,g,g,\n0,1,0,2,0.5,-0.5,3\n0.01,1,0,2,0.5,-0.5,3\n");
    io::TrialStream s(d / "u.csv", {});
    io::TrialRow r;
    REQUIRE(s.next(r));
    CHECK(r.t_s == 0.0);
    CHECK(s.stats().units_row == d / "u.csv" + ":2");
    CHECK(s.stats().units_row_text == "s,g,g,deg/s,g,g,");
    // A data row with one bad cell is not a units row: it is an error at that cell.
    write_file(d / "b.csv", std::string(kHeader) + "\n0,x,0,2,0.5,-0.5,3\n");
    io::TrialStream b(d / "b.csv", {});
    CHECK_THROWS_WITH(b.next(r), ContainsSubstring("b.csv:2:3: thigh_ax_g: expected a number, found 'x'"));
    // Off (a plain CsvReader): the row is data.
    io::TrialOptions none;
    none.units_row = io::UnitsRow::kNone;
    io::TrialStream n(d / "u.csv", none);
    CHECK_THROWS_WITH(n.next(r), ContainsSubstring("u.csv:2:1: t_s: expected a number, found 's'; a units row"));
    // Told: the row is skipped whatever it holds (here numbers: a row of scale factors).
    write_file(d / "k.csv", std::string(kHeader) + "\n1,2,3,4,5,6,7\n0,1,0,2,0.5,-0.5,3\n");
    io::TrialOptions skip;
    skip.units_row = io::UnitsRow::kSkip;
    io::TrialStream k(d / "k.csv", skip);
    REQUIRE(k.next(r));
    CHECK(r.t_s == 0.0);
    REQUIRE_FALSE(k.next(r));
  }
  SECTION("--time-unit ms and us divide the time column") {
    write_file(d / "ms.csv", std::string(kHeader) + "\n2999,1,0,0,1,0,0\n3000,1,0,0,1,0,0\n");
    for (auto [unit, scale] : {std::pair{io::TimeUnit::kMs, 1e3}, std::pair{io::TimeUnit::kUs, 1e6}}) {
      io::TrialOptions o;
      o.time_unit = unit;
      io::TrialStream s(d / "ms.csv", o);
      io::TrialRow r;
      REQUIRE(s.next(r));
      CHECK(r.t_s == 2999.0 / scale);  // correctly rounded, as "2.999" would be read
    }
    io::TrialOptions o;
    o.time_unit = io::TimeUnit::kMs;
    io::TrialStream s(d / "ms.csv", o);
    io::TrialRow r;
    REQUIRE(s.next(r));
    CHECK(r.t_s == 2.999);
  }
  SECTION("a repeated time stamp is dropped and counted; going back is an error either way") {
    write_file(d / "r.csv", std::string(kHeader) + "\n0,1,0,0,1,0,0\n0.01,1,0,1,1,0,0\n0.010000,1,0,9,1,0,0\n"
                                                  "0.01,1,0,9,1,0,0\n0.02,1,0,2,1,0,0\n");
    io::TrialStream s(d / "r.csv", {});
    io::TrialRow r;
    std::vector<double> gz;
    while (s.next(r)) gz.push_back(r.thigh.gz_dps);
    CHECK(gz == std::vector<double>{0, 1, 2});  // the later rows of a repeated time go
    CHECK(s.stats().repeated_time == 2);
    CHECK(s.stats().first_repeated_time == d / "r.csv" + ":4:1");
    const auto w = io::describe(s.stats(), {});
    CHECK_THAT(w.at(0), ContainsSubstring("r.csv:4:1: 2 row(s) whose time repeats"));
    io::TrialOptions e;
    e.repeated_time = io::RepeatedTime::kError;
    io::TrialStream x(d / "r.csv", e);
    REQUIRE(x.next(r));
    REQUIRE(x.next(r));
    CHECK_THROWS_WITH(x.next(r), ContainsSubstring("r.csv:4:1: t_s: time must increase strictly"));
    write_file(d / "back.csv", std::string(kHeader) + "\n0,1,0,0,1,0,0\n0.01,1,0,1,1,0,0\n0.005,1,0,9,1,0,0\n");
    io::TrialStream b(d / "back.csv", {});
    REQUIRE(b.next(r));
    REQUIRE(b.next(r));
    CHECK_THROWS_WITH(b.next(r), ContainsSubstring("back.csv:4:1: t_s: time must increase strictly"));
  }
  SECTION("warnings name the column, as the file calls it and as read") {
    write_file(d / "n.csv", "time,A,B,C,D,E,F\n0,1,0,2,0.5,-0.5,3\n0.01,1,,2,0.5,-0.5,3\n");
    io::TrialOptions o;
    o.column_map = io::parse_column_map({"t_s=time", "thigh_ax_g=A", "thigh_ay_g=B", "thigh_gz_dps=C",
                                         "shank_ax_g=D", "shank_ay_g=E", "shank_gz_dps=F"});
    io::TrialStream s(d / "n.csv", o);
    io::TrialRow r;
    while (s.next(r)) {
    }
    const auto w = io::describe(s.stats(), o);
    REQUIRE_FALSE(w.empty());
    CHECK_THAT(w[0], ContainsSubstring("n.csv:3:8: 1 empty, NaN or Inf sensor value(s), first here in column 'B' (thigh_ay_g)"));
  }
}

TEST_CASE("a TrialRow is the knee's sample: update(row) is update(t, thigh, shank)", "[io][trial][sample]") {
  static_assert(std::is_base_of_v<KneeSample<double>, io::TrialRow>);
  const std::string path = std::string(GYROGONIO_SOURCE_DIR) + "/data/fes_sit_stand_sit_01.csv";
  const io::Trial whole = io::load_trial(path, {});
  io::TrialStream s(path, {});
  AnyKneeEstimator<double> by_row(Method::F, KneeParams{}, 100.0), by_parts = by_row;
  io::TrialRow r;
  std::size_t i = 0, differing = 0;
  while (s.next(r)) {
    const KneeOutput<double> a = by_row.update(r), b = by_parts.update(r.t_s, r.thigh, r.shank);
    if (std::memcmp(&a.knee_deg, &b.knee_deg, sizeof(double)) != 0 ||
        std::memcmp(&a.knee_vel_dps, &b.knee_vel_dps, sizeof(double)) != 0 || a.flags != b.flags)
      ++differing;
    REQUIRE(i < whole.size());
    const KneeSample<double> w = whole.sample(i++);  // the whole trial's row i is the streamed one
    CHECK(std::memcmp(&w.t_s, &r.t_s, sizeof(double)) == 0);
    CHECK(std::memcmp(&w.thigh, &r.thigh, sizeof w.thigh) == 0);
    CHECK(std::memcmp(&w.shank, &r.shank, sizeof w.shank) == 0);
  }
  CHECK(i == whole.size());
  CHECK(differing == 0);
}

namespace {
/// A standing (then sitting) subject, analytically: the thigh rotates from 0 to -90 deg in 1 s at
/// constant rate, the shank stays vertical; 100 Hz, 6 s. Readings in g and deg/s, segment axes
/// (conventions.md), then scaled or turned as a wrong option would.
std::vector<std::string> check_samples(double accel_scale, double gyro_scale, double gyro_sign, double thigh_offset_deg,
                                       double time_scale = 1.0) {
  io::PlausibilityCheck c;
  for (int i = 0; i <= 600; ++i) {
    const double t = i * 0.01;
    const double rate = t >= 2.0 && t < 3.0 ? -90.0 : 0.0;
    const double tilt = t < 2.0 ? 0.0 : (t < 3.0 ? -90.0 * (t - 2.0) : -90.0);
    const double a = (tilt + thigh_offset_deg) * std::numbers::pi / 180.0;
    const ClusterSample<double> thigh{accel_scale * std::cos(a), -accel_scale * std::sin(a), gyro_sign * gyro_scale * rate};
    const ClusterSample<double> shank{accel_scale, 0.0, 0.0};
    c.add(t * time_scale, thigh, shank);
  }
  return c.findings("x.csv");
}
}  // namespace

TEST_CASE("PlausibilityCheck: one warning per wrong unit or axis, none when right", "[io][plausibility]") {
  CHECK(check_samples(1.0, 1.0, 1.0, 0.0).empty());
  const auto mps2 = check_samples(kStandardGravity_mps2, 1.0, 1.0, 0.0);
  REQUIRE(mps2.size() == 1);
  CHECK_THAT(mps2[0], ContainsSubstring("--accel-unit mps2"));
  const auto g_as_mps2 = check_samples(1.0 / kStandardGravity_mps2, 1.0, 1.0, 0.0);
  REQUIRE(g_as_mps2.size() == 1);
  CHECK_THAT(g_as_mps2[0], ContainsSubstring("--accel-unit g"));
  const auto rads = check_samples(1.0, std::numbers::pi / 180.0, 1.0, 0.0);  // rad/s read as deg/s
  REQUIRE(rads.size() == 1);
  CHECK_THAT(rads[0], ContainsSubstring("--gyro-unit rads"));
  CHECK_THAT(rads[0], ContainsSubstring("thigh"));
  const auto dps = check_samples(1.0, 180.0 / std::numbers::pi, 1.0, 0.0);  // deg/s read as rad/s
  REQUIRE(dps.size() == 1);
  CHECK_THAT(dps[0], ContainsSubstring("--gyro-unit dps"));
  const auto flipped = check_samples(1.0, 1.0, -1.0, 0.0);
  REQUIRE(flipped.size() == 1);
  CHECK_THAT(flipped[0], ContainsSubstring("--thigh-axes with z=-gz"));
  const auto turned = check_samples(1.0, 1.0, 1.0, 90.0);  // the thigh board turned: +90 deg standing
  REQUIRE(turned.size() == 1);
  CHECK_THAT(turned[0], ContainsSubstring("thigh 90.0 deg"));
  CHECK_THAT(turned[0], ContainsSubstring("--thigh-axes"));
  const auto ms = check_samples(1.0, 1.0, 1.0, 0.0, 1000.0);  // 100 Hz in ms read as s (only the rate is judged)
  REQUIRE_FALSE(ms.empty());
  CHECK_THAT(ms[0], ContainsSubstring("--time-unit ms reads it as 100 Hz"));
  // A trial too short to tell, or with no motion, says nothing about the gyro.
  io::PlausibilityCheck empty;
  CHECK(empty.findings("x").empty());
}

TEST_CASE("load_trial reads optional columns, the nulls sidecar, and dispatches on extension", "[io][trial]") {
  TempDir d;
  write_file(d / "x.csv", std::string(kHeader) + ",ref_knee_deg,fes\n0,1,0,0,1,0,0,5,1\n0.01,1,0,0,1,0,0,6,1\n");
  write_file(d / "x.nulls.csv", "segment,previous_day_null_dps\nthigh,0.25\nshank,-1.5\n");
  const io::Trial t = io::load_trial(d / "x.csv", {});
  CHECK(t.size() == 2);
  CHECK(t.ref_knee_deg == std::vector<double>{5, 6});
  CHECK(t.fes == std::vector<double>{1, 1});
  CHECK_FALSE(t.has_truth());
  CHECK(t.thigh_previous_null_dps == 0.25);
  CHECK(t.shank_previous_null_dps == -1.5);
  CHECK(t.sample_rate_hz() == Approx(100.0));
  CHECK(io::is_trial_file("a/b.csv"));
  CHECK_FALSE(io::is_trial_file("a/b.nulls.csv"));
  CHECK_FALSE(io::is_trial_file("a/b.testlog"));
  io::register_trial_loader(".testlog", [](const std::string& p, const io::TrialOptions&) {
    io::Trial tr;
    tr.path = p;
    tr.t_s = {0, 1};
    tr.thigh = tr.shank = {{1, 0, 0}, {1, 0, 0}};
    return tr;
  });
  CHECK(io::is_trial_file("a/b.testlog"));
  CHECK(io::load_trial("whatever.testlog", {}).t_s.size() == 2);
}

TEST_CASE("calibration files round-trip and are validated", "[io][calibration]") {
  TempDir d;
  io::Calibration c;
  c.at(gyrogonio::Cluster::kThigh, io::Axis::kAx) = AxisCalibration::from_plus_minus_1g(2650.0, 1450.0);
  c.at(gyrogonio::Cluster::kShank, io::Axis::kGz) = AxisCalibration{2048.0, 1.1};
  write_file(d / "c.csv", io::format_calibration(c));
  const io::Calibration r = io::read_calibration(d / "c.csv");
  CHECK(r.at(gyrogonio::Cluster::kThigh, io::Axis::kAx).offset == 2050.0);
  CHECK(r.at(gyrogonio::Cluster::kThigh, io::Axis::kAx).scale == 600.0);
  CHECK(r.at(gyrogonio::Cluster::kShank, io::Axis::kGz).scale == 1.1);
  CHECK(r.apply(gyrogonio::Cluster::kThigh, {2650.0, 0.0, 0.0}).ax_g == 1.0);
  write_file(d / "bad.csv", "cluster,axis,offset,scale\nknee,ax,0,1\n");
  CHECK_THROWS_WITH(io::read_calibration(d / "bad.csv"), ContainsSubstring("bad.csv:2:1: expected cluster"));
}

TEST_CASE("AtomicOutput never leaves a partial file over an existing one", "[io][output]") {
  TempDir d;
  const std::string p = d / "out.csv";
  write_file(p, "precious\n");
  {
    io::AtomicOutput o(p);
    o.write("half a fi");
    // destroyed without commit(), as when an exception unwinds
  }
  CHECK(clitest::read_file(p) == "precious\n");
  {
    io::AtomicOutput o(p);
    o.write("new\n");
    o.commit();
  }
  CHECK(clitest::read_file(p) == "new\n");
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : clitest::fs::directory_iterator(d.path)) ++files;
  CHECK(files == 1);  // no temporaries left behind
  CHECK_THROWS_AS(io::AtomicOutput(d / "no/such/dir/x.csv"), io::IoError);
  SECTION("a symbolic link keeps pointing at its file, which gets the new content") {
    clitest::fs::create_symlink(p, d / "link.csv");
    io::write_file_atomically(d / "link.csv", "via link\n");
    CHECK(clitest::fs::is_symlink(d / "link.csv"));
    CHECK(clitest::read_file(p) == "via link\n");
  }
  SECTION("a device is written, never replaced") {
    io::write_file_atomically("/dev/null", "discarded\n");
    CHECK(clitest::fs::is_character_file("/dev/null"));
  }
}

TEST_CASE("results lines round-trip exactly", "[cli][results]") {
  TempDir d;
  gyrogonio::TrialResult r;
  r.trial = "dir/with \"quote\".csv";
  r.samples = 1234;
  r.rate_hz = 100.0;
  r.duration_s = 12.33;
  std::mt19937_64 rng{7};
  std::uniform_real_distribution<double> u(0, 50);
  for (const char* name : {"A", "F", "acc@2.5", "gonio"}) {
    gyrogonio::RowResult row;
    row.row = name;
    for (int k = 0; k < gyrogonio::kMetricCount; ++k) gyrogonio::set_metric(row, k, k == 5 ? NAN : u(rng));
    r.rows.push_back(row);
  }
  write_file(d / "r.jsonl", cli::to_json_line(r) + "\n\n" + cli::to_json_line(r) + "\n");
  const auto back = cli::read_json_lines(d / "r.jsonl");
  REQUIRE(back.size() == 2);
  CHECK(back[0].trial == r.trial);
  CHECK(back[0].samples == r.samples);
  REQUIRE(back[0].rows.size() == r.rows.size());
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    CHECK(back[1].rows[i].row == r.rows[i].row);
    for (int k = 0; k < 5; ++k) CHECK(gyrogonio::metric(back[1].rows[i], k) == gyrogonio::metric(r.rows[i], k));
    CHECK(std::isnan(back[1].rows[i].vel_true));
  }
  write_file(d / "bad.jsonl", "{\"trial\":1}\n");
  CHECK_THROWS_AS(cli::read_json_lines(d / "bad.jsonl"), io::InputError);
}

TEST_CASE("append_fixed6 prints exactly what printf %.6f prints, but never -0.000000", "[cli][format]") {
  std::mt19937_64 rng(7);
  std::vector<double> values = {0.0, -0.0, 1e-7, -1e-7, 4.9999995e-7, -4.9999995e-7, 5e-7, 0.5, 0.0000005,
                                0.1234565, 2.5e-6, 1.0 / 3.0, 999999.9999995, 1e11, -1e11, 1e12, 3e15, -1e300,
                                1e300, 123456.0000005, -88.600442, std::numeric_limits<double>::denorm_min(),
                                std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  std::uniform_real_distribution<double> mant(-1.0, 1.0);
  std::uniform_int_distribution<int> ex(-9, 13);
  for (int i = 0; i < 200000; ++i) values.push_back(mant(rng) * std::pow(10.0, ex(rng)));
  // Exact ties of the sixth decimal and their neighbours: k/2 * 1e-6 rounded to double.
  for (int k = 1; k < 20001; k += 2) {
    const double t = k * 0.5e-6;
    values.push_back(t);
    values.push_back(std::nextafter(t, 0.0));
    values.push_back(std::nextafter(t, 1.0));
    values.push_back(-t);
  }
  int bad = 0;
  for (double v : values) {
    fmt::memory_buffer b;
    gyrogonio::cli::append_fixed6(b, v);
    char ref[512];
    std::snprintf(ref, sizeof ref, "%.6f", v);
    // A negative value that rounds to zero is printed as zero (issue 16: `-0.000000` in outputs).
    const std::string want = std::string(ref) == "-0.000000" ? "0.000000" : ref;
    if (std::string(b.data(), b.size()) != want) {
      if (++bad < 5) UNSCOPED_INFO(fmt::format("{:a}: got {} expected {}", v, std::string(b.data(), b.size()), ref));
    }
  }
  CHECK(bad == 0);
  for (double v : {-0.0, -1e-7, -4.9999995e-7, -1e-300}) {
    fmt::memory_buffer b;
    gyrogonio::cli::append_fixed6(b, v);
    CHECK(std::string(b.data(), b.size()) == "0.000000");
  }
}

TEST_CASE("a CSV file rejected at its header is closed again (no descriptor leak)", "[cli][io]") {
  // Found by fuzz_calibration: the reader threw from its constructor after fopen, so its
  // destructor never ran and every empty or header-less file kept a descriptor open.
  TempDir d;
  write_file(d / "empty.csv", "");
  write_file(d / "blank.csv", "\n  \n");
  write_file(d / "badhdr.csv", "t_s,,x\n1,2,3\n");
  auto open_fds = [] {
    long n = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) ++n;
    return n;
  };
  const long before = open_fds();
  for (int i = 0; i < 200; ++i) {
    for (const char* f : {"empty.csv", "blank.csv", "badhdr.csv"}) {
      CHECK_THROWS_AS(gyrogonio::io::CsvReader(d / f), gyrogonio::io::InputError);
    }
  }
  CHECK(open_fds() == before);
}

TEST_CASE("row keys: the library spells a cut-off as eval's fmt \"{}\" did", "[cli][eval]") {
  // Every cut-off eval accepts (cli::kMinCutoffHz up to half of io::kMaxDataRateHz), random and round.
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> log10_hz(std::log10(cli::kMinCutoffHz), std::log10(0.5 * io::kMaxDataRateHz));
  std::vector<double> cuts = {0.01, 0.015, 0.1, 1.0, 1.5, 2.5, 5.0, 10.0, 12.25, 100.0, 1000.0, 10000.0, 20000.0, 49999.5};
  for (int i = 0; i < 20000; ++i) {
    const double c = std::pow(10.0, log10_hz(rng));
    cuts.push_back(c);
    cuts.push_back(std::round(c * 100.0) / 100.0);
  }
  for (double c : cuts) {
    INFO(c);
    REQUIRE(gyrogonio::row_key("acc", c) == fmt::format("acc@{}", c));
    REQUIRE(gyrogonio::split_row_key(gyrogonio::row_key("gonio", c)).second == c);
  }
}
