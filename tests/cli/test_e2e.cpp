// SPDX-License-Identifier: MIT
// End-to-end tests of the gyrogonio binary on analytic trials: numbers are checked against values
// computed here from the analytic signals, never against the tool's own earlier output.
#include "cli_support.hpp"

#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <algorithm>
#include <set>

using Catch::Approx;
using Catch::Matchers::ContainsSubstring;
using namespace clitest;

namespace {

/// eval --format csv: (scope,row,metric) → value; "mean" rows also give sd and n.
struct EvalCsv {
  std::map<std::string, double> value, sd;
  double get(const std::string& scope, const std::string& row, const std::string& metric) const {
    const auto it = value.find(scope + "|" + row + "|" + metric);
    return it == value.end() ? std::nan("") : it->second;
  }
};

EvalCsv parse_eval_csv(const std::string& text) {
  EvalCsv e;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  REQUIRE(line == "scope,row,metric,value,sd,n,p_vs_best,significant");
  while (std::getline(in, line)) {
    const auto f = split(line);
    REQUIRE(f.size() == 8);
    const std::string key = f[0] + "|" + f[1] + "|" + f[2];
    e.value[key] = to_double(f[3]);
    e.sd[key] = to_double(f[4]);
  }
  return e;
}

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double sd_of(const std::vector<double>& v) {
  const double m = mean_of(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

std::string trial_path(const TempDir& d, int i) {
  std::string name = "trial";
  name += std::to_string(i);
  name += ".csv";
  return d / name;
}

}  // namespace

TEST_CASE("estimate follows the analytic knee angle and velocity", "[e2e][estimate]") {
  TempDir d;
  Analytic a;
  write_file(d / "t.csv", a.csv());
  const auto truth = a.samples();
  for (const char* m : {"B", "C", "E", "F"}) {
    SECTION(std::string("method ") + m) {
      const Run r = run({"estimate", d / "t.csv", "-m", m, "-o", d / "out.csv"}, d.path.string());
      REQUIRE(r.rc == 0);
      CHECK(r.err.empty());
      const Csv c = parse_csv(read_file(d / "out.csv"));
      REQUIRE(c.names == std::vector<std::string>{"t_s", "knee_deg", "knee_vel_dps", "thigh_tilt_deg", "shank_tilt_deg",
                                                  "thigh_rate_dps", "shank_rate_dps", "thigh_null_dps",
                                                  "shank_null_dps", "flags"});
      REQUIRE(c.rows() == truth.size());
      double max_angle = 0, max_vel = 0;
      for (std::size_t k = 60; k < truth.size(); ++k) {  // after the 0.5 s initialisation
        max_angle = std::max(max_angle, std::abs(c["knee_deg"][k] - truth[k].knee));
        max_vel = std::max(max_vel, std::abs(c["knee_vel_dps"][k] - truth[k].knee_rate));
        REQUIRE(c["t_s"][k] == truth[k].t);
      }
      // The rectangle rule of eq. (4) lags a 59 °/s peak by about half a sample. Auto-nulling
      // (C, F) also re-nulls in the slow first and last instants of the move, where the
      // accelerometer tilt varies by less than sigma over 0.45 s: a known cost of eq. (6).
      const bool auto_null = std::string(m) == "C" || std::string(m) == "F";
      CHECK(max_angle < (auto_null ? 2.0 : 0.5));
      CHECK(max_vel < (auto_null ? 1.0 : 0.05));
      // The start-of-trial null is the gyro offset (eq. 3 over a still window).
      CHECK(c["thigh_null_dps"][100] == Approx(a.thigh_offset_dps).margin(1e-4));
      CHECK(c["shank_null_dps"][100] == Approx(a.shank_offset_dps).margin(1e-4));
    }
  }
  SECTION("method A drifts by its un-nulled offset; the nulls sidecar removes it") {
    auto knee_error_at_end = [&](bool sidecar) {
      if (sidecar) write_file(d / "t.nulls.csv", "segment,previous_day_null_dps\nthigh,0.8\nshank,-0.5\n");
      const Run r = run({"estimate", d / "t.csv", "-m", "A", "-o", d / "a.csv"}, d.path.string());
      REQUIRE(r.rc == 0);
      const Csv c = parse_csv(read_file(d / "a.csv"));
      return c["knee_deg"].back() - truth.back().knee;
    };
    // Knee drift = (shank offset − thigh offset) · (t_end − t_init).
    const double expected = (a.shank_offset_dps - a.thigh_offset_dps) * (truth.back().t - 0.5);
    CHECK(knee_error_at_end(false) == Approx(expected).margin(0.3));
    CHECK(std::abs(knee_error_at_end(true)) < 0.2);
  }
  SECTION("included convention is 180 - flexion, from the command line or a --config file") {
    write_file(d / "cfg.ini", "# settings\nconvention = included\nmethod = E\n");
    const Run r = run({"estimate", d / "t.csv", "--config", d / "cfg.ini", "-o", d / "inc.csv"}, d.path.string());
    REQUIRE(r.rc == 0);
    const Run f = run({"estimate", d / "t.csv", "-m", "E", "-o", d / "flex.csv"}, d.path.string());
    REQUIRE(f.rc == 0);
    const Csv inc = parse_csv(read_file(d / "inc.csv")), flex = parse_csv(read_file(d / "flex.csv"));
    for (std::size_t k = 0; k < flex.rows(); k += 37) {
      CHECK(inc["knee_deg"][k] == Approx(180.0 - flex["knee_deg"][k]).margin(2e-6));
      CHECK(inc["knee_vel_dps"][k] == Approx(-flex["knee_vel_dps"][k]).margin(2e-6));
    }
    // The command line wins over the config file.
    const Run r2 = run({"estimate", d / "t.csv", "--config", d / "cfg.ini", "--convention", "flexion", "-m", "E",
                        "-o", d / "flex2.csv"}, d.path.string());
    REQUIRE(r2.rc == 0);
    CHECK(read_file(d / "flex2.csv") == read_file(d / "flex.csv"));
  }
}

TEST_CASE("estimate reads other layouts: names, units, mounting, CRLF, irregular time", "[e2e][estimate]") {
  TempDir d;
  Analytic a;
  a.jitter_s = 0.002;
  const auto s = a.samples();
  write_file(d / "canon.csv", a.csv());
  // The same recording in rad/s and m/s², other names, the thigh cluster mounted rotated by 90°
  // (sensor ax = segment y, sensor ay = −segment x) with its gyro upside down, CRLF line ends,
  // columns in another order.
  std::string o = "gyro_thigh,time,acc_t_1,acc_t_2,acc_s_x,acc_s_y,gyro_shank,ref\r\n";
  char buf[512];
  const double g = 9.80665, rad = std::numbers::pi / 180;
  for (const auto& x : s) {
    const double ax = std::cos(x.thigh * rad), ay = -std::sin(x.thigh * rad);
    std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\r\n",
                  -(x.thigh_rate + a.thigh_offset_dps) * rad, x.t, ay * g, -ax * g, std::cos(x.shank * rad) * g,
                  -std::sin(x.shank * rad) * g, (x.shank_rate + a.shank_offset_dps) * rad, x.ref);
    o += buf;
  }
  write_file(d / "other.csv", o);
  const Run r1 = run({"estimate", d / "canon.csv", "-m", "E", "-o", d / "a.csv"}, d.path.string());
  const Run r2 = run({"estimate", d / "other.csv", "-m", "E", "-o", d / "b.csv", "--accel-unit", "mps2", "--gyro-unit",
                      "rads", "--thigh-axes", "x=-ay,y=ax,z=-gz", "--map", "t_s=time", "--map", "thigh_ax_g=acc_t_1",
                      "--map", "thigh_ay_g=acc_t_2", "--map", "thigh_gz_dps=gyro_thigh", "--map", "shank_ax_g=acc_s_x",
                      "--map", "shank_ay_g=acc_s_y", "--map", "shank_gz_dps=gyro_shank", "--map", "ref_knee_deg=ref"},
                     d.path.string());
  REQUIRE(r1.rc == 0);
  INFO(r2.err);
  REQUIRE(r2.rc == 0);
  const Csv c1 = parse_csv(read_file(d / "a.csv")), c2 = parse_csv(read_file(d / "b.csv"));
  REQUIRE(c1.rows() == s.size());
  REQUIRE(c2.rows() == s.size());
  for (const char* col : {"knee_deg", "knee_vel_dps", "thigh_tilt_deg", "shank_tilt_deg"}) {
    double worst = 0;
    for (std::size_t k = 0; k < s.size(); ++k) worst = std::max(worst, std::abs(c1[col][k] - c2[col][k]));
    INFO(col);
    CHECK(worst < 1e-4);
  }
  // Irregular sampling: still on the analytic knee angle.
  double worst = 0;
  for (std::size_t k = 60; k < s.size(); ++k) worst = std::max(worst, std::abs(c1["knee_deg"][k] - s[k].knee));
  CHECK(worst < 0.6);
}

TEST_CASE("estimate streams from stdin and never replaces an output with a half-written file", "[e2e][estimate]") {
  TempDir d;
  Analytic a;
  write_file(d / "t.csv", a.csv());
  write_file(d / "keep.csv", "precious\n");
  // A good prefix then a bad row late in the file: the error comes after output has started.
  std::string bad = a.csv();
  bad += "999,1,0,x,1,0,0,0,0,0,0,0\n";
  write_file(d / "bad.csv", bad);
  const Run r = run({"estimate", d / "bad.csv", "-o", d / "keep.csv"}, d.path.string());
  CHECK(r.rc == 3);
  CHECK_THAT(r.err, ContainsSubstring("bad.csv:1002:"));
  CHECK(read_file(d / "keep.csv") == "precious\n");
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d.path)) ++files;
  CHECK(files == 3);  // t.csv, keep.csv, bad.csv: no temporary left
  const Run same = run({"estimate", d / "t.csv", "-o", d / "t.csv"}, d.path.string());
  CHECK(same.rc == 2);
  CHECK_THAT(same.err, ContainsSubstring("refusing to overwrite an input"));
  std::string cmd = shell_quote(GYROGONIO_EXE);
  cmd += " estimate - -m E < ";
  cmd += shell_quote(d / "t.csv");
  cmd += " > ";
  cmd += shell_quote(d / "stdin.csv");
  REQUIRE(std::system(cmd.c_str()) == 0);
  const Run f = run({"estimate", d / "t.csv", "-m", "E"}, d.path.string());
  CHECK(read_file(d / "stdin.csv") == f.out);
}

