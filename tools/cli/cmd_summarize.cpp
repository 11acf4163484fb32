// SPDX-License-Identifier: MIT
// gyrogonio summarize: the eval tables from `eval --results` files, e.g. one per machine or per
// job-array task, so a large archive is evaluated in pieces and summarised in one step.
#include "cli/common.hpp"
#include "cli/results.hpp"
#include "cli/tables.hpp"
#include "io/output.hpp"

#include <memory>

namespace gyrogonio::cli {

void add_eval_output_options(CLI::App* sub, std::string& format, std::string& output, double& alpha,
                             std::string& p_adjust);

struct SummarizeOptions {
  std::vector<std::string> files;
  std::string format{"text"};
  std::string output{"-"};
  double alpha{0.01};
  std::string p_adjust{"none"};
  std::string config;
};

void run_summarize(const SummarizeOptions& o) {
  const Format format = parse_format(o.format);
  if (!(o.alpha > 0.0 && o.alpha < 1.0)) throw Error{kUsage, "--alpha must be in (0, 1)"};
  apply_guard([&](io::FileGuard& g) {
    for (const auto& f : o.files) g.input(f, "the results file");
    g.input(o.config, "--config");
    g.output(o.output, "-o");
  });
  std::vector<TrialResult> all;
  for (const auto& f : o.files) {
    auto part = read_json_lines(f);
    all.insert(all.end(), std::make_move_iterator(part.begin()), std::make_move_iterator(part.end()));
  }
  if (all.empty()) throw Error{kInputData, "no results in the given files"};
  for (const auto& r : all) {
    if (r.ref_cutoff_hz != all.front().ref_cutoff_hz || r.ref_order != all.front().ref_order) {
      throw Error{kInputData, fmt::format("{} and {} were scored against different reference filters (order {} at {} Hz, "
                                          "order {} at {} Hz): summarise them separately", all.front().trial, r.trial,
                                          all.front().ref_order, all.front().ref_cutoff_hz, r.ref_order, r.ref_cutoff_hz)};
    }
    if (r.central_velocity != all.front().central_velocity) {
      throw Error{kInputData, fmt::format("{} and {} were scored with different reference velocities (--velocity-diff "
                                          "{} and {}): summarise them separately", all.front().trial, r.trial,
                                          all.front().central_velocity ? "central" : "backward",
                                          r.central_velocity ? "central" : "backward")};
    }
  }
  sort_results(all);
  io::write_file_atomically(o.output, render(all, o.alpha, format, parse_p_adjust(o.p_adjust)));
}

void setup_summarize(CLI::App& app) {
  Command<SummarizeOptions> cmd(app, "summarize", "The eval tables from one or more `eval --results` JSON-lines files");
  CLI::App* sub = cmd.app();
  SummarizeOptions* o = &cmd.options();
  sub->add_option("results", o->files, "RESULTS.jsonl files (- = stdin)")->required();
  add_eval_output_options(sub, o->format, o->output, o->alpha, o->p_adjust);
  cmd.add_config();
  cmd.run(run_summarize);
}

static const Registrar reg{35, setup_summarize};

}  // namespace gyrogonio::cli
