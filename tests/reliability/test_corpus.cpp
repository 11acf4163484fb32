// SPDX-License-Identifier: MIT
// The bad-input corpus: every case of tests/cli/bad/ (the CLI's own) and tests/reliability/corpus/,
// in the CLI's format (<stem>.expect with `args:`, `exit:`, `stderr:` lines beside the input
// <stem>.<ext>), plus cases whose input is generated here at test time in the build directory
// (`generate: NAME`: files of a million rows, megabyte fields and lines, binary junk).
// On top of the exit code and the message, for every case:
//  - no input file (any existing file named on the command line) is modified: hashed before and after;
//  - an existing output file is never clobbered or half-written by a failing run: {out} holds a
//    sentinel beforehand, which must be intact after any non-zero exit, and a complete file
//    (ending in a newline) after a successful one;
//  - no temporary is left in the scratch directory.
// A case marked `known-bug: ...` documents a finding not yet fixed by its owner: it is run and
// reported, and the test fails when it starts passing, so that the marker is removed.
#include <catch2/catch_test_macros.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// FNV-1a over the contents, with the size and modification time.
std::uint64_t fingerprint(const fs::path& p) {
  const std::string s = read_file(p);
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  std::error_code ec;
  const auto t = fs::last_write_time(p, ec).time_since_epoch().count();
  return h ^ (static_cast<std::uint64_t>(s.size()) << 1) ^ static_cast<std::uint64_t>(t);
}

std::string quote(const std::string& s) {
  std::string q(1, '\'');
  for (char c : s) {
    if (c == '\'') q.append("'\\''");
    else q.push_back(c);
  }
  q.push_back('\'');
  return q;
}

struct Run {
  int rc;
  std::string err;
};

Run run(const std::vector<std::string>& args, const fs::path& scratch) {
  // Appended piece by piece: GCC 12 -O3 warns falsely (-Wrestrict) on "literal" + std::string&&.
  std::string cmd("timeout 300 ");
  cmd += quote(GYROGONIO_EXE);
  for (const auto& a : args) {
    cmd += ' ';
    cmd += quote(a);
  }
  fs::path e = scratch.parent_path();
  e /= scratch.filename().string();
  e += ".stderr";
  cmd += " >/dev/null 2>";
  cmd += quote(e.string());
  cmd += " </dev/null";
  const int status = std::system(cmd.c_str());
  Run r{WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), read_file(e)};
  fs::remove(e);
  return r;
}

constexpr const char* kHeader =
    "t_s,thigh_ax_g,thigh_ay_g,thigh_gz_dps,shank_ax_g,shank_ay_g,shank_gz_dps,ref_knee_deg\n";

void write_rows(std::ofstream& f, long n) {
  char line[160];
  for (long i = 0; i < n; ++i) {
    const int len = std::snprintf(line, sizeof line, "%.2f,0.5,0.866025,0.3,0.996195,-0.0871557,-0.2,65\n",
                                  static_cast<double>(i) * 0.01);
    f.write(line, len);
  }
}

/// Inputs too big to commit, made in the build directory.
void generate(const std::string& kind, const fs::path& p) {
  std::ofstream f(p, std::ios::binary);
  if (kind == "large_good" || kind == "large_bad_tail") {
    f << kHeader;  // 1,000,000 rows, about 55 MB
    write_rows(f, 1'000'000);
    if (kind == "large_bad_tail") f << "10000.00,0.5,0.866025,oops,0.996195,-0.0871557,-0.2,65\n";
  } else if (kind == "long_field") {
    f << kHeader << "0," << std::string(8u << 20, '1') << ",0.866025,0.3,0.996195,-0.0871557,-0.2,65\n";
    write_rows(f, 100);
  } else if (kind == "long_header") {
    f << std::string(16u << 20, 'x') << '\n';
    write_rows(f, 10);
  } else if (kind == "binary_junk") {
    std::uint64_t s = 12345;
    std::string junk(4u << 20, '\0');
    for (char& c : junk) {
      s = s * 6364136223846793005ULL + 1442695040888963407ULL;
      c = static_cast<char>(s >> 56);
    }
    f << junk;
  } else {
    FAIL("unknown generator '" << kind << "'");
  }
}

struct Case {
  fs::path expect;
  std::string stem;
  fs::path input;  // empty: none
  std::vector<std::string> args;
  int exit{-1};
  std::vector<std::string> fragments;
  std::string generator, known_bug;
};

