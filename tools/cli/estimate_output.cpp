// SPDX-License-Identifier: MIT
#include "cli/estimate_output.hpp"

#include <gyrogonio/sample.hpp>

#include <fmt/compile.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <map>

namespace gyrogonio::cli {

namespace {

constexpr std::size_t kFlushBytes = 1 << 16;

void write_csv_row(fmt::memory_buffer& b, Convention conv, const KneeOutput<double>& o) {
  // The row is put together here and appended once.
  char line[9 * kFixed6MaxChars + 64];
  char* p = line;
  if (std::isfinite(o.t_s)) {
    p = fmt::format_to(p, FMT_COMPILE("{}"), o.t_s);  // shortest round trip, as fmt_double
  } else {
    const std::string t = fmt_double(o.t_s);
    std::memcpy(p, t.data(), t.size());
    p += t.size();
  }
  for (double v : {convert_angle(conv, o.knee_deg), convert_rate(conv, o.knee_vel_dps), o.thigh.tilt_deg,
                   o.shank.tilt_deg, o.thigh.rate_dps, o.shank.rate_dps, o.thigh.null_dps, o.shank.null_dps}) {
    *p++ = ',';
    p = write_fixed6(p, v);
  }
  *p++ = ',';
  p = std::to_chars(p, p + 16, o.flags).ptr;
  *p++ = '\n';
  b.append(line, p);
}

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

EstimateFormat resolve_estimate_format(const std::string& format, const std::string& output) {
  if (format == "csv") return EstimateFormat::kCsv;
  if (format == "sto") return EstimateFormat::kSto;
  if (!format.empty()) throw Error{kUsage, "--format " + format + ": expected csv or sto"};
  return io::has_sto_extension(output) ? EstimateFormat::kSto : EstimateFormat::kCsv;
}

const std::vector<std::string>& sto_columns() {
  static const std::vector<std::string> c = {"knee_deg",       "knee_vel_dps",   "thigh_tilt_deg",
                                             "shank_tilt_deg", "thigh_rate_dps", "shank_rate_dps"};
  return c;
}

EstimateSink::EstimateSink(const std::string& path, EstimateFormat format, Convention conv, const std::string& name)
    : format_(format), conv_(conv), out_(path) {
  if (format_ == EstimateFormat::kSto) {
    // The name line must not read as a key (=) or end the header: such characters become '_'.
    std::string n = name.empty() ? std::string("gyrogonio") : name;
    for (char& c : n) {
      if (c == '=' || c == '\r' || c == '\n') c = '_';
    }
    if (n.find("endheader") != std::string::npos) n = "gyrogonio";
    sto_.emplace(n, sto_columns(), true);
  } else {
    const std::string_view header =
        "t_s,knee_deg,knee_vel_dps,thigh_tilt_deg,shank_tilt_deg,thigh_rate_dps,shank_rate_dps,"
        "thigh_null_dps,shank_null_dps,flags\n";
    buf_.append(header.data(), header.data() + header.size());
  }
}

void EstimateSink::row(const KneeOutput<double>& o) {
  if (sto_) {
    // OpenSim requires time to increase: a dropped sample (time not increasing) is left out.
    constexpr std::uint32_t dropped = kTimeNonIncreasing | (kTimeNonIncreasing << kShankShift);
    if ((o.flags & dropped) != 0 || !std::isfinite(o.t_s)) return;
    const double v[] = {convert_angle(conv_, o.knee_deg), convert_rate(conv_, o.knee_vel_dps), o.thigh.tilt_deg,
                        o.shank.tilt_deg, o.thigh.rate_dps, o.shank.rate_dps};
    sto_->row(o.t_s, v);
    return;
  }
  write_csv_row(buf_, conv_, o);
  if (buf_.size() >= kFlushBytes) {
    out_.write({buf_.data(), buf_.size()});
    buf_.clear();
  }
}

void EstimateSink::finish() {
  if (sto_) {
    out_.write(sto_->finish());
    return;
  }
  out_.write({buf_.data(), buf_.size()});
  buf_.clear();
}

std::string trial_stem(const std::string& trial) {
  if (trial == "-") return "stdin";
  std::string name = std::filesystem::path(trial).filename().string();
  for (const char* ext : {".csv.gz", ".csv", ".lcmlog"}) {
    if (ends_with(name, ext) && name.size() > std::string_view(ext).size()) {
      name.resize(name.size() - std::string_view(ext).size());
      break;
    }
  }
  return name;
}

std::string estimate_output_name(const std::string& trial, EstimateFormat format) {
  return trial_stem(trial) + (format == EstimateFormat::kSto ? ".sto" : ".csv");
}

}  // namespace gyrogonio::cli

namespace gyrogonio::cli {

ManyOutputs plan_many_outputs(const std::vector<std::string>& args, const std::string& dir, EstimateFormat format) {
  namespace fs = std::filesystem;
  if (dir.empty() || dir == "-") {
    throw Error{kUsage, "estimate: several trials (or a directory) need -o DIR, one output file per trial in DIR"};
  }
  for (const auto& a : args) {
    if (a == "-") throw Error{kUsage, "estimate: standard input (-) can only be read as the one trial"};
  }
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw Error{kUsage, fmt::format("-o '{}' is a file: several trials need a directory (one output per trial)", dir)};
  }
  for (const auto& a : args) {
    if (fs::is_directory(a, ec) && fs::exists(dir, ec) && fs::equivalent(a, dir, ec)) {
      throw Error{kUsage, fmt::format("-o '{}' is the input directory '{}': the outputs would be mixed with the "
                                      "trials (and read as trials next time); choose another directory",
                                      dir, a)};
    }
  }
  ManyOutputs plan;
  plan.trials = expand_inputs(args);
  std::map<std::string, std::string> by_name;
  for (const auto& t : plan.trials) {
    const std::string name = estimate_output_name(t, format);
    const auto [it, fresh] = by_name.emplace(name, t);
    if (!fresh) {
      throw Error{kUsage, fmt::format("'{}' and '{}' would both be written to {}: rename one, or run them with "
                                      "different -o directories",
                                      it->second, t, (fs::path(dir) / name).string())};
    }
    plan.outputs.push_back((fs::path(dir) / name).string());
  }
  plan.dir = dir;
  return plan;
}

void run_many(const ManyOutputs& plan, int jobs,
              const std::function<void(const std::string&, const std::string&, std::vector<std::string>&)>& one) {
  std::error_code ec;
  std::filesystem::create_directories(plan.dir, ec);
  if (ec) throw io::IoError(fmt::format("{}: cannot create the directory: {}", plan.dir, ec.message()));
  const std::size_t n = plan.trials.size();
  std::vector<std::vector<std::string>> warnings(n);
  std::vector<std::exception_ptr> errors(n);
  parallel_for(n, jobs, true, [&](std::size_t i) {
    try {
      one(plan.trials[i], plan.outputs[i], warnings[i]);
    } catch (...) {
      errors[i] = std::current_exception();
    }
  });
  for (std::size_t i = 0; i < n; ++i) {
    for (const auto& w : warnings[i]) warn(w.rfind(plan.trials[i], 0) == 0 ? w : plan.trials[i] + ": " + w);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (errors[i]) std::rethrow_exception(errors[i]);
  }
}

}  // namespace gyrogonio::cli
