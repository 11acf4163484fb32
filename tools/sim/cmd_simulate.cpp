// SPDX-License-Identifier: MIT
// `gyrogonio simulate`: write simulated trials with ground truth, one at a time, as a scenario
// set with its manifest, or regenerated from a manifest.
#include "cmd_simulate.hpp"

#include "gyrogonio/registry.hpp"
#include "options/command.hpp"
#include "io/errors.hpp"
#include "io/guard.hpp"
#include "io/output.hpp"
#include "sim.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace gyrogonio::cli {

namespace {

namespace fs = std::filesystem;
namespace gs = gyrogonio::sim;

struct SimulateOptions {
  gs::SimConfig config;
  std::string output;
  std::string set;
  std::string out_dir;
  std::string manifest;
  std::string sensor_model;
  bool ideal{false};
};

/// The per-trial options, shared by the subcommand and the manifest-line parser.
void add_trial_options(CLI::App& app, SimulateOptions& o) {
  for (const auto& p : gs::param_table()) {
    std::visit(
        [&](const auto& ref) {
          CLI::Option* opt = app.add_option(p.flag, ref(o.config), p.help)->capture_default_str()->group(p.group);
          if (p.flag == "--scenario") {
            std::vector<std::string> names;
            for (const auto& s : gs::scenarios()) names.push_back(s.first);
            opt->check(CLI::IsMember(names));
          } else if (p.flag == "--profile") {
            opt->check(CLI::IsMember({"able", "paraplegic"}));
          } else if (p.flag == "--fes") {
            opt->check(CLI::IsMember({"off", "stand", "on"}));
          } else if (p.flag == "--imu") {
            opt->check(CLI::IsMember({"planar", "6axis"}));
          } else if (p.flag == "--errors-frame") {
            opt->check(CLI::IsMember({"board", "segment"}));
          }
        },
        p.ref);
  }
  app.add_option("-o,--output", o.output, "trial CSV to write (its previous-day nulls go to <stem>.nulls.csv)")
      ->group("Output");
}

/// Through the one atomic writer (io/output.hpp): a full disk leaves the previous file, never half a row.
/// io::IoError: exit 4 (run_guarded).
void write_file(const fs::path& path, const std::string& text) { io::write_file_atomically(path.string(), text); }

/// Refuses to write a trial (or its sidecar) over the manifest being read, or over each other.
void guard_outputs(const fs::path& csv, const fs::path& nulls, const std::string& manifest) {
  io::FileGuard g;
  g.input(manifest, "--from-manifest");
  g.output(csv.string(), "-o");
  g.output(nulls.string(), "its sidecar");
  g.check();  // std::invalid_argument: exit 2 (run_guarded)
}

fs::path nulls_path(const fs::path& csv) {
  fs::path p = csv;
  p.replace_extension();
  return fs::path(p.string() + ".nulls.csv");
}

void write_trial(const gs::SimConfig& c, const fs::path& path, const std::string& manifest = {}) {
  guard_outputs(path, nulls_path(path), manifest);
  if (c.imu == "6axis") {
    const gs::Trial6 t6 = gs::simulate6(c);  // a parameter out of range: std::invalid_argument, exit 2
    if (path.has_parent_path()) {
      std::error_code ec;
      fs::create_directories(path.parent_path(), ec);
    }
    write_file(path, gs::trial6_csv(t6));
    write_file(nulls_path(path), gs::nulls6_csv(t6));
    return;
  }
  const gs::Trial t = gs::simulate(c);
  if (path.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(path.parent_path(), ec);
  }
  write_file(path, gs::trial_csv(t));
  write_file(nulls_path(path), gs::nulls_csv(t));
}

fs::path prepare_dir(const std::string& dir) {
  if (dir.empty()) throw Error{kUsage, "--out DIR is required with --set and --from-manifest"};
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error{kIo, fmt::format("cannot create {}: {}", dir, ec.message())};
  return fs::path(dir);
}

void run_from_manifest(const std::string& manifest, const fs::path& dir) {
  std::ifstream f(manifest);
  if (!f) throw Error{kIo, fmt::format("cannot read {}", manifest)};
  std::string line;
  int lineno = 0, n = 0;
  while (std::getline(f, line)) {
    ++lineno;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string prefix = "gyrogonio simulate ";
    if (line.compare(first, prefix.size(), prefix) != 0)
      throw Error{kInputData, fmt::format("{}:{}:{}: expected a line starting with '{}'", manifest, lineno, first + 1,
                                          prefix)};
    SimulateOptions o;
    CLI::App app{"manifest line"};
    add_trial_options(app, o);
    try {
      app.parse(line.substr(first + prefix.size()), false);
    } catch (const CLI::ParseError& e) {
      throw Error{kInputData, fmt::format("{}:{}: {}", manifest, lineno, e.what())};
    }
    gs::apply_imu_defaults(o.config, [&](std::string_view flag) { return app.count(std::string(flag)) > 0; });
    if (o.output.empty() || fs::path(o.output).is_absolute() || o.output.find("..") != std::string::npos)
      throw Error{kInputData, fmt::format("{}:{}: -o must name a file inside the output directory", manifest, lineno)};
    write_trial(o.config, dir / o.output, manifest);
    ++n;
  }
  write_file("-", fmt::format("wrote {} trials from {} to {}\n", n, manifest, dir.string()));
}

void run_set(const std::string& name, const fs::path& dir) {
  const std::vector<gs::SetEntry> set = gs::scenario_set(name);
  std::string manifest = fmt::format(
      "# gyrogonio simulate manifest: set '{}', one complete command line per trial.\n"
      "# Regenerate byte for byte: gyrogonio simulate --from-manifest manifest.txt --out DIR\n",
      name);
  for (const auto& e : set) {
    write_trial(e.config, dir / e.file);
    manifest += gs::command_line(e.config, e.file) + "\n";
  }
  write_file(dir / "manifest.txt", manifest);
  write_file("-", fmt::format("wrote {} trials and manifest.txt to {}\n", set.size(), dir.string()));
}

void run_simulate(const SimulateOptions& o) {
  if (!o.manifest.empty()) return run_from_manifest(o.manifest, prepare_dir(o.out_dir));
  if (!o.set.empty()) return run_set(o.set, prepare_dir(o.out_dir));
  if (o.output.empty()) throw Error{kUsage, "simulate: give -o FILE.csv, --set NAME --out DIR or --from-manifest FILE --out DIR"};
  write_trial(o.config, o.output);
}

}  // namespace

