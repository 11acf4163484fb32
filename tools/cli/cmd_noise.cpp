// SPDX-License-Identifier: MIT
// gyrogonio noise: Table 5 of Williamson & Andrews 2001 — the high-frequency residual RMS of the
// goniometer, the rate-gyro integral and the accelerometer tilt during quiet standing, with and
// without FES, unfiltered and after a causal low-pass at each cut-off.
#include "cli/common.hpp"
#include "cli/results.hpp"
#include "cli/tables.hpp"
#include "io/output.hpp"

#include <gyrogonio/eval/noise.hpp>
#include <gyrogonio/eval/stats.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace gyrogonio::cli {

struct NoiseOptions : CommonOptions {
  std::vector<std::string> trials;
  std::vector<std::string> cutoffs{"none", "10", "5", "2.5"};
  std::string method{"B"};
  std::string fes{"auto"};
  std::string format{"text"};
  std::string output{"-"};
  int jobs{1};
};

namespace {

constexpr int kSignals = kNoiseSignals;  // goniometer, gyro integral, accelerometer (NoiseSignal)
constexpr const char* kSignalNames[kSignals] = {"Gonio", "Gyro integral", "Accel"};
constexpr const char* kSignalKeys[kSignals] = {"gonio", "gyro", "accel"};

struct NoiseResult {
  bool fes{false};
  NoiseResiduals figures;  ///< the library's (eval/noise.hpp)
  std::vector<std::string> warnings;
};

/// With FES or not: the `fes` column (majority of samples) or, without one, the file name
/// ("fes" as a word, but not "nofes", "no_fes", "no-fes" or "without").
bool trial_has_fes(const io::Trial& t, const std::string& mode, std::vector<std::string>& warnings) {
  if (mode == "on") return true;
  if (mode == "off") return false;
  if (!t.fes.empty() && mode != "name") {
    std::size_t on = 0, n = 0;
    for (double f : t.fes) {
      if (!std::isfinite(f)) continue;
      ++n;
      on += f > 0.5;
    }
    // A few unstimulated samples at the edges of a stimulated trial are normal.
    if (20 * std::min(on, n - on) > n) {
      warnings.push_back(fmt::format("{}: fes is 1 on {} of {} samples; counted as {} FES", t.path, on, n,
                                     2 * on >= n ? "with" : "without"));
    }
    return n > 0 && 2 * on >= n;
  }
  std::string name = t.path.substr(t.path.find_last_of('/') == std::string::npos ? 0 : t.path.find_last_of('/') + 1);
  for (auto& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  // Words are the runs of letters; "no"/"without" + one '_' or '-' + "fes" is a negation too.
  struct Word { std::string_view w; std::size_t end; };
  std::vector<Word> words;
  for (std::size_t i = 0; i < name.size();) {
    if (name[i] < 'a' || name[i] > 'z') { ++i; continue; }
    std::size_t j = i;
    while (j < name.size() && name[j] >= 'a' && name[j] <= 'z') ++j;
    words.push_back({std::string_view(name).substr(i, j - i), j});
    i = j;
  }
  bool any_fes = false;
  for (std::size_t k = 0; k < words.size(); ++k) {
    const std::string_view w = words[k].w;
    if (w == "nofes" || w == "withoutfes") return false;
    if ((w == "no" || w == "without") && k + 1 < words.size() && words[k + 1].w == "fes" &&
        words[k + 1].end - 3 == words[k].end + 1 && (name[words[k].end] == '_' || name[words[k].end] == '-'))
      return false;
    any_fes = any_fes || w == "fes";
  }
  return any_fes;
}

}  // namespace

void run_noise(const NoiseOptions& o) {
  const Format format = parse_format(o.format);
  const Method gyro = parse_methods({o.method}).front();
  if (gyro == Method::Acc) throw Error{kUsage, "noise: --method must be a rate-gyro method (A-F)"};
  const auto cut = parse_cutoffs(o.cutoffs);
  const TrialSet trial_set = guarded_trials(o, o.trials, false, {{o.output, "-o"}});
  const auto& paths = trial_set.paths;
  const io::TrialOptions& topts = trial_set.options;
  std::vector<NoiseResult> res(paths.size());
  parallel_for(paths.size(), o.jobs, true, [&](std::size_t i) {
    io::Trial t = io::load_trial(paths[i], topts);
    prepare_six_axis_trial(t, o.params);  // 6-axis: the hinge-plane projections
    if (t.size() < 16) throw io::InputError(t.path, 1, 1, "too few samples for the residual analysis (need 16)");
    NoiseResult& r = res[i];
    r.warnings = io::describe(t.stats, topts);
    r.fes = trial_has_fes(t, o.fes, r.warnings);
    const double rate = trial_rate(t, o.params);
    for (double c : cut) {
      if (!(c < rate / 2)) throw Error{kUsage, fmt::format("--cutoffs {} Hz is not below half the sample rate", c)};
    }
    if (!(rate > 5.0)) throw Error{kUsage, fmt::format("{}: the 2.5 Hz residual needs a sample rate above 5 Hz", t.path)};
    const KneeParams kp = o.params.knee_params(t.thigh_previous_null_dps, t.shank_previous_null_dps, rate);
    r.figures = noise_residuals(trial_view(t, rate), gyro, kp, cut);
  });
  for (const auto& r : res) {
    for (const auto& w : r.warnings) warn(w);
  }
  // Group by FES and summarise.
  std::size_t n_fes = 0;
  for (const auto& r : res) n_fes += r.fes;
  std::string out;
  if (format == Format::kCsv) {
    out = "group,signal,quantity,cutoff_hz,mean,sd,n\n";
  }
  std::vector<std::string> json_rows;  // the CSV's rows as objects, for --format json
  Table t;
  t.title = fmt::format("High-frequency residual RMS during quiet standing: mean (SD); {} trial(s) without FES, {} with",
                        res.size() - n_fes, n_fes);
  t.header = {""};
  for (int s = 0; s < kSignals; ++s) {
    t.header.push_back(std::string(kSignalNames[s]) + ", no FES");
    t.header.push_back(std::string(kSignalNames[s]) + ", FES");
  }
  for (int q = 0; q < 2; ++q) {
    for (std::size_t ci = 0; ci < cut.size(); ++ci) {
      std::vector<std::string> cells = {std::string(q == 0 ? "Angle (deg), " : "Velocity (deg/s), ") + cutoff_label(cut[ci])};
      for (int s = 0; s < kSignals; ++s) {
        for (int f = 0; f < 2; ++f) {
          std::vector<double> vals;
          for (const auto& r : res) {
            if (r.fes == (f == 1)) vals.push_back(r.figures.residual_rms[q][s][ci]);
          }
          const MeanSd m = mean_sd(vals);
          const int dec = q == 0 ? 3 : 2;
          cells.push_back(m.n == 0 ? "-"
                                   : fmt::format("{:.{}f}", m.mean, dec) +
                                         (m.n >= 2 ? fmt::format(" ({:.{}f})", m.sd, dec) : std::string()));
          if (format == Format::kJson && m.n > 0) {
            json_rows.push_back(fmt::format(
                "    {{\"group\": \"{}\", \"signal\": \"{}\", \"quantity\": \"{}\", \"cutoff_hz\": {}, "
                "\"mean\": {}, \"sd\": {}, \"n\": {}}}",
                f ? "with_fes" : "without_fes", kSignalKeys[s], q == 0 ? "angle_deg" : "velocity_dps",
                cut[ci] == 0 ? "null" : json_number(cut[ci]), json_number(m.mean), json_number(m.sd), m.n));
          }
          if (format == Format::kCsv && m.n > 0) {
            out += fmt::format("{},{},{},{},{},{},{}\n", f ? "with_fes" : "without_fes", kSignalKeys[s],
                               q == 0 ? "angle_deg" : "velocity_dps", cut[ci] == 0 ? "none" : fmt_double(cut[ci]),
                               fmt_double(m.mean), std::isfinite(m.sd) ? fmt_double(m.sd) : "", m.n);
          }
        }
      }
      t.rows.push_back(std::move(cells));
    }
  }
  t.notes.push_back("residual: the signal (causally low-passed at the cut-off, 2nd-order Butterworth) minus its own "
                    "zero-phase 2nd-order 2.5 Hz low-pass");
  t.notes.push_back(fmt::format("gonio: the reference column; gyro integral: method {}; accel: accelerometer tilt, "
                                "unfiltered; FES from the `fes` column, else the file name", o.method));
  if (format == Format::kJson) {
    // The CSV's rows as objects; cutoff_hz null = open bandwidth; sd null with one trial.
    out = fmt::format("{{\n  \"table\": \"noise\",\n  \"method\": {},\n  \"trials_without_fes\": {},\n"
                      "  \"trials_with_fes\": {},\n  \"residuals\": [\n{}\n  ]\n}}\n",
                      json_string(o.method), res.size() - n_fes, n_fes, fmt::join(json_rows, ",\n"));
  }
  if (format == Format::kText) out = render_tables_text({t});
  if (format == Format::kMarkdown) out = render_tables_markdown({t});
  io::write_file_atomically(o.output, out);
}

void setup_noise(CLI::App& app) {
  Command<NoiseOptions> cmd(app, "noise", "High-frequency residual of quiet-standing trials with and without FES: Table 5");
  CLI::App* sub = cmd.app();
  NoiseOptions* o = &cmd.options();
  sub->add_option("trials", o->trials, "Quiet-standing trial files, directories or globs")->required();
  sub->add_option("--cutoffs", o->cutoffs, "Causal 2nd-order low-pass cut-offs before the residual (none = open bandwidth)")
      ->delimiter(',')->capture_default_str();
  sub->add_option("-m,--method", o->method, "Rate-gyro method whose integral is analysed")->capture_default_str();
  sub->add_option("--fes", o->fes, "Which trials had FES: auto (the fes column, else 'fes' in the file name), name, on, off")
      ->check(CLI::IsMember({"auto", "name", "on", "off"}))->capture_default_str();
  sub->add_option("--format", o->format, "Output format")->check(CLI::IsMember({"text", "markdown", "csv", "json"}))->capture_default_str();
  sub->add_option("-o,--output", o->output, "Write the table here (- = stdout)")->capture_default_str();
  sub->add_option("-j,--jobs", o->jobs, "Trials processed in parallel (0 = all cores)")->capture_default_str();
  cmd.add_common();
  cmd.run(run_noise);
}

static const Registrar reg{40, setup_noise};

}  // namespace gyrogonio::cli