TEST_CASE("eval: RMS errors against independently computed values, jobs and summarize identical", "[e2e][eval]") {
  TempDir d;
  std::vector<std::vector<Analytic::Sample>> trials;
  for (int i = 0; i < 5; ++i) {
    Analytic a;
    a.ref_noise_deg = 0.2 + 0.1 * i;
    a.phase = i;
    a.t_move_s = 2.5 + 0.2 * i;
    write_file(trial_path(d, i), a.csv());
    trials.push_back(a.samples());
  }
  const std::string dir = d.path.string();
  const Run r = run({"eval", dir, "--format", "csv", "--methods", "B,E,F,acc", "--cutoffs", "none,5"}, dir);
  INFO(r.err);
  REQUIRE(r.rc == 0);
  const EvalCsv e = parse_eval_csv(r.out);
  std::vector<double> gonio_true, b_raw;
  for (int i = 0; i < 5; ++i) {
    const auto& s = trials[static_cast<std::size_t>(i)];
    const std::string scope = trial_path(d, i);
    std::vector<double> ref, knee, ref_vel(s.size(), std::nan("")), knee_vel;
    for (const auto& x : s) {
      ref.push_back(x.ref);
      knee.push_back(x.knee);
      knee_vel.push_back(x.knee_rate);
    }
    for (std::size_t k = 1; k < s.size(); ++k) ref_vel[k] = (ref[k] - ref[k - 1]) / (s[k].t - s[k - 1].t);
    // The unfiltered goniometer against truth: exactly the RMS of the added noise, and of its
    // difference quotient against the true rate.
    const double g_angle = rms_diff(ref, knee), g_vel = rms_diff(ref_vel, knee_vel);
    CHECK(e.get(scope, "gonio", "angle_true") == Approx(g_angle).epsilon(1e-12));
    CHECK(e.get(scope, "gonio", "vel_true") == Approx(g_vel).epsilon(1e-12));
    CHECK(e.get(scope, "gonio", "angle_raw") == 0.0);
    gonio_true.push_back(e.get(scope, "gonio", "angle_true"));
    // Gravity-only accelerometers give the exact angle.
    CHECK(e.get(scope, "acc", "angle_true") < 1e-6);
    // Method B follows truth closely, so its error against the raw reference is the noise RMS.
    CHECK(e.get(scope, "B", "angle_true") < 0.25);
    CHECK(e.get(scope, "B", "angle_raw") == Approx(g_angle).margin(0.12));
    b_raw.push_back(e.get(scope, "B", "angle_raw"));
    // The 5 Hz accelerometer lags: worse than unfiltered against truth.
    CHECK(e.get(scope, "acc@5", "angle_true") > 10 * e.get(scope, "acc", "angle_true"));
  }
  // The summary rows are mean and sample SD of the per-trial values.
  CHECK(e.get("mean", "gonio", "angle_true") == Approx(mean_of(gonio_true)).epsilon(1e-12));
  CHECK(e.sd.at("mean|gonio|angle_true") == Approx(sd_of(gonio_true)).epsilon(1e-9));
  CHECK(e.get("mean", "B", "angle_raw") == Approx(mean_of(b_raw)).epsilon(1e-12));

  SECTION("--jobs 1 and --jobs 2 give identical bytes in every format") {
    for (const char* fmt : {"text", "csv", "json", "markdown"}) {
      const Run j1 = run({"eval", dir, "--format", fmt, "--jobs", "1"}, dir);
      const Run j2 = run({"eval", dir, "--format", fmt, "--jobs", "2"}, dir);
      REQUIRE(j1.rc == 0);
      REQUIRE(j2.rc == 0);
      CHECK(j1.out == j2.out);
      CHECK(!j1.out.empty());
    }
  }
  SECTION("summarize of split results files prints the same tables as one eval") {
    const Run all = run({"eval", dir, "--jobs", "2"}, dir);
    REQUIRE(all.rc == 0);
    const Run p1 = run({"eval", d / "trial0.csv", d / "trial3.csv", "--results", d / "p1.jsonl", "-o", d / "p1.txt"}, dir);
    const Run p2 = run({"eval", d / "trial[124].csv", "--results", d / "p2.jsonl", "-o", d / "p2.txt"}, dir);
    REQUIRE(p1.rc == 0);
    REQUIRE(p2.rc == 0);
    const Run s = run({"summarize", d / "p2.jsonl", d / "p1.jsonl"}, dir);
    REQUIRE(s.rc == 0);
    CHECK(s.out == all.out);
    const Run sj = run({"summarize", d / "p1.jsonl", d / "p2.jsonl", "--format", "json"}, dir);
    const Run ej = run({"eval", dir, "--format", "json"}, dir);
    CHECK(sj.out == ej.out);
    const Run dup = run({"summarize", d / "p1.jsonl", d / "p1.jsonl"}, dir);
    CHECK(dup.rc == 3);
    CHECK_THAT(dup.err, ContainsSubstring("appears twice"));
  }
  SECTION("the text table reads like the paper's, with t-tests marked") {
    const Run t = run({"eval", dir}, dir);
    REQUIRE(t.rc == 0);
    for (const char* s : {"Method A", "Method F", "Accel", "Gonio", "unfiltered", "10 Hz", "1.5 Hz",
                          "Paired t-tests", "p < 0.01", "Angle vs truth"}) {
      CHECK_THAT(t.out, ContainsSubstring(s));
    }
  }
}

