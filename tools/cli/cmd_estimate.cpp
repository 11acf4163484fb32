// SPDX-License-Identifier: MIT
// gyrogonio estimate: per-sample knee angle, velocity, segment tilts, rates, nulls and flags.
// Streams: rows are converted, estimated and written one at a time, so memory stays flat. From a
// regular file the rows are read a block ahead on a second thread (RowPipe).
#include "cli/common.hpp"
#include "cli/estimate_output.hpp"
#include "cli/results.hpp"
#include "io/output.hpp"
#include "io/state_json.hpp"

#include <gyrogonio/methods.hpp>

#include <fmt/format.h>

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>
#include <utility>
#include <variant>

namespace gyrogonio::cli {

struct EstimateOptions : CommonOptions {
  std::vector<std::string> inputs;  ///< as given; one trial, or many with -o DIR
  std::string input;                ///< the trial run_estimate() reads
  std::string output{"-"};
  std::string format;               ///< --format csv|sto; empty: from the output's name
  int jobs{1};                      ///< many trials: how many at once
  std::string method{"F"};
  std::string convention{"flexion"};
  // in, params (method acc's low-pass in params.accel), config: CommonOptions
  std::string state_in;   ///< --state-in: start from this state
  std::string state_out;  ///< --state-out: write the final state here
  double thigh_null_dps{std::numeric_limits<double>::quiet_NaN()};  ///< robust: prior null (NaN: none)
  double shank_null_dps{std::numeric_limits<double>::quiet_NaN()};
  bool read_ahead{true};  ///< RowPipe for a regular file (off when --jobs already runs trials side by side)
};

namespace {

constexpr std::size_t kRateProbeRows = 256;   // rows buffered to find the nominal rate

/// Reads the rest of a TrialStream on a thread of its own, kRows rows at a time, so that reading
/// overlaps estimating and writing (issue 18). The rows, and the exception that ends them, arrive in
/// the file's order, the rows before a bad one first: what is written and what is reported are
/// those of the one-thread loop. At most kBlocks blocks wait, so memory stays flat. Only for a
/// regular file: from a pipe, a row must not wait for a block to fill.
class RowPipe {
 public:
  explicit RowPipe(io::TrialStream& s) : stream_(s), thread_([this] { produce(); }) {}
  RowPipe(const RowPipe&) = delete;
  RowPipe& operator=(const RowPipe&) = delete;
  ~RowPipe() {
    {
      std::lock_guard lock(m_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

  /// As TrialStream::next. After false the reading thread has ended: the stream's stats are complete.
  bool next(io::TrialRow& r) {
    if (at_ == current_.size()) {
      std::unique_lock lock(m_);
      cv_.wait(lock, [&] { return !full_.empty() || done_; });
      if (full_.empty()) {
        lock.unlock();
        if (thread_.joinable()) thread_.join();
        if (error_) std::rethrow_exception(error_);
        return false;
      }
      spare_.push_back(std::move(current_));
      current_ = std::move(full_.front());
      full_.pop_front();
      at_ = 0;
      lock.unlock();
      cv_.notify_all();
    }
    r = current_[at_++];
    return true;
  }

 private:
  static constexpr std::size_t kRows = 2048, kBlocks = 3;

  void produce() {
    std::vector<io::TrialRow> block;
    for (bool end = false; !end;) {
      {
        std::unique_lock lock(m_);
        cv_.wait(lock, [&] { return stop_ || full_.size() < kBlocks; });
        if (stop_) return;
        if (!spare_.empty()) {
          block = std::move(spare_.back());
          spare_.pop_back();
        }
      }
      block.clear();
      std::exception_ptr error;
      try {
        block.reserve(kRows);
        io::TrialRow r;
        while (block.size() < kRows && stream_.next(r)) block.push_back(r);
        end = block.size() < kRows;
      } catch (...) {
        error = std::current_exception();
        end = true;
      }
      {
        std::lock_guard lock(m_);
        if (!block.empty()) full_.push_back(std::move(block));
        block = {};
        if (end) {
          error_ = error;
          done_ = true;
        }
      }
      cv_.notify_all();
    }
  }

  io::TrialStream& stream_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<std::vector<io::TrialRow>> full_;   ///< read, in order
  std::vector<std::vector<io::TrialRow>> spare_;  ///< emptied, for reuse
  std::vector<io::TrialRow> current_;
  std::size_t at_{0};
  bool stop_{false}, done_{false};
  std::exception_ptr error_;
  std::thread thread_;  ///< last: starts once the rest is built
};

bool is_regular_file(const std::string& path) {
  struct stat st {};
  return path != "-" && ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

/// A 6-axis file (cli/six_axis.hpp): whole trial, the 6-axis knee for robust, hinge-plane projections for the rest.
/// From the open CSV `stream`, or the `loaded` trial (an .lcmlog of raw_imu_t messages). The same outputs,
/// CSV or .sto, as for a planar trial.
void run_estimate_on_six_axis(const EstimateOptions& o, io::TrialStream* stream, io::Trial* loaded,
                              const io::TrialOptions& topts, Method method, Convention conv, EstimateFormat format) {
  if (!o.state_in.empty() || !o.state_out.empty()) {
    throw Error{kUsage, "--state-in/--state-out are for planar trials (a 6-axis knee has no saved state yet)"};
  }
  if (!std::isnan(o.thigh_null_dps) || !std::isnan(o.shank_null_dps)) {
    throw Error{kUsage, "--thigh-null-dps/--shank-null-dps are for planar trials (a 6-axis knee finds its gyro bias "
                        "on three axes)"};
  }
  SixAxisEstimate e;
  e.method = method;
  e.params = &o.params;
  io::Trial t = stream ? io::load_rest(*stream) : std::move(*loaded);
  std::string note;
  const std::vector<KneeOutput<double>> rows = six_axis_estimate_rows(t, e, note);
  EstimateSink out(o.output, format, conv, trial_stem(o.input));
  for (const auto& r : rows) out.row(r);
  out.finish();
  out.commit();
  fmt::print(stderr, "gyrogonio: {}\n", note);
  for (const auto& w : io::describe(t.stats, topts)) warn(w);
}

}  // namespace

/// One trial to one output. Warnings go to stderr, or into `warnings` when given (many trials).
void run_estimate(const EstimateOptions& o, std::vector<std::string>* warnings = nullptr) {
  auto warn = [warnings](const std::string& w) {
    if (warnings) {
      warnings->push_back(w);
    } else {
      cli::warn(w);
    }
  };
  const EstimateFormat format = resolve_estimate_format(o.format, o.output);
  const Convention conv = parse_convention(o.convention);
  const Method method = parse_methods({o.method}).front();
  io::TrialOptions topts = o.in.to_trial_options(false, o.params.seg);
  apply_guard([&](io::FileGuard& g) {
    guard_trials(g, {o.input});
    guard_common(g, o.in, o.config);
    g.input(o.state_in, "--state-in");
    g.output(o.output, "-o");
    g.output(o.state_out, "--state-out");
  });
  if (method != Method::Robust && (!std::isnan(o.thigh_null_dps) || !std::isnan(o.shank_null_dps))) {
    throw Error{kUsage, "--thigh-null-dps/--shank-null-dps are for --method robust (methods A and D: "
                        "--thigh-previous-null-dps/--shank-previous-null-dps)"};
  }
  for (double v : {o.thigh_null_dps, o.shank_null_dps}) {
    if (!std::isnan(v) && !(std::abs(v) <= kMaxPlausibleRateDps)) {
      throw Error{kUsage, fmt::format("--thigh-null-dps/--shank-null-dps = {} is out of range: |value| <= {}", v,
                                      kMaxPlausibleRateDps)};
    }
  }
  const std::string state_text = o.state_in.empty() ? std::string() : io::read_state_file(o.state_in);

  // Rows come either from the streaming CSV reader or, for formats with a registered loader
  // (e.g. .lcmlog), from a loaded trial.
  std::unique_ptr<io::TrialStream> stream;
  std::unique_ptr<io::Trial> loaded;
  std::size_t loaded_i = 0;
  if (io::has_custom_loader(o.input)) {
    loaded = std::make_unique<io::Trial>(io::load_trial(o.input, topts));
    if (loaded->six_axis()) return run_estimate_on_six_axis(o, nullptr, loaded.get(), topts, method, conv, format);
  } else {
    stream = std::make_unique<io::TrialStream>(o.input, topts);
    if (stream->six_axis()) return run_estimate_on_six_axis(o, stream.get(), nullptr, topts, method, conv, format);
  }
  auto next = [&](io::TrialRow& r) {
    if (stream) return stream->next(r);
    if (loaded_i >= loaded->size()) return false;
    r.t_s = loaded->t_s[loaded_i];
    r.thigh = loaded->thigh[loaded_i];
    r.shank = loaded->shank[loaded_i];
    r.restart = std::binary_search(loaded->restarts.begin(), loaded->restarts.end(), loaded_i);
    ++loaded_i;
    return true;
  };

  std::vector<io::TrialRow> probe;
  io::TrialRow row;
  while (probe.size() < kRateProbeRows && next(row)) probe.push_back(row);
  if (probe.empty()) throw io::InputError(o.input, 2, 1, "no data rows after the header");
  double rate = o.params.sample_rate_hz;
  // A state carries the rate its windows were sized for: a piece of a trial continues at it.
  if (rate <= 0.0 && !state_text.empty()) rate = io::state_sample_rate_hz(state_text, o.state_in);
  if (rate <= 0.0) {
    std::vector<double> t;
    for (const auto& r : probe) t.push_back(r.t_s);
    rate = io::median_rate_hz(t);
    if (!std::isfinite(rate)) {
      throw io::InputError(o.input, 2, 1, "a single data row gives no sample rate: give --sample-rate-hz");
    }
    io::check_data_rate(o.input, rate);
  }
  std::optional<double> thigh_null, shank_null;
  if (loaded) {
    thigh_null = loaded->thigh_previous_null_dps;
    shank_null = loaded->shank_previous_null_dps;
  } else {
    std::tie(thigh_null, shank_null) = io::read_previous_day_nulls(o.input);
  }
  const EstimatorConfig spec = resolve_estimator(o.params, method, rate, thigh_null, shank_null);
  AnyKneeEstimator<double> est = make_estimator(spec);
  if (method == Method::Robust) {
    auto& r = std::get<MethodEstimator<Method::Robust, double>>(est.variant());
    if (!std::isnan(o.thigh_null_dps)) r.thigh().set_null_dps(o.thigh_null_dps);
    if (!std::isnan(o.shank_null_dps)) r.shank().set_null_dps(o.shank_null_dps);
  }
  if (!state_text.empty()) io::state_from_json(state_text, o.state_in, est, spec);
  std::uint32_t seen_flags = 0;
  const double first_t = probe.front().t_s;
  double last_t = first_t;

  EstimateSink out(o.output, format, conv, trial_stem(o.input));
  auto emit = [&](const io::TrialRow& r) {
    if (r.restart) est.reset();  // where the live bridge re-initialised (an .lcmlog's publisher restart)
    const KneeOutput<double> k = est.update(r);
    seen_flags |= k.flags;
    last_t = r.t_s;
    out.row(k);
  };
  for (const auto& r : probe) emit(r);
  probe.clear();
  probe.shrink_to_fit();
  if (stream && o.read_ahead && is_regular_file(o.input)) {
    RowPipe pipe(*stream);
    while (pipe.next(row)) emit(row);
  } else {
    while (next(row)) emit(row);
  }
  out.finish();
  // The state is complete before either file is replaced; both are atomic.
  std::unique_ptr<io::AtomicOutput> state_out;
  if (!o.state_out.empty()) {
    state_out = std::make_unique<io::AtomicOutput>(o.state_out);
    state_out->write(io::state_to_json(est, spec));
  }
  out.commit();
  if (state_out) state_out->commit();
  const bool thigh_moving = (seen_flags & kInitInMotion) != 0;
  const bool shank_moving = ((seen_flags >> kShankShift) & kInitInMotion) != 0;
  if (thigh_moving || shank_moving) {
    const char* which = thigh_moving && shank_moving ? "thigh and shank" : (thigh_moving ? "thigh" : "shank");
    if (method == Method::Robust) {
      warn(fmt::format("the trial did not start at rest ({}): robust took its null from --thigh-null-dps/"
                       "--shank-null-dps or the state (else 0) and flags kUncertain until it converged",
                       which));
    } else {
      warn(fmt::format("the trial did not start at rest ({}): the start-of-trial null and tilt are unreliable "
                       "(flag kInitInMotion, 1024)",
                       which));
    }
  }
  const io::InputStats& st = stream ? stream->stats() : loaded->stats;
  for (const auto& w : io::describe(st, topts)) warn(w);
  if (method != Method::Robust && method != Method::Acc && state_text.empty()) {
    if (auto w = short_trial_warning(o.input, last_t - first_t, o.params.seg.init_window_s)) warn(*w);
  }
}

/// One trial file as before (-o names a file; a directory there stays an I/O error, exit 4), or
/// many: several arguments, a directory or a quoted glob, with -o DIR.
void run_estimate_trials(const EstimateOptions& o) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const bool one = o.inputs.size() == 1 && !fs::is_directory(o.inputs.front(), ec) &&
                   o.inputs.front().find_first_of("*?[") == std::string::npos;
  if (one) {
    EstimateOptions single = o;
    single.input = o.inputs.front();
    run_estimate(single);
    return;
  }
  if (!o.state_in.empty() || !o.state_out.empty()) {
    throw Error{kUsage, "--state-in/--state-out are for one trial (a state continues one recording)"};
  }
  if (o.jobs < 0) throw Error{kUsage, fmt::format("--jobs {}: expected 0 (all cores) or more", o.jobs)};
  const EstimateFormat format = resolve_estimate_format(o.format, "");
  const ManyOutputs plan = plan_many_outputs(o.inputs, o.output, format);
  // Every trial, sidecar and option file against every output, before anything is written.
  apply_guard([&](io::FileGuard& g) {
    guard_trials(g, plan.trials);
    guard_common(g, o.in, o.config);
    for (const auto& out : plan.outputs) g.output(out, "-o");
  });
  run_many(plan, o.jobs, [&](const std::string& trial, const std::string& output, std::vector<std::string>& w) {
    EstimateOptions single = o;
    single.input = trial;
    single.output = output;
    single.format = format == EstimateFormat::kSto ? "sto" : "csv";
    single.read_ahead = job_threads(o.jobs) == 1;
    run_estimate(single, &w);
  });
  fmt::print(stderr, "gyrogonio: wrote {} file(s) to {}\n", plan.outputs.size(), o.output);
}

void setup_estimate(CLI::App& app) {
  Command<EstimateOptions> cmd(
      app, "estimate", "Per-sample knee angle and angular velocity of a trial (CSV or OpenSim .sto; many trials: -o DIR)");
  CLI::App* sub = cmd.app();
  EstimateOptions* o = &cmd.options();
  sub->add_option("trials", o->inputs,
                  "Trial CSV (canonical columns, or see --map); - reads standard input. Several trials, a "
                  "directory or a quoted glob: one output each in -o DIR")
      ->required();
  sub->add_option("-o,--output", o->output,
                  "Output CSV: t_s,knee_deg,knee_vel_dps,thigh_tilt_deg,shank_tilt_deg,thigh_rate_dps,"
                  "shank_rate_dps,thigh_null_dps,shank_null_dps,flags (- = stdout; written atomically). With "
                  "several trials: a directory (created if missing), one TRIAL_STEM.csv or .sto per trial")
      ->capture_default_str();
  sub->add_option("--format", o->format,
                  "csv, or sto: OpenSim's storage format (header, endheader, time and the angles and rates in "
                  "degrees, tab separated). Default: sto when -o ends in .sto or .mot, else csv")
      ->check(CLI::IsMember({"csv", "sto"}));
  sub->add_option("-j,--jobs", o->jobs, "Several trials: how many at once (0 = all cores)")->capture_default_str();
  add_method_choice(sub, o->method);
  sub->add_option("--convention", o->convention, "Print knee_deg as flexion (0 = straight) or included (180 - flexion, the paper's)")
      ->check(CLI::IsMember({"flexion", "included"}))->capture_default_str();
  add_accel_options(sub, o->params.accel, "Method acc: 2nd-order low-pass cut-off, 0 = unfiltered (Table 2)",
                    options::kMethodGroup);
  cmd.add_common();
  sub->add_option("--state-in", o->state_in,
                  "Start from this state (JSON, docs/state.md; refused when made with another method, rate or "
                  "parameters). Without --sample-rate-hz the state's rate is used")
      ->check(CLI::ExistingFile)->group("State");
  sub->add_option("--state-out", o->state_out, "Write the final state here (JSON, atomically)")->group("State");
  sub->add_option("--thigh-null-dps", o->thigh_null_dps,
                  "Robust: thigh gyro null used when the trial does not start at rest [default: 0]")
      ->group(options::kMethodGroup);
  sub->add_option("--shank-null-dps", o->shank_null_dps, "Robust: shank gyro null, as above")->group(options::kMethodGroup);
  sub->footer(
      "flags: bits 0-15 thigh, 16-31 shank; per segment 1 initialising, 2 null updated, 4 reset applied, "
      "8 non-finite input, 16 time gap, 32 time not increasing, 64 gyro saturated, 128 accel saturated, "
      "256 uncertain, 512 at rest, 1024 initialised in motion.");
  cmd.run(run_estimate_trials);
}

static const Registrar reg{20, setup_estimate};

}  // namespace gyrogonio::cli
