// SPDX-License-Identifier: MIT
// gyrogonio fit-chain: the robust method's cluster distances from a recording with motion.
// Runs the robust estimator over the trial, fits the distances its chain compensation can see
// (fit_chain() in robust.hpp: linear least squares on the residual specific force), runs
// again with the fitted geometry and fits again (--passes), then prints the distances and the
// options that give them to `estimate`, `eval` and `bridge`.
#include "cli/common.hpp"
#include "cli/results.hpp"
#include "io/output.hpp"

#include <gyrogonio/robust.hpp>
#include <gyrogonio/robust/fit.hpp>

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace gyrogonio::cli {

struct FitChainOptions : CommonOptions {
  std::string input;
  std::string format{"text"};
  int passes{2};
};

namespace {

struct Distance {
  const char* option;  // without the leading "--"
  double value;
  bool fitted;
  const char* how;     // how it was fitted, or why it was kept
};

/// One pass: the robust estimate with geometry `g`, recorded as fit samples (dropped time stamps
/// are left out: they would break the fit's central differences).
std::vector<ChainFitSample> estimate_pass(const io::Trial& tr, const KneeParams& kp, double rate, RobustParams rp,
                                       const ChainGeometry& g) {
  rp.geometry = g;
  RobustKneeEstimator<double> est(kp, rate, rp);
  std::vector<ChainFitSample> x;
  x.reserve(tr.size());
  for (std::size_t i = 0; i < tr.size(); ++i) {
    const auto& a = tr.thigh[i];
    const auto& b = tr.shank[i];
    const KneeOutput<double> o = est.update(tr.t_s[i], a, b);
    if ((o.thigh.flags | o.shank.flags) & (kTimeNonIncreasing | kInitialising)) continue;
    x.push_back({tr.t_s[i], a.ax_g, a.ay_g, a.gz_dps, b.ax_g, b.ay_g, b.gz_dps, o.thigh.tilt_deg, o.shank.tilt_deg,
                 o.thigh.null_dps, o.shank.null_dps});
  }
  return x;
}

/// The fitted geometry must be a leg: lengths in (0.05, 2) m, clusters on their segment, offsets
/// within 0.3 m (the simulator's ranges). Anything else means the recording cannot tell.
void check_plausible(const std::string& path, const ChainGeometry& g) {
  auto bad = [&](const char* name, double v, const char* range) {
    throw Error{kInputData, fmt::format("{}: the fitted {} is {:.3f} m, outside {}: the recording does not determine "
                                        "the cluster distances (more motion of both segments, or check --robust-chain)",
                                        path, name, v, range)};
  };
  if (!(g.thigh_length_m > 0.05 && g.thigh_length_m < 2.0)) bad("thigh_length_m", g.thigh_length_m, "(0.05, 2) m");
  if (!(g.shank_length_m > 0.05 && g.shank_length_m < 2.0)) bad("shank_length_m", g.shank_length_m, "(0.05, 2) m");
  if (!(g.thigh_cluster_m >= 0.0 && g.thigh_cluster_m <= g.thigh_length_m)) {
    bad("thigh_cluster_m", g.thigh_cluster_m, "[0, thigh_length_m]");
  }
  if (!(g.shank_cluster_m >= 0.0 && g.shank_cluster_m <= g.shank_length_m)) {
    bad("shank_cluster_m", g.shank_cluster_m, "[0, shank_length_m]");
  }
  if (!(std::abs(g.thigh_offset_m) <= 0.3)) bad("thigh_offset_m", g.thigh_offset_m, "[-0.3, 0.3] m");
  if (!(std::abs(g.shank_offset_m) <= 0.3)) bad("shank_offset_m", g.shank_offset_m, "[-0.3, 0.3] m");
}

}  // namespace

void run_fit_chain(const FitChainOptions& o) {
  if (o.passes < 1 || o.passes > 10) throw Error{kUsage, fmt::format("--passes {}: expected 1 to 10", o.passes)};
  io::TrialOptions topts = o.in.to_trial_options(false, o.params.seg);
  apply_guard([&](io::FileGuard& g) {
    guard_trials(g, {o.input});
    guard_common(g, o.in, o.config);
    g.output("-", "the output");
  });
  const io::Trial tr = io::load_trial(o.input, topts);
  if (tr.size() < 3) throw io::InputError(o.input, 2, 1, "fit-chain needs at least 3 data rows");
  const double rate = o.params.sample_rate_hz > 0.0 ? o.params.sample_rate_hz : tr.sample_rate_hz();
  if (!std::isfinite(rate)) throw io::InputError(o.input, 2, 1, "no sample rate from the time stamps: give --sample-rate-hz");
  if (!(o.params.sample_rate_hz > 0.0)) io::check_data_rate(o.input, rate);
  const KneeParams kp = o.params.knee_params(tr.thigh_previous_null_dps, tr.shank_previous_null_dps, rate);
  const RobustParams rp = o.params.robust_params(rate);
  if (rp.chain == ChainModel::kNone) {
    throw Error{kUsage, "--robust-chain none has no distances to fit: give --robust-chain hip or ankle"};
  }
  // Clipped samples carry no usable rate: leave out everything near the gyro's full scale.
  const double range = std::min(kp.thigh.gyro_range_dps, kp.shank.gyro_range_dps);
  const double max_rate = std::isfinite(range) ? 0.98 * range : std::numeric_limits<double>::infinity();

  ChainFit fit;
  fit.geometry = rp.geometry;
  for (int pass = 0; pass < o.passes; ++pass) {
    const std::vector<ChainFitSample> x = estimate_pass(tr, kp, rate, rp, fit.geometry);
    try {
      fit = fit_chain(rp.chain, x, fit.geometry, max_rate);
    } catch (const std::invalid_argument& e) {
      throw Error{kInputData, fmt::format("{}: {}", o.input, e.what())};
    }
    check_plausible(o.input, fit.geometry);
  }
  const ChainGeometry& g = fit.geometry;
  const std::size_t used = fit.samples;

  const bool hip = rp.chain == ChainModel::kHipFixed;
  const char* chain = hip ? "hip" : "ankle";
  // An observable distance that was not fitted belongs to a segment that hardly moved (fit_chain).
  auto distance = [&](const char* option, double value, bool fitted, bool observable,
                      const char* as = "fitted") -> Distance {
    if (fitted) return {option, value, true, as};
    if (!observable) {
      return {option, value, false,
              hip ? "kept (not observable with the hip fixed)" : "kept (not observable with the ankle fixed)"};
    }
    return {option, value, false, "kept (its segment hardly moves)"};
  };
  const std::vector<Distance> d = {
      distance("thigh-length-m", g.thigh_length_m, fit.thigh_length, hip),
      distance("thigh-cluster-m", g.thigh_cluster_m, fit.thigh_cluster, true),
      distance("thigh-offset-m", g.thigh_offset_m, fit.thigh_offset, true),
      distance("shank-length-m", g.shank_length_m, fit.shank_length, !hip),
      distance("shank-cluster-m", g.shank_cluster_m, fit.shank_cluster, true,
               hip ? "fitted as knee-to-cluster, given shank-length-m" : "fitted"),
      distance("shank-offset-m", g.shank_offset_m, fit.shank_offset, true),
  };
  std::string opts = fmt::format("--robust-chain {}", chain);
  for (const auto& x : d) opts += fmt::format(" --{} {:.4f}", x.option, x.value);

  std::string text;
  auto out = std::back_inserter(text);
  if (o.format == "options") {
    fmt::format_to(out, "{}\n", opts);
  } else if (o.format == "json") {
    std::string body;
    for (const auto& x : d) {
      if (!body.empty()) body += ", ";
      body += fmt::format("\"{}\": {{\"value_m\": {:.6f}, \"fitted\": {}}}", x.option, x.value,
                          x.fitted ? "true" : "false");
    }
    fmt::format_to(out, "{{\"trial\": {}, \"chain\": \"{}\", \"passes\": {}, \"sample_rate_hz\": {}, \"samples_used\": {}, "
               "\"thigh_moving\": {}, \"shank_moving\": {}, \"geometry\": {{{}}}, \"options\": {}}}\n",
               json_string(o.input), chain, o.passes, json_number(rate), used, fit.thigh_moving, fit.shank_moving, body,
               json_string(opts));
  } else {
    fmt::format_to(out, "fit-chain: {}, chain {} ({} fixed), {} pass{}, {:g} Hz, {} samples used ({} with the thigh, {} with "
               "the shank above 20 deg/s)\n",
               o.input, chain, chain, o.passes, o.passes == 1 ? "" : "es", rate, used, fit.thigh_moving, fit.shank_moving);
    for (const auto& x : d) fmt::format_to(out, "  --{:<16} {:8.4f} m  {}\n", x.option, x.value, x.how);
    fmt::format_to(out, "options: {}\n", opts);
  }
  io::write_file_atomically("-", text);
  for (const auto& w : io::describe(tr.stats, topts)) warn(w);
}

void setup_fit_chain(CLI::App& app) {
  Command<FitChainOptions> cmd(
      app, "fit-chain", "The robust method's cluster distances from a recording with motion of both segments (docs/robust.md)");
  CLI::App* sub = cmd.app();
  FitChainOptions* o = &cmd.options();
  sub->add_option("trial", o->input, "Trial CSV or .lcmlog; swinging or walking, both segments above 20 deg/s for 1 s or more")
      ->required();
  sub->add_option("--format", o->format, "text (table and options), json, or options (the options line alone)")
      ->check(CLI::IsMember({"text", "json", "options"}))->capture_default_str();
  sub->add_option("--passes", o->passes, "Estimate-then-fit passes; each starts from the previous fit (1-10)")
      ->capture_default_str();
  cmd.add_common(SixAxis::kNone);
  sub->footer(
      "The distances the chain model can see are fitted (hip fixed: thigh length, knee-to-thigh-cluster, "
      "knee-to-shank-cluster and both offsets; ankle fixed: shank length, both clusters, both offsets); the others "
      "are kept from the options given (--thigh-length-m etc., defaults otherwise). Exit 3 when the recording does "
      "not excite the chain.");
  cmd.run(run_fit_chain);
}

static const Registrar reg{55, setup_fit_chain};

}  // namespace gyrogonio::cli