TEST_CASE("calibrate: ±1 g recordings give the offsets and scales; --calibration reads raw trials", "[e2e][calibrate]") {
  TempDir d;
  const std::string dir = d.path.string();
  // Raw ADC counts: offset and counts per g for thigh and shank axes; gyro counts per deg/s.
  const double off[2][2] = {{2048.0, 2010.0}, {1990.0, 2075.0}}, sc[2][2] = {{600.0, 615.0}, {590.0, -605.0}};
  const double gz_off[2] = {1800.0, 1850.0}, gz_scale = 1.1;
  const char* cl[2] = {"thigh", "shank"};
  const char* ax[2] = {"ax", "ay"};
  std::vector<std::string> args = {"calibrate", "-o", d / "cal.csv", "--gz-scale", "1.1"};
  for (int c = 0; c < 2; ++c) {
    for (int a = 0; a < 2; ++a) {
      for (int s = 0; s < 2; ++s) {
        // 2.56 s at 100 Hz, with a little alternating noise that averages out.
        std::string text = std::string(cl[c]) + "_" + ax[a] + "_g\n";
        for (int k = 0; k < 256; ++k) {
          text += std::to_string(off[c][a] + (s == 0 ? 1 : -1) * sc[c][a] + (k % 2 ? 0.5 : -0.5)) + "\n";
        }
        const std::string f = d / (std::string(cl[c]) + ax[a] + (s == 0 ? "plus" : "minus") + ".csv");
        write_file(f, text);
        args.push_back(std::string("--") + cl[c] + "-" + ax[a] + (s == 0 ? "-plus" : "-minus"));
        args.push_back(f);
      }
    }
    const std::string still = d / (std::string(cl[c]) + "still.csv");
    write_file(still, std::string(cl[c]) + "_gz_dps\n" + std::to_string(gz_off[c]) + "\n" + std::to_string(gz_off[c]) + "\n");
    args.push_back(std::string("--") + cl[c] + "-gz-still");
    args.push_back(still);
  }
  const Run r = run(args, dir);
  INFO(r.err);
  REQUIRE(r.rc == 0);
  CHECK_THAT(r.err, ContainsSubstring("negative scale"));  // the shank ay axis is inverted
  const auto cal = split(read_file(d / "cal.csv"), '\n');
  REQUIRE(cal[0] == "cluster,axis,offset,scale");
  std::map<std::string, std::pair<double, double>> got;
  for (std::size_t i = 1; i < cal.size(); ++i) {
    if (cal[i].empty()) continue;
    const auto f = split(cal[i]);
    got[f[0] + f[1]] = {std::stod(f[2]), std::stod(f[3])};
  }
  for (int c = 0; c < 2; ++c) {
    for (int a = 0; a < 2; ++a) {
      const auto& [o, s] = got.at(std::string(cl[c]) + ax[a]);
      CHECK(o == Approx(off[c][a]).epsilon(1e-9));
      CHECK(s == Approx(sc[c][a]).epsilon(1e-9));
    }
    CHECK(got.at(std::string(cl[c]) + "gz").first == Approx(gz_off[c]));
    CHECK(got.at(std::string(cl[c]) + "gz").second == Approx(gz_scale));
  }
  // A raw-count trial estimated with the calibration matches the trial in g and deg/s.
  Analytic a;
  const auto s = a.samples();
  write_file(d / "g.csv", a.csv());
  std::string raw = "t_s,thigh_ax_g,thigh_ay_g,thigh_gz_dps,shank_ax_g,shank_ay_g,shank_gz_dps\n";
  char buf[512];
  const double rad = std::numbers::pi / 180;
  for (const auto& x : s) {
    const double v[2][2] = {{std::cos(x.thigh * rad), -std::sin(x.thigh * rad)},
                            {std::cos(x.shank * rad), -std::sin(x.shank * rad)}};
    std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", x.t, off[0][0] + sc[0][0] * v[0][0],
                  off[0][1] + sc[0][1] * v[0][1], gz_off[0] + gz_scale * (x.thigh_rate + a.thigh_offset_dps),
                  off[1][0] + sc[1][0] * v[1][0], off[1][1] + sc[1][1] * v[1][1],
                  gz_off[1] + gz_scale * (x.shank_rate + a.shank_offset_dps));
    raw += buf;
  }
  write_file(d / "raw.csv", raw);
  REQUIRE(run({"estimate", d / "g.csv", "-m", "F", "-o", d / "eg.csv"}, dir).rc == 0);
  REQUIRE(run({"estimate", d / "raw.csv", "-m", "F", "--calibration", d / "cal.csv", "-o", d / "er.csv"}, dir).rc == 0);
  const Csv cg = parse_csv(read_file(d / "eg.csv")), cr = parse_csv(read_file(d / "er.csv"));
  double worst = 0;
  for (std::size_t k = 0; k < s.size(); ++k) worst = std::max(worst, std::abs(cg["knee_deg"][k] - cr["knee_deg"][k]));
  CHECK(worst < 1e-3);
}

