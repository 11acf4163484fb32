// SPDX-License-Identifier: MIT
// Issue 12, class 3: no command writes over any of its inputs. The subcommands and their
// file-valued options are enumerated from the binary's own --help (every option taking TEXT that
// is not a fixed choice must be classified below, so a new subcommand or file option fails this
// test until it is), and for every output (including standard output) and every input (including
// the implicit ones: a trial's .nulls.csv sidecar, standard input) the command is run with the
// output naming the input: by the same path, through a symbolic link and through a hard link. Each
// must be refused (exit 2) with the input unchanged, byte for byte.
#include "round2_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <functional>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

using namespace round2;
using Catch::Matchers::ContainsSubstring;

namespace {

/// What each subcommand reads and writes. Roles are option names, positionals by their help name,
/// and the implicit "SIDECAR", "STDIN" and "STDOUT".
struct Sub {
  std::set<std::string> in, out, not_files;
  /// Arguments (and shell redirections) with the role → path assignment `f`.
  std::function<std::string(std::map<std::string, std::string>& f)> args;
};

std::string opt(const std::map<std::string, std::string>& f, const std::string& role, const std::string& flag) {
  const auto it = f.find(role);
  return it == f.end() ? std::string() : " " + flag + " " + q(it->second);
}

std::string cal_file() {
  std::string s = "cluster,axis,offset,scale\n";
  for (const char* c : {"thigh", "shank"})
    for (const char* a : {"ax", "ay", "gz"}) s += std::string(c) + "," + a + ",0,1\n";
  return s;
}

const char* kRecordings[] = {"--thigh-ax-plus", "--thigh-ax-minus", "--thigh-ay-plus", "--thigh-ay-minus", "--thigh-gz-still",
                             "--shank-ax-plus", "--shank-ax-minus", "--shank-ay-plus", "--shank-ay-minus", "--shank-gz-still",
                             // a 6-axis board's extra axes
                             "--thigh-az-plus", "--thigh-az-minus", "--thigh-gx-still", "--thigh-gy-still",
                             "--shank-az-plus", "--shank-az-minus", "--shank-gx-still", "--shank-gy-still"};

std::map<std::string, Sub> table() {
  std::map<std::string, Sub> t;
  const std::set<std::string> axes = {"--thigh-axes", "--shank-axes"};
  auto stdout_redirect = [](std::map<std::string, std::string>& f) {
    return f.count("STDOUT") ? " >>" + q(f["STDOUT"]) : std::string(" >/dev/null");
  };
  auto stdin_redirect = [](std::map<std::string, std::string>& f) {
    return f.count("STDIN") ? " <" + q(f["STDIN"]) : std::string(" </dev/null");
  };
  auto trial_arg = [](std::map<std::string, std::string>& f, const char* role) {
    return f.count("STDIN") ? std::string(" -") : " " + q(f[role]);
  };
  t["estimate"] = {{"trials", "SIDECAR", "STDIN", "--config", "--calibration", "--state-in"},
                   {"--output", "STDOUT", "--state-out"},
                   {"--method", "--thigh-axes", "--shank-axes"},
                   [=](auto& f) {
                     return "estimate" + trial_arg(f, "trials") + opt(f, "--config", "--config") +
                            opt(f, "--calibration", "--calibration") + opt(f, "--state-in", "--state-in") +
                            opt(f, "--output", "-o") + opt(f, "--state-out", "--state-out") + stdin_redirect(f) +
                            stdout_redirect(f);
                   }};
  t["eval"] = {{"trials", "SIDECAR", "--config", "--calibration"}, {"--output", "--results", "STDOUT"},
               {"--methods", "--cutoffs", "--thigh-axes", "--shank-axes"},
               [=](auto& f) {
                 return "eval " + q(f["trials"]) + " --methods F" + opt(f, "--config", "--config") +
                        opt(f, "--calibration", "--calibration") + opt(f, "--output", "-o") +
                        opt(f, "--results", "--results") + stdin_redirect(f) + stdout_redirect(f);
               }};
  t["summarize"] = {{"results", "STDIN", "--config"}, {"--output", "STDOUT"}, {},
                    [=](auto& f) {
                      return "summarize" + trial_arg(f, "results") + opt(f, "--config", "--config") +
                             opt(f, "--output", "-o") + stdin_redirect(f) + stdout_redirect(f);
                    }};
  t["noise"] = {{"trials", "SIDECAR", "--config", "--calibration"}, {"--output", "STDOUT"},
                {"--cutoffs", "--method", "--thigh-axes", "--shank-axes"},
                [=](auto& f) {
                  return "noise " + q(f["trials"]) + opt(f, "--config", "--config") +
                         opt(f, "--calibration", "--calibration") + opt(f, "--output", "-o") + stdin_redirect(f) +
                         stdout_redirect(f);
                }};
  Sub cal;
  cal.in = {"--config"};
  for (const char* r : kRecordings) cal.in.insert(r);
  cal.out = {"--output"};
  cal.args = [=](auto& f) {
    std::string a = "calibrate";
    for (const char* r : kRecordings) a += opt(f, r, r);
    return a + opt(f, "--config", "--config") + opt(f, "--output", "-o") + " </dev/null";
  };
  t["calibrate"] = cal;
  t["report"] = {{"trials", "SIDECAR", "--config", "--calibration"}, {"--output"},
                 {"--methods", "--cutoffs", "--title", "--thigh-axes", "--shank-axes"},
                 [=](auto& f) {
                   return "report " + q(f["trials"]) + " --methods F" + opt(f, "--config", "--config") +
                          opt(f, "--calibration", "--calibration") + opt(f, "--output", "-o") + " </dev/null";
                 }};
  t["fit-chain"] = {{"trial", "SIDECAR", "--config", "--calibration"}, {"STDOUT"}, axes,
                    [=](auto& f) {
                      return "fit-chain " + q(f["trial"]) + opt(f, "--config", "--config") +
                             opt(f, "--calibration", "--calibration") + " </dev/null" + stdout_redirect(f);
                    }};
  t["bridge"] = {{"--lcm-url", "--config", "--calibration"}, {"--publish-url", "--state"},
                 {"--method", "--thigh-axes", "--shank-axes"},
                 [=](auto& f) {
                   return "bridge -q --lcm-url " + q("file://" + f["--lcm-url"] + "?speed=0") +
                          opt(f, "--config", "--config") + opt(f, "--calibration", "--calibration") +
                          opt(f, "--state", "--state") + " --publish-url " +
                          q("file://" + (f.count("--publish-url") ? f["--publish-url"] : f["--lcm-url"] + ".out") + "?mode=w") +
                          " </dev/null";
                 }};
  t["replay"] = {{"trial", "SIDECAR", "--calibration"}, {"--lcm-url"}, {"--prefix", "--thigh-axes", "--shank-axes"},
                 [=](auto& f) {
                   return "replay " + q(f["trial"]) + opt(f, "--calibration", "--calibration") + " --speed 0 --lcm-url " +
                          q("file://" + (f.count("--lcm-url") ? f["--lcm-url"] : f["trial"] + ".log") + "?mode=w") +
                          " </dev/null";
                 }};
  t["segment"] = {{"trial", "STDIN", "--config"}, {"--output", "STDOUT"}, {},
                  [=](auto& f) {
                    return "segment" + trial_arg(f, "trial") + opt(f, "--config", "--config") + opt(f, "--output", "-o") +
                           stdin_redirect(f) + stdout_redirect(f);
                  }};
  // simulate reads only its manifest; its outputs are checked against it (and each other) below.
  t["simulate"] = {{"--from-manifest"}, {"--output", "--out"}, {"--mounting"}, nullptr};
  return t;
}

/// The TEXT-typed options of `gyrogonio SUB --help` that are not a fixed set of choices.
std::set<std::string> text_options(const std::string& help) {
  std::set<std::string> out;
  static const std::regex re(R"(^\s+(?:-[A-Za-z],)?(-{0,2}[a-z][-a-z_]*) TEXT(\S*))");
  for (const auto& l : lines(help)) {
    std::smatch m;
    if (std::regex_search(l, m, re) && m[2].str().rfind(":{", 0) != 0) out.insert(m[1].str());
  }
  return out;
}

}  // namespace

