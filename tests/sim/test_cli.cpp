// SPDX-License-Identifier: MIT
// `gyrogonio simulate` driven in-process: help, single trials, --ideal, sets, manifests, errors.
#include "cmd_simulate.hpp"
#include "gyrogonio/registry.hpp"
#include "sim.hpp"

#include <catch2/catch_test_macros.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace gs = gyrogonio::sim;
namespace gc = gyrogonio::cli;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

void run(const std::string& args) {
  CLI::App app{"gyrogonio"};
  gc::setup_simulate(app);
  app.parse("simulate " + args, false);
}

int error_code(const std::string& args) {
  try {
    run(args);
  } catch (const gc::Error& e) {
    return e.code;
  } catch (const CLI::ParseError&) {
    return gc::kUsage;
  }
  return gc::kOk;
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::path(GYROGONIO_BINARY_DIR) / "test_sim_scratch" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

}  // namespace

TEST_CASE("simulate --help documents every scenario and parameter with its default", "[sim][cli]") {
  CLI::App app{"gyrogonio"};
  gc::setup_simulate(app);
  const std::string help = app.get_subcommand("simulate")->help();
  for (const auto& [name, desc] : gs::scenarios()) CHECK(help.find("  " + name + " ") != std::string::npos);
  for (const auto& p : gs::param_table()) {
    CAPTURE(p.flag);
    const auto at = help.find(p.flag + " ");
    REQUIRE(at != std::string::npos);
    CHECK(help.find('=', at) < help.find('\n', at));  // "--flag TYPE=default"
  }
  CHECK(help.find("--gyro-range-dps FLOAT=100") != std::string::npos);
  CHECK(help.find("--from-manifest") != std::string::npos);
}

TEST_CASE("simulate -o writes the trial and its previous-day nulls", "[sim][cli]") {
  const fs::path dir = scratch("single");
  run("--scenario sweep --seed 5 -o " + (dir / "a.csv").string());
  run("--scenario sweep --seed 5 -o " + (dir / "b.csv").string());
  CHECK(slurp(dir / "a.csv") == slurp(dir / "b.csv"));
  gs::SimConfig c;
  c.scenario = "sweep";
  c.seed = 5;
  const auto tr = gs::simulate(c);
  CHECK(slurp(dir / "a.csv") == gs::trial_csv(tr));
  const std::string nulls = slurp(dir / "a.nulls.csv");
  CHECK(nulls.rfind("segment,previous_day_null_dps\nthigh,", 0) == 0);
  CHECK(nulls.find("\nshank,") != std::string::npos);
  CHECK(nulls == gs::nulls_csv(tr));
}

TEST_CASE("simulate --ideal turns off every error not given explicitly", "[sim][cli]") {
  const fs::path dir = scratch("ideal");
  run("--ideal --gyro-noise-dps 0.7 --scenario walking -o " + (dir / "i.csv").string());
  gs::SimConfig c;
  c.scenario = "walking";
  c = gs::ideal(c);
  c.gyro_noise_dps = 0.7;
  CHECK(slurp(dir / "i.csv") == gs::trial_csv(gs::simulate(c)));
  c.gyro_noise_dps = 0.0;
  CHECK(slurp(dir / "i.csv") != gs::trial_csv(gs::simulate(c)));
}

TEST_CASE("simulate --set shipped reproduces data/ and --from-manifest regenerates it", "[sim][cli][data]") {
  const fs::path data = fs::path(GYROGONIO_SOURCE_DIR) / "data";
  const fs::path set = scratch("set"), regen = scratch("regen");
  run("--set shipped --out " + set.string());
  run("--from-manifest " + (data / "manifest.txt").string() + " --out " + regen.string());
  int n = 0;
  for (const auto& e : fs::directory_iterator(data)) {
    const auto name = e.path().filename().string();
    if (name == "README.md") continue;
    CAPTURE(name);
    const std::string want = slurp(e.path());
    CHECK(slurp(set / name) == want);
    if (name != "manifest.txt") CHECK(slurp(regen / name) == want);
    ++n;
  }
  CHECK(n >= 41);
}

TEST_CASE("simulate reports bad input with the documented exit codes", "[sim][cli]") {
  const fs::path dir = scratch("errors");
  CHECK(error_code("--rate-hz 5 -o " + (dir / "x.csv").string()) == gc::kUsage);
  CHECK(error_code("--scenario nope -o " + (dir / "x.csv").string()) == gc::kUsage);
  CHECK(error_code("--scenario sweep") == gc::kUsage);  // nowhere to write
  CHECK(error_code("--set shipped") == gc::kUsage);     // --out missing
  std::ofstream(dir / "bad.txt") << "gyrogonio simulate --scenario sweep --bogus 1 -o a.csv\n";
  CHECK(error_code("--from-manifest " + (dir / "bad.txt").string() + " --out " + dir.string()) == gc::kInputData);
  std::ofstream(dir / "escape.txt") << "gyrogonio simulate --scenario sweep -o ../a.csv\n";
  CHECK(error_code("--from-manifest " + (dir / "escape.txt").string() + " --out " + dir.string()) == gc::kInputData);
  CHECK(error_code("--scenario sweep -o " + (dir / "no" / "such" / "dir" / "x.csv").string()) == gc::kOk);
  fs::create_directories(dir / "blocked.csv");  // a directory where the file should go
  CHECK(error_code("--scenario sweep -o " + (dir / "blocked.csv").string()) == gc::kIo);
}