TEST_CASE("noise: a 25 Hz FES pick-up appears in the residual at its RMS", "[e2e][noise]") {
  TempDir d;
  const std::string dir = d.path.string();
  const double amp = 0.8;  // degrees of 25 Hz on the goniometer during FES
  for (int i = 0; i < 4; ++i) {
    const bool fes = i % 2 == 1;
    std::string o = "t_s,thigh_ax_g,thigh_ay_g,thigh_gz_dps,shank_ax_g,shank_ay_g,shank_gz_dps,ref_knee_deg,fes\n";
    char buf[512];
    for (int k = 0; k < 2000; ++k) {
      const double t = k / 100.0 + 0.001;  // off the 25 Hz zero crossings
      const double pick = fes ? amp * std::sin(2 * std::numbers::pi * 25.0 * t + i) : 0.0;
      std::snprintf(buf, sizeof buf, "%.17g,1,0,0.1,1,0,-0.1,%.17g,%d\n", t, 2.0 + pick, fes ? 1 : 0);
      o += buf;
    }
    std::string name = "q";
    name += std::to_string(i);
    name += ".csv";
    write_file(d / name, o);
  }
  const Run r = run({"noise", dir, "--format", "csv"}, dir);
  INFO(r.err);
  REQUIRE(r.rc == 0);
  std::map<std::string, double> v;
  std::istringstream in(r.out);
  std::string line;
  std::getline(in, line);
  CHECK(line == "group,signal,quantity,cutoff_hz,mean,sd,n");
  while (std::getline(in, line)) {
    const auto f = split(line);
    v[f[0] + "|" + f[1] + "|" + f[2] + "|" + f[3]] = std::stod(f[4]);
  }
  // Far above 2.5 Hz the zero-phase low-pass removes the sine entirely: residual = its RMS.
  CHECK(v.at("with_fes|gonio|angle_deg|none") == Approx(amp / std::sqrt(2.0)).epsilon(0.03));
  CHECK(v.at("without_fes|gonio|angle_deg|none") < 1e-6);
  // A causal 2nd-order 5 Hz low-pass attenuates 25 Hz by about (5/25)^2.
  CHECK(v.at("with_fes|gonio|angle_deg|5") < 0.1 * v.at("with_fes|gonio|angle_deg|none"));
  CHECK(v.at("without_fes|gyro|angle_deg|none") < 1e-6);
}