std::vector<Case> load_cases() {
  std::vector<Case> cases;
  for (const char* dir : {"tests/cli/bad", "tests/reliability/corpus"}) {
    const fs::path corpus = fs::path(GYROGONIO_SOURCE_DIR) / dir;
    if (!fs::is_directory(corpus)) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(corpus)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& p : files) {
      if (p.extension() != ".expect") continue;
      Case c;
      c.expect = p;
      c.stem = p.stem().string();
      for (const auto& q : files)
        if (q.stem() == c.stem && q.extension() != ".expect") c.input = q;
      std::istringstream in(read_file(p));
      std::string line, args;
      while (std::getline(in, line)) {
        if (line.starts_with("args: ")) args = line.substr(6);
        else if (line.starts_with("exit: ")) c.exit = std::stoi(line.substr(6));
        else if (line.starts_with("stderr: ")) c.fragments.push_back(line.substr(8));
        else if (line.starts_with("generate: ")) c.generator = line.substr(10);
        else if (line.starts_with("known-bug: ")) c.known_bug = line.substr(11);
      }
      std::istringstream a(args);
      for (std::string w; a >> w;) c.args.push_back(w);
      cases.push_back(c);
    }
  }
  return cases;
}

}  // namespace

TEST_CASE("bad-input corpus: exit codes, messages, inputs untouched, outputs never half-written",
          "[reliability][corpus]") {
  const std::vector<Case> cases = load_cases();
  REQUIRE(cases.size() >= 40);
  const fs::path scratch_root = fs::path(GYROGONIO_BINARY_DIR) / "reliability-corpus";
  fs::remove_all(scratch_root);
  fs::create_directories(scratch_root);
  const std::string good_cli = (fs::path(GYROGONIO_SOURCE_DIR) / "tests/cli/bad/good.csv").string();
  const std::string good_rel = (fs::path(GYROGONIO_SOURCE_DIR) / "tests/reliability/corpus/good.csv").string();
  int run_cases = 0, known = 0, generated = 0;
  for (const Case& c : cases) {
    const fs::path d = scratch_root / c.stem;
    fs::create_directories(d);
    fs::path input = c.input;
    const fs::path gen_dir = scratch_root / ("gen-" + c.stem);
    if (!c.generator.empty()) {
      fs::create_directories(gen_dir);
      input = gen_dir / (c.stem + ".csv");
      generate(c.generator, input);
      ++generated;
    }
    const fs::path out = d / "out.csv";
    const std::string sentinel = "sentinel: an earlier result that must survive a failed run\n";
    {
      std::ofstream f(out, std::ios::binary);
      f << sentinel;
    }
    const std::map<std::string, std::string> subst{{"{file}", input.string()},
                                                   {"{out}", out.string()},
                                                   {"{dir}", d.string()},
                                                   {"{good}", fs::exists(good_cli) ? good_cli : good_rel}};
    std::vector<std::string> args;
    for (std::string w : c.args) {
      for (const auto& [k, v] : subst)
        for (auto p = w.find(k); p != std::string::npos; p = w.find(k)) w.replace(p, k.size(), v);
      args.push_back(w);
    }
    // Every existing file named on the command line, except the output, is an input.
    std::map<std::string, std::uint64_t> before;
    for (const auto& a : args)
      if (a != out.string() && fs::is_regular_file(a)) before[a] = fingerprint(a);

    const Run r = run(args, d);
    ++run_cases;
    INFO("case " << c.stem << " (" << c.expect.parent_path().filename().string() << ")\nstderr: " << r.err.substr(0, 600));
    bool ok = r.rc == c.exit;
    for (const auto& f : c.fragments) ok = ok && r.err.find(f) != std::string::npos;
    if (!c.known_bug.empty()) {
      ++known;
      std::printf("corpus: KNOWN BUG %s: %s (exit %d)\n", c.stem.c_str(), c.known_bug.c_str(), r.rc);
      CHECK_FALSE(ok);  // fixed: remove the known-bug line from the case
    } else {
      CHECK(r.rc == c.exit);
      for (const auto& f : c.fragments) CHECK(r.err.find(f) != std::string::npos);
    }
    CHECK(r.rc < 128);  // no signal, no timeout
    for (const auto& [path, h] : before) {
      INFO("input " << path);
      CHECK(fingerprint(path) == h);
    }
    REQUIRE(fs::is_regular_file(out));  // an existing output is never deleted
    const std::string o = read_file(out);
    if (r.rc != 0) CHECK(o == sentinel);
    else CHECK((!o.empty() && o.back() == '\n'));
    std::size_t left = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++left;
    CHECK(left == 1u);  // out.csv only: no temporaries either way
    fs::remove_all(d);
    fs::remove_all(gen_dir);
  }
  std::printf("corpus: %d cases run (%d generated at test time, %d known bugs)\n", run_cases, generated, known);
  CHECK(run_cases >= 40);
}
