// SPDX-License-Identifier: MIT
// `gyrogonio eval` on the lock-step batch path (estimate_batch) against its scalar path
// (--no-batch): byte-identical tables and results files for any --jobs, on shipped trials and on
// copies made non-clean (a NaN cell, a time gap) that the batch hands back to the scalar path.
#include "cli_support.hpp"

#include "cli/results.hpp"

#include <catch2/catch_test_macros.hpp>

#include <algorithm>

using namespace clitest;

namespace {

const fs::path kData = fs::path(GYROGONIO_SOURCE_DIR) / "data";

/// Scratch directory in the build tree, emptied before and after.
struct BuildScratch {
  fs::path path;
  explicit BuildScratch(const std::string& name) : path(fs::path(GYROGONIO_BINARY_DIR) / "tests" / name) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~BuildScratch() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string operator/(const std::string& name) const { return (path / name).string(); }
};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  std::string l;
  while (std::getline(in, l)) v.push_back(l);
  return v;
}

std::string joined(const std::vector<std::string>& v) {
  std::string o;
  for (const auto& l : v) o += l + "\n";
  return o;
}

/// Copies a shipped trial and its nulls sidecar into `dir` under `stem`; returns the copy's path.
std::string copy_trial(const BuildScratch& dir, const std::string& shipped, const std::string& stem) {
  const std::string to = dir / (stem + ".csv");
  fs::copy_file(kData / (shipped + ".csv"), to, fs::copy_options::overwrite_existing);
  const fs::path nulls = kData / (shipped + ".nulls.csv");
  if (fs::exists(nulls)) fs::copy_file(nulls, dir / (stem + ".nulls.csv"), fs::copy_options::overwrite_existing);
  return to;
}

/// The trials of the test: shipped ones of different lengths (some sharing lanes), a copy with a
/// NaN thigh gyro cell, a copy with a 0.5 s gap. Fills `dir`; false without data/.
bool make_trials(const BuildScratch& dir) {
  const char* shipped[] = {"model_sweep_01", "model_sweep_02", "model_sit_stand_01", "able_sit_stand_sit_01",
                           "fes_sit_stand_sit_01", "walking",       "quiet_standing",     "model_sweep_03"};
  for (const char* s : shipped) {
    if (!fs::exists(kData / (std::string(s) + ".csv"))) return false;
  }
  for (const char* s : shipped) copy_trial(dir, s, s);
  // A NaN cell in the thigh gyro column (a sensor value: the trial is not clean).
  auto rows = lines_of(read_file(copy_trial(dir, "model_sweep_04", "nan_cell")));
  REQUIRE(rows.size() > 400);
  auto cells = split(rows[300]);
  REQUIRE(split(rows[0])[3] == "thigh_gz_dps");
  cells[3] = "nan";
  std::string row;
  for (std::size_t i = 0; i < cells.size(); ++i) row += (i ? "," : "") + cells[i];
  rows[300] = row;
  write_file(dir / "nan_cell.csv", joined(rows));
  // A 0.5 s gap (above --max-gap-s 0.25): rows 500-549 of a 100 Hz trial removed.
  rows = lines_of(read_file(copy_trial(dir, "model_sit_stand_02", "time_gap")));
  REQUIRE(rows.size() > 700);
  rows.erase(rows.begin() + 500, rows.begin() + 550);
  write_file(dir / "time_gap.csv", joined(rows));
  return true;
}

}  // namespace

TEST_CASE("eval: the batch path prints exactly what --no-batch prints, for any --jobs", "[e2e][eval][batch]") {
  BuildScratch dir("eval_batch_e2e");
  if (!make_trials(dir)) SKIP("no data/*.csv");
  const std::string trials = dir.path.string();
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{}, std::vector<std::string>{"--fast-atan2"},
        std::vector<std::string>{"--methods", "F,robust,B,acc", "--cutoffs", "none,5"}}) {
    for (const char* format : {"text", "json"}) {
      std::string want_out, want_results;
      for (const char* batch : {"", "--no-batch"}) {
        for (const char* jobs : {"1", "2"}) {
          std::vector<std::string> args{"eval", trials, "--format", format, "--jobs", jobs, "--no-progress",
                                        "--results", dir / "results.jsonl"};
          args.insert(args.end(), extra.begin(), extra.end());
          if (*batch) args.emplace_back(batch);
          const Run r = run(args, trials);
          INFO(joined(args) << r.err);
          REQUIRE(r.rc == 0);
          CHECK(r.err.find("nan_cell.csv") != std::string::npos);  // the warnings still appear
          const std::string results = read_file(dir / "results.jsonl");
          REQUIRE(!r.out.empty());
          if (want_out.empty()) {
            want_out = r.out;
            want_results = results;
          } else {
            CHECK(r.out == want_out);
            CHECK(results == want_results);
          }
        }
      }
    }
  }
}

TEST_CASE("eval: a failing trial gives the same error on the batch path", "[e2e][eval][batch]") {
  BuildScratch dir("eval_batch_error");
  if (!make_trials(dir)) SKIP("no data/*.csv");
  const auto rows = lines_of(read_file(dir / "walking.csv"));
  write_file(dir / "short.csv", joined({rows[0], rows[1], rows[2]}));  // too few samples to evaluate
  const std::string trials = dir.path.string();
  const Run scalar = run({"eval", trials, "--no-batch", "--jobs", "2"}, trials);
  REQUIRE(scalar.rc != 0);
  for (const char* jobs : {"1", "2"}) {
    const Run batch = run({"eval", trials, "--jobs", jobs}, trials);
    CHECK(batch.rc == scalar.rc);
    CHECK(batch.err == scalar.err);
    CHECK(batch.out == scalar.out);
  }
}

TEST_CASE("evaluate_trials: clean trials go through the lanes, results equal evaluate_trial", "[cli][eval][batch]") {
  BuildScratch dir("eval_batch_inproc");
  if (!make_trials(dir)) SKIP("no data/*.csv");
  gyrogonio::io::TrialOptions topts;
  topts.require_reference = true;
  std::vector<gyrogonio::io::Trial> trials;
  for (const auto& p : gyrogonio::cli::expand_inputs({dir.path.string()})) trials.push_back(gyrogonio::io::load_trial(p, topts));
  REQUIRE(trials.size() == 10);
  for (bool fast : {false, true}) {
    gyrogonio::cli::MethodOptions params;
    params.seg.fast_atan2 = fast;
    const gyrogonio::EvalParams s =
        gyrogonio::cli::eval_params(gyrogonio::cli::parse_methods({"A", "B", "C", "D", "E", "F", "acc"}), {0.0, 5.0}, params);
    std::vector<gyrogonio::EvalTrial> views;
    for (const auto& t : trials) views.push_back(gyrogonio::cli::eval_trial(t, s, params));
    std::vector<gyrogonio::TrialResult> got(trials.size());
    std::vector<std::exception_ptr> errors(trials.size());
    gyrogonio::BatchStats stats;
    gyrogonio::evaluate_trials(views, s, got, errors, &stats);
    // Six methods; the NaN-cell and gap copies run on the scalar path, the eight others in lanes.
    CHECK(stats.lane_trials == 6 * 8);
    CHECK(stats.scalar_trials == 6 * 2);
    for (std::size_t i = 0; i < trials.size(); ++i) {
      INFO(trials[i].path);
      REQUIRE(!errors[i]);
      const auto want = gyrogonio::evaluate_trial(views[i], s);
      CHECK(gyrogonio::cli::to_json_line(got[i]) == gyrogonio::cli::to_json_line(want));
    }
  }
}