TEST_CASE("noise: without a fes column, FES is read from the file name as a word", "[e2e][noise]") {
  TempDir d;
  const std::string dir = d.path.string();
  // name -> with FES? ("fes" as a whole word; no/without + optional '_' or '-' + fes negates it)
  const std::vector<std::pair<std::string, bool>> names = {
      {"s1_fes.csv", true},        {"S2-FES-b.csv", true},         {"s3_nofes.csv", false},
      {"s4_no_fes.csv", false},    {"s5_without-fes.csv", false},  {"s6_fesx.csv", false},
      {"s7_piano_fes.csv", true},  {"s8_no.fes.csv", true}};
  std::string o = "t_s,thigh_ax_g,thigh_ay_g,thigh_gz_dps,shank_ax_g,shank_ay_g,shank_gz_dps,ref_knee_deg\n";
  char buf[256];
  for (int k = 0; k < 600; ++k) {
    std::snprintf(buf, sizeof buf, "%.17g,1,0,0.1,1,0,-0.1,2\n", k / 100.0);
    o += buf;
  }
  for (const auto& [n, fes] : names) write_file(d / n, o);
  const Run r = run({"noise", dir, "--format", "csv", "--fes", "name"}, dir);
  INFO(r.err);
  REQUIRE(r.rc == 0);
  int with = 0, without = 0;
  for (const auto& [n, fes] : names) (fes ? with : without)++;
  std::istringstream in(r.out);
  std::string line;
  std::getline(in, line);
  REQUIRE(line == "group,signal,quantity,cutoff_hz,mean,sd,n");
  int rows = 0;
  while (std::getline(in, line)) {
    const auto f = split(line);
    CHECK(std::stoi(f[6]) == (f[0] == "with_fes" ? with : without));
    ++rows;
  }
  CHECK(rows > 0);
}