void setup_simulate(CLI::App& app) {
  std::string footer = "Scenarios:\n";
  for (const auto& s : gs::scenarios()) footer += fmt::format("  {:<16} {}\n", s.first, s.second);
  footer +=
      "\nOutput: the canonical trial CSV (t_s, thigh_ax_g, thigh_ay_g, thigh_gz_dps, shank_ax_g, shank_ay_g,\n"
      "shank_gz_dps, ref_knee_deg) plus fes (0/1) and the truth columns true_knee_deg, true_knee_vel_dps,\n"
      "true_thigh_tilt_deg, true_shank_tilt_deg; and <stem>.nulls.csv with the previous-day gyro nulls.\n"
      "Sets: 'paper' (8 sweeps, 6 model sit-stands, 6 able-bodied and 6 FES sit-stand-sit, quiet standing\n"
      "with and without FES, stand-to-sit, pendulum, walking, a 600 s trial), also named 'tuning' (every\n"
      "default was chosen on it); 'evaluation' (the same scenarios, other seeds, legs drawn from adult\n"
      "anthropometry: the documented figures come from it); 'shipped' (the data/ subset of 'evaluation').\n"
      "Accelerations are derived analytically from the chain kinematics; per-cluster constants (nulls,\n"
      "offsets, scale errors, misalignment) are drawn from the seed, each effect from its own stream.";
  options::Command<SimulateOptions> cmd(app, "simulate", "Simulate thigh/shank accelerometer + gyro trials with ground truth");
  CLI::App* sub = cmd.app();
  SimulateOptions* opts = &cmd.options();
  sub->footer(footer);
  add_trial_options(*sub, *opts);
  std::vector<std::string> set_names;
  for (const auto& s : gs::set_names()) set_names.push_back(s.first);
  auto* set = sub->add_option("--set", opts->set,
                              fmt::format("write a scenario set and its manifest into --out: {}", fmt::join(set_names, " | ")))
                  ->check(CLI::IsMember(set_names))
                  ->group("Output");
  auto* man = sub->add_option("--from-manifest", opts->manifest, "regenerate every trial of a manifest into --out")
                  ->check(CLI::ExistingFile)
                  ->group("Output");
  sub->add_option("--out", opts->out_dir, "output directory for --set and --from-manifest")->group("Output");
  std::vector<std::string> model_names;
  std::string model_help = "sensor errors by name, before the explicit options of this command line:";
  for (const auto& m : gs::sensor_models()) {
    model_names.push_back(m.first);
    model_help += fmt::format(" {} = {};", m.first, m.second);
  }
  model_help.back() = '.';
  sub->add_option("--sensor-model", opts->sensor_model, model_help)
      ->check(CLI::IsMember(model_names))
      ->excludes(set)
      ->excludes(man)
      ->group("Output");
  sub->add_flag("--ideal", opts->ideal,
                "switch every sensor and acquisition error off except those given explicitly on this command line")
      ->group("Output");
  set->excludes(man);
  cmd.run([sub](const SimulateOptions& given) {
    SimulateOptions o = given;
    if (!o.sensor_model.empty()) {
      gs::SimConfig model = gs::with_sensor_model(o.config, o.sensor_model);
      for (const auto& p : gs::param_table()) {
        if (!p.is_error || sub->count(p.flag) > 0) continue;
        std::visit([&](const auto& ref) { ref(o.config) = ref(model); }, p.ref);
      }
    }
    // A 6-axis board is a modern MEMS IMU: its full scales and converters unless given.
    gs::apply_imu_defaults(o.config, [&](std::string_view flag) { return sub->count(std::string(flag)) > 0; });
    if (o.ideal) {
      gs::SimConfig clean = gs::ideal(o.config);
      for (const auto& p : gs::param_table()) {
        if (!p.is_error || sub->count(p.flag) > 0) continue;
        std::visit([&](const auto& ref) { ref(o.config) = ref(clean); }, p.ref);
      }
    }
    run_simulate(o);
  });
}

namespace {
const Registrar reg{10, setup_simulate};
}  // namespace

}  // namespace gyrogonio::cli