TEST_CASE("class 3: every subcommand refuses every output that is one of its inputs, through links", "[round2]") {
  TempDir d;
  const auto subs = table();

  // The subcommands of --help are exactly those of the table.
  const Run help = sh("--help", d.path);
  REQUIRE(help.rc == 0);
  std::set<std::string> listed;
  bool in_subs = false;
  for (const auto& l : lines(help.out)) {
    if (l.rfind("Subcommands:", 0) == 0) {
      in_subs = true;
      continue;
    }
    std::smatch m;
    static const std::regex name(R"(^  ([a-z][-a-z]*)\s)");
    if (in_subs && std::regex_search(l, m, name)) listed.insert(m[1].str());
  }
  std::set<std::string> known;
  for (const auto& [k, v] : subs) known.insert(k);
  CHECK(listed == known);

  // Every TEXT option of every subcommand is classified.
  for (const auto& [name, s] : subs) {
    const Run h = sh(name + " --help", d.path);
    REQUIRE(h.rc == 0);
    std::set<std::string> classified = s.not_files;
    for (const auto& r : s.in) classified.insert(r);
    for (const auto& r : s.out) classified.insert(r);
    for (const char* implicit : {"SIDECAR", "STDIN", "STDOUT"}) classified.erase(implicit);
    INFO(name);
    CHECK(text_options(h.out) == classified);
  }

  // Inputs, one file per role, all valid enough for the command to reach its checks.
  write_file(d / "good.csv", trial_csv(300));
  write_file(d / "good.nulls.csv", "segment,previous_day_null_dps\nthigh,0.1\nshank,0.2\n");
  write_file(d / "cal.csv", cal_file());
  write_file(d / "cfg.toml", "# no options\n");
  write_file(d / "state.json", "{}\n");  // --state-in must exist; the refusal comes before it is read
  REQUIRE(sh("eval good.csv --methods F --results r.jsonl", d.path).rc == 0);
  for (const char* r : kRecordings) write_file(d / ("rec" + std::string(r) + ".csv"), trial_csv(50));
  write_file(d / "in.lcmlog", log_event(0, 1, "GYROGONIO_RAW", "x"));
  auto default_path = [&](const std::string& sub, const std::string& role) -> std::string {
    if (role == "trial" || role == "trials" || role == "STDIN") return sub == "summarize" ? d / "r.jsonl" : d / "good.csv";
    if (role == "results") return d / "r.jsonl";
    if (role == "SIDECAR") return d / "good.nulls.csv";
    if (role == "--config") return d / "cfg.toml";
    if (role == "--calibration") return d / "cal.csv";
    if (role == "--state-in") return d / "state.json";
    if (role == "--lcm-url") return d / "in.lcmlog";
    return d / ("rec" + role + ".csv");
  };

  int refused = 0;
  for (const auto& [name, s] : subs) {
    if (!s.args) continue;
    for (const auto& in_role : s.in) {
      for (const auto& out_role : s.out) {
        if (in_role == "STDIN" && out_role == "STDOUT") continue;  // the shell's business: `cmd < f >> f`
        for (const std::string via : {"path", "symlink", "hardlink"}) {
          std::map<std::string, std::string> f;
          for (const auto& r : s.in) {
            if (r == "SIDECAR") continue;  // found beside the trial
            if (r == "STDIN" && in_role != "STDIN") continue;
            f[r] = default_path(name, r);
          }
          const std::string target = default_path(name, in_role);
          std::string out = target;
          if (via != "path") {
            out = d / ("link-" + std::to_string(refused));
            fs::remove(out);
            if (via == "symlink") fs::create_symlink(target, out);
            else fs::create_hard_link(target, out);
          }
          f[out_role] = out;
          const std::string before = read_file(target);
          const std::string args = s.args(f);
          INFO(name << ": " << out_role << " = " << in_role << " via " << via << ": " << args);
          const Run r = sh(args, d.path, "");
          CHECK(r.rc == 2);
          CHECK_THAT(r.err, ContainsSubstring("refusing to overwrite an input"));
          CHECK(read_file(target) == before);
          CHECK(temporaries(d.path.string()) == 0);
          ++refused;
        }
      }
    }
  }
  CHECK(refused == 249);  // docs/reliability.md quotes this count

  // estimate TRIALS... -o DIR: an output in DIR that is an input (by its path, a symbolic link or a
  // hard link), DIR an input directory, two trials with one output name: refused, nothing written.
  write_file(d / "other.csv", trial_csv(300));
  for (const std::string via : {"path", "symlink", "hardlink"}) {
    const fs::path dir = d / ("many-" + via);
    if (via != "path") {
      fs::create_directory(dir);
      if (via == "symlink") fs::create_symlink(d / "good.csv", dir / "good.csv");
      else fs::create_hard_link(d / "good.csv", dir / "good.csv");
    }
    const std::string before = read_file(d / "good.csv");
    const Run r = sh("estimate good.csv other.csv -o " + q(via == "path" ? d.path.string() : dir.string()), d.path);
    INFO("estimate TRIALS -o DIR, an output is the input via " << via);
    CHECK(r.rc == 2);
    CHECK_THAT(r.err, ContainsSubstring("refusing to overwrite an input"));
    CHECK(read_file(d / "good.csv") == before);
    CHECK(temporaries(d.path.string()) == 0);
  }
  fs::create_directory(d / "trials");
  write_file(d / "trials/a.csv", trial_csv(300));
  const Run in_dir = sh("estimate trials -o trials", d.path);
  CHECK(in_dir.rc == 2);
  CHECK_THAT(in_dir.err, ContainsSubstring("is the input directory"));
  fs::create_directory(d / "trials/sub");
  write_file(d / "trials/sub/a.csv", trial_csv(300));
  const Run dup = sh("estimate trials -o many-out", d.path);
  CHECK(dup.rc == 2);
  CHECK_THAT(dup.err, ContainsSubstring("would both be written to"));
  CHECK(!fs::exists(d / "many-out"));

  // Two outputs that are one file.
  const Run two = sh("eval good.csv --methods F -o same.txt --results same.txt", d.path);
  CHECK(two.rc == 2);
  CHECK_THAT(two.err, ContainsSubstring("are the same file"));
  CHECK(!fs::exists(d / "same.txt"));
  // simulate: a manifest line writing over the manifest itself (or its sidecar target over it).
  fs::create_directory(d / "m");
  const std::string manifest = "gyrogonio simulate --scenario sweep --seed 1 -o manifest.txt\n";
  write_file(d / "m/manifest.txt", manifest);
  const Run sim = sh("simulate --from-manifest m/manifest.txt --out m", d.path);
  CHECK(sim.rc == 2);
  CHECK_THAT(sim.err, ContainsSubstring("refusing to overwrite an input"));
  CHECK(read_file(d / "m/manifest.txt") == manifest);
  write_file(d / "m/manifest.txt", "gyrogonio simulate --scenario sweep --seed 1 -o manifest.txt.csv\n");
  fs::create_hard_link(d / "m/manifest.txt", d / "m/manifest.txt.nulls.csv");
  const Run sim2 = sh("simulate --from-manifest m/manifest.txt --out m", d.path);
  CHECK(sim2.rc == 2);
}