TEST_CASE("report writes one self-contained HTML file", "[e2e][report]") {
  TempDir d;
  const std::string dir = d.path.string();
  Analytic a;
  write_file(d / "t1.csv", a.csv());
  a.t_move_s = 4;
  write_file(d / "t2.csv", a.csv());
  const Run r = run({"report", d / "t1.csv", d / "t2.csv", "-o", d / "r.html"}, dir);
  INFO(r.err);
  REQUIRE(r.rc == 0);
  const std::string html = read_file(d / "r.html");
  CHECK(html.starts_with("<!DOCTYPE html>"));
  CHECK(html.find("<script") == std::string::npos);
  CHECK(html.find("src=") == std::string::npos);
  std::size_t svgs = 0;
  for (auto p = html.find("<svg"); p != std::string::npos; p = html.find("<svg", p + 1)) ++svgs;
  CHECK(svgs == 4);  // (A) and (B) per trial
  CHECK_THAT(html, ContainsSubstring("method E"));
  CHECK_THAT(html, ContainsSubstring("Paired t-tests"));
}

TEST_CASE("calibrate: a 6-axis board's az, gx and gy; --calibration reads a raw 6-axis trial", "[e2e][calibrate][six-axis]") {
  TempDir d;
  const std::string dir = d.path.string();
  // Raw counts of every axis of both boards: accelerometers from ±1 g pairs (ax, ay, az), gyros from still
  // recordings (gx, gy, gz) with one gyro scale (--gz-scale).
  const char* cl[2] = {"thigh", "shank"};
  const char* acc[3] = {"ax", "ay", "az"};
  const char* gyr[3] = {"gx", "gy", "gz"};
  const double aoff[2][3] = {{2048.0, 2010.0, 1985.0}, {1990.0, 2075.0, 2101.0}};
  const double asc[2][3] = {{600.0, 615.0, 590.0}, {590.0, 605.0, -620.0}};
  const double goff[2][3] = {{1800.0, 1790.0, 1810.0}, {1850.0, 1835.0, 1862.0}};
  const double gscale = 1.1;
  std::vector<std::string> args = {"calibrate", "-o", d / "cal6.csv", "--gz-scale", "1.1"};
  for (int c = 0; c < 2; ++c) {
    for (int a = 0; a < 3; ++a) {
      for (int sgn = 0; sgn < 2; ++sgn) {
        std::string text = std::string(cl[c]) + "_" + acc[a] + "_g\n";
        for (int k = 0; k < 256; ++k)
          text += std::to_string(aoff[c][a] + (sgn == 0 ? 1 : -1) * asc[c][a] + (k % 2 ? 0.5 : -0.5)) + "\n";
        const std::string f = d / (std::string(cl[c]) + acc[a] + (sgn == 0 ? "plus" : "minus") + ".csv");
        write_file(f, text);
        args.push_back(std::string("--") + cl[c] + "-" + acc[a] + (sgn == 0 ? "-plus" : "-minus"));
        args.push_back(f);
      }
      const std::string still = d / (std::string(cl[c]) + gyr[a] + "still.csv");
      write_file(still, std::string(cl[c]) + "_" + gyr[a] + "_dps\n" + std::to_string(goff[c][a] - 0.25) + "\n" +
                            std::to_string(goff[c][a] + 0.25) + "\n");
      args.push_back(std::string("--") + cl[c] + "-" + gyr[a] + "-still");
      args.push_back(still);
    }
  }
  const Run r = run(args, dir);
  INFO(r.err);
  REQUIRE(r.rc == 0);
  const auto lines = split(read_file(d / "cal6.csv"), '\n');
  REQUIRE(lines[0] == "cluster,axis,offset,scale");
  std::map<std::string, std::pair<double, double>> got;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    const auto f = split(lines[i]);
    got[f[0] + f[1]] = {std::stod(f[2]), std::stod(f[3])};
  }
  CHECK(got.size() == 12);
  for (int c = 0; c < 2; ++c) {
    for (int a = 0; a < 3; ++a) {
      const auto& [ao, as] = got.at(std::string(cl[c]) + acc[a]);
      CHECK(ao == Approx(aoff[c][a]).epsilon(1e-9));
      CHECK(as == Approx(asc[c][a]).epsilon(1e-9));
      const auto& [go, gs] = got.at(std::string(cl[c]) + gyr[a]);
      CHECK(go == Approx(goff[c][a]).epsilon(1e-9));
      CHECK(gs == gscale);
    }
  }
  // A simulated 6-axis knee written in those raw counts, estimated with the calibration, matches the
  // trial in g and deg/s.
  REQUIRE(run({"simulate", "--imu", "6axis", "--scenario", "walking", "--seed", "4", "--duration-s", "12", "--mounting",
               "random", "-o", d / "six.csv"}, dir).rc == 0);
  const Csv six = parse_csv(read_file(d / "six.csv"));
  std::string raw = "t_s";
  for (int c = 0; c < 2; ++c) {
    for (int a = 0; a < 3; ++a) raw += std::string(",") + cl[c] + "_" + acc[a] + "_g";
    for (int a = 0; a < 3; ++a) raw += std::string(",") + cl[c] + "_" + gyr[a] + "_dps";
  }
  raw += "\n";
  char buf[64];
  for (std::size_t k = 0; k < six.rows(); ++k) {
    std::snprintf(buf, sizeof buf, "%.17g", six["t_s"][k]);
    raw += buf;
    for (int c = 0; c < 2; ++c) {
      for (int a = 0; a < 3; ++a) {
        std::snprintf(buf, sizeof buf, ",%.17g", aoff[c][a] + asc[c][a] * six[std::string(cl[c]) + "_" + acc[a] + "_g"][k]);
        raw += buf;
      }
      for (int a = 0; a < 3; ++a) {
        std::snprintf(buf, sizeof buf, ",%.17g", goff[c][a] + gscale * six[std::string(cl[c]) + "_" + gyr[a] + "_dps"][k]);
        raw += buf;
      }
    }
    raw += "\n";
  }
  write_file(d / "raw6.csv", raw);
  REQUIRE(run({"estimate", d / "six.csv", "-m", "robust", "-o", d / "e6.csv"}, dir).rc == 0);
  const Run rr = run({"estimate", d / "raw6.csv", "-m", "robust", "--calibration", d / "cal6.csv", "-o", d / "r6.csv"}, dir);
  INFO(rr.err);
  REQUIRE(rr.rc == 0);
  const Csv eg = parse_csv(read_file(d / "e6.csv")), er = parse_csv(read_file(d / "r6.csv"));
  REQUIRE(eg.rows() == six.rows());
  REQUIRE(er.rows() == eg.rows());
  double worst = 0;
  for (std::size_t k = 0; k < eg.rows(); ++k) worst = std::max(worst, std::abs(eg["knee_deg"][k] - er["knee_deg"][k]));
  CHECK(worst < 1e-4);

  // --format sto on the 6-axis trial: OpenSim's storage format holding the CSV's angles and rates.
  REQUIRE(run({"estimate", d / "six.csv", "-m", "robust", "-o", d / "e6.sto"}, dir).rc == 0);
  const std::string sto = read_file(d / "e6.sto");
  CHECK_THAT(sto, ContainsSubstring("nRows=" + std::to_string(eg.rows()) + "\n"));
  const auto at = sto.find("endheader\n");
  REQUIRE(at != std::string::npos);
  std::string body = sto.substr(at + 10);
  for (char& ch : body) ch = ch == '\t' ? ',' : ch;
  const Csv st = parse_csv(body);
  REQUIRE(st.rows() == eg.rows());
  double sto_worst = 0;
  for (std::size_t k = 0; k < eg.rows(); ++k) {
    sto_worst = std::max(sto_worst, std::abs(st["time"][k] - eg["t_s"][k]));
    for (const char* c : {"knee_deg", "knee_vel_dps", "thigh_tilt_deg", "shank_tilt_deg", "thigh_rate_dps",
                          "shank_rate_dps"})
      sto_worst = std::max(sto_worst, std::abs(st[c][k] - eg[c][k]));
  }
  CHECK(sto_worst == 0.0);  // the same doubles, printed with six decimals in both
}

