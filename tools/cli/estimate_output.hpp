// SPDX-License-Identifier: MIT
#pragma once
/// @file estimate_output.hpp
/// Where `estimate` puts its rows: the CSV of docs/conventions.md, streamed, or OpenSim's storage
/// format (io/sto.hpp), held until the end. And `estimate TRIALS... -o DIR`: one output per trial.
#include "cli/common.hpp"
#include "io/output.hpp"
#include "io/sto.hpp"

#include <gyrogonio/knee.hpp>

#include <fmt/format.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gyrogonio::cli {

enum class EstimateFormat { kCsv, kSto };

/// --format csv|sto, or (empty) from the output's name: .sto or .mot → sto, else csv.
EstimateFormat resolve_estimate_format(const std::string& format, const std::string& output);

/// One trial's output, written atomically (io::AtomicOutput) on commit().
class EstimateSink {
 public:
  /// `name`: the .sto header's name line (the trial's stem).
  EstimateSink(const std::string& path, EstimateFormat format, Convention conv, const std::string& name);
  void row(const KneeOutput<double>& o);
  /// Writes what is held to the temporary; commit() then replaces the destination.
  void finish();
  void commit() { out_.commit(); }

 private:
  EstimateFormat format_;
  Convention conv_;
  io::AtomicOutput out_;
  fmt::memory_buffer buf_;
  std::optional<io::StoWriter> sto_;
};

/// The columns of the .sto output after `time`: the angles and rates, degrees and deg/s.
const std::vector<std::string>& sto_columns();

/// A trial's file name without .csv, .csv.gz or .lcmlog ("stdin" for -).
std::string trial_stem(const std::string& trial);
/// The output name of a trial in `estimate TRIALS... -o DIR`: its file name without .csv, .csv.gz
/// or .lcmlog, plus ".csv" or ".sto".
std::string estimate_output_name(const std::string& trial, EstimateFormat format);

}  // namespace gyrogonio::cli

namespace gyrogonio::cli {

/// `estimate TRIALS... -o DIR`: the trials (after expand_inputs) and where each one's output goes.
struct ManyOutputs {
  std::vector<std::string> trials, outputs;
  std::string dir;
};

/// Plans the outputs of many trials in `dir` and refuses (Error{kUsage}), before anything is
/// written: no -o or -o -, standard input as a trial, `dir` an existing file or one of the input
/// directories, two trials with one output name. run_many() creates `dir` when missing.
ManyOutputs plan_many_outputs(const std::vector<std::string>& args, const std::string& dir, EstimateFormat format);

/// Creates the directory, then runs `one(trial, output, warnings)` for every trial on up to `jobs` threads (progress on stderr
/// when it is a terminal), then prints each trial's warnings in input order, prefixed with the
/// trial unless they name it already. The first failing trial's error (in input order) is rethrown
/// after the others have finished; the outputs of the trials that succeeded are written.
void run_many(const ManyOutputs& plan, int jobs,
              const std::function<void(const std::string&, const std::string&, std::vector<std::string>&)>& one);

}  // namespace gyrogonio::cli