TEST_CASE("every subcommand has complete --help with the paper's defaults", "[e2e][help]") {
  TempDir d;
  for (const char* sub : {"estimate", "eval", "summarize", "noise", "calibrate", "report"}) {
    const Run r = run({sub, "--help"}, d.path.string());
    INFO(sub);
    CHECK(r.rc == 0);
    CHECK_THAT(r.out, ContainsSubstring("--config"));
  }
  const Run e = run({"estimate", "--help"}, d.path.string());
  for (const char* s : {"--null-window-s FLOAT=0.45", "--still-sigma-deg FLOAT=0.1", "--reset-threshold-deg FLOAT=1",
                        "--reset-window-s FLOAT=0.3", "--accel-filter-hz FLOAT=2.5", "--accel-filter-order INT=4",
                        "--init-window-s FLOAT=0.5", "--check-period-s FLOAT=0.1"}) {
    CHECK_THAT(e.out, ContainsSubstring(s));
  }
}

TEST_CASE("bad inputs: each case gives its documented exit code and message", "[e2e][bad]") {
  const fs::path corpus = fs::path(GYROGONIO_SOURCE_DIR) / "tests/cli/bad";
  std::vector<fs::path> cases;
  for (const auto& e : fs::directory_iterator(corpus)) {
    if (e.path().extension() == ".expect") cases.push_back(e.path());
  }
  std::sort(cases.begin(), cases.end());
  REQUIRE(cases.size() >= 25);
  for (const auto& c : cases) {
    TempDir d;
    const std::string stem = c.stem().string();
    std::string input;
    for (const auto& e : fs::directory_iterator(corpus)) {
      if (e.path().stem() == stem && e.path().extension() != ".expect") input = e.path().string();
    }
    std::vector<std::string> args;
    int want = -1;
    std::vector<std::string> fragments;
    std::istringstream in(read_file(c.string()));
    std::string line;
    const std::string out = d / "out.csv";
    while (std::getline(in, line)) {
      if (line.starts_with("args: ")) {
        std::istringstream a(line.substr(6));
        std::string w;
        while (a >> w) {
          for (const auto& [k, v] : std::vector<std::pair<std::string, std::string>>{
                   {"{file}", input}, {"{out}", out}, {"{good}", (corpus / "good.csv").string()}}) {
            for (auto p = w.find(k); p != std::string::npos; p = w.find(k)) w.replace(p, k.size(), v);
          }
          args.push_back(w);
        }
      } else if (line.starts_with("exit: ")) {
        want = std::stoi(line.substr(6));
      } else if (line.starts_with("stderr: ")) {
        fragments.push_back(line.substr(8));
      }
    }
    const Run r = run(args, d.path.string());
    INFO("case " << stem << "\nstderr: " << r.err);
    CHECK(r.rc == want);
    for (const auto& f : fragments) CHECK_THAT(r.err, ContainsSubstring(f));
    if (want != 0) {
      CHECK_FALSE(fs::exists(out));  // nothing half-written
      CHECK_THAT(r.err, ContainsSubstring("gyrogonio: "));
    }
    if (want == 0 && fragments.empty()) CHECK(r.err.empty());
    std::size_t left = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(d.path)) ++left;
    CHECK(left == (want == 0 && fs::exists(out) ? 1u : 0u));  // no temporaries either way
  }
}

TEST_CASE("the shipped trials evaluate (skipped without data/)", "[e2e][demo]") {
  const fs::path data = fs::path(GYROGONIO_SOURCE_DIR) / "data";
  std::error_code ec;
  bool any = false;
  if (fs::is_directory(data, ec)) {
    for (const auto& e : fs::recursive_directory_iterator(data, ec)) {
      any = any || (e.path().extension() == ".csv" && !e.path().string().ends_with(".nulls.csv"));
    }
  }
  if (!any) SKIP("no data/*.csv");
  TempDir d;
  const Run r = run({"eval", data.string(), "--jobs", "2"}, d.path.string());
  INFO(r.err);
  REQUIRE(r.rc == 0);
  CHECK_THAT(r.out, ContainsSubstring("Method F"));
}
