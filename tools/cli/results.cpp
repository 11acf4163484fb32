// SPDX-License-Identifier: MIT
#include "cli/results.hpp"

#include <gyrogonio/eval.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <map>
#include <optional>

namespace gyrogonio::cli {

double metric(const RowResult& r, int k) noexcept {
  switch (k) {
    case 0: return r.angle_ref;
    case 1: return r.vel_ref;
    case 2: return r.angle_raw;
    case 3: return r.vel_raw;
    case 4: return r.angle_true;
    case 5: return r.vel_true;
    default: return NAN;
  }
}

void set_metric(RowResult& r, int k, double v) noexcept {
  switch (k) {
    case 0: r.angle_ref = v; break;
    case 1: r.vel_ref = v; break;
    case 2: r.angle_raw = v; break;
    case 3: r.vel_raw = v; break;
    case 4: r.angle_true = v; break;
    case 5: r.vel_true = v; break;
    default: break;
  }
}

Series run_method(const io::Trial& t, Method m, const KneeParams& p, double rate_hz, const AccelOnlyParams& acc,
                  const RobustParams& robust) {
  AnyKneeEstimator<double> est(m, p, rate_hz, acc, robust);
  Series s;
  const std::size_t n = t.size();
  s.knee_deg.resize(n);
  s.knee_vel_dps.resize(n);
  s.flags.resize(n);
  auto restart = t.restarts.begin();
  for (std::size_t i = 0; i < n; ++i) {
    if (restart != t.restarts.end() && *restart == i) {  // the live bridge's REINIT (an .lcmlog)
      est.reset();
      ++restart;
    }
    const auto o = est.update(t.t_s[i], t.thigh[i], t.shank[i]);
    s.knee_deg[i] = o.knee_deg;
    s.knee_vel_dps[i] = o.knee_vel_dps;
    s.flags[i] = o.flags;
  }
  return s;
}

/// -m robust on a 6-axis trial: the 6-axis knee about the axes its planar columns were projected on.
Series six_axis_series(const io::Trial& t, const MethodOptions& p, double rate_hz) {
  HingeChoice h;
  h.thigh = t.thigh_hinge_axis;
  h.shank = t.shank_hinge_axis;
  h.stated = true;
  const auto rows = six_axis_knee_rows(t, p, rate_hz, p.six.hinge_online ? nullptr : &h);
  Series s;
  for (const auto& r : rows) {
    s.knee_deg.push_back(r.knee_deg);
    s.knee_vel_dps.push_back(r.knee_vel_dps);
    s.flags.push_back(r.flags);
  }
  return s;
}

double trial_rate(const io::Trial& t, const MethodOptions& p) {
  if (p.sample_rate_hz > 0.0) return p.sample_rate_hz;
  const double r = t.sample_rate_hz();
  if (!std::isfinite(r) || r <= 0.0) {
    throw io::InputError(t.path, 1, 1, "fewer than two samples: no sample rate (give --sample-rate-hz)");
  }
  io::check_data_rate(t.path, r);
  return r;
}

std::vector<double> causal_lowpass(std::span<const double> x, int order, double cutoff_hz, double rate_hz) {
  if (cutoff_hz <= 0.0) return {x.begin(), x.end()};
  const Sos sos = butterworth_lowpass(order, cutoff_hz, rate_hz);
  std::vector<double> y(x.size(), NAN);
  std::size_t i = 0;
  while (i < x.size()) {
    while (i < x.size() && !std::isfinite(x[i])) ++i;
    const std::size_t b = i;
    while (i < x.size() && std::isfinite(x[i])) ++i;
    if (i > b) {
      const auto part = sosfilt(sos, x.subspan(b, i - b), x[b]);
      std::copy(part.begin(), part.end(), y.begin() + static_cast<std::ptrdiff_t>(b));
    }
  }
  return y;
}

std::string row_key(const std::string& base, double cutoff_hz) {
  return cutoff_hz == 0.0 ? base : fmt::format("{}@{}", base, cutoff_hz);
}

std::pair<std::string, double> split_row_key(const std::string& key) {
  const auto at = key.find('@');
  if (at == std::string::npos) return {key, 0.0};
  double v = 0;
  io::parse_double(std::string_view(key).substr(at + 1), v);
  return {key.substr(0, at), v};
}

namespace {
void fill(RowResult& r, const std::vector<double>& angle, const std::vector<double>& vel, const Reference& ref,
          const std::vector<double>& raw, const std::vector<double>& raw_vel, const io::Trial& t) {
  r.angle_ref = rms_difference(angle, ref.angle_deg);
  r.vel_ref = rms_difference(vel, ref.velocity_dps);
  r.angle_raw = rms_difference(angle, raw);
  r.vel_raw = rms_difference(vel, raw_vel);
  if (t.has_truth()) {
    r.angle_true = rms_difference(angle, t.true_knee_deg);
    r.vel_true = rms_difference(vel, t.true_knee_vel_dps);
  }
}

/// One trial part-way through its evaluation: what every row is measured against, and the rows so far.
struct Evaluation {
  const io::Trial* t{nullptr};
  TrialResult res;
  double rate{NAN};
  KneeParams kp;
  Reference ref;
  std::vector<double> raw_vel;
};

/// The checks and the reference processing that come before any row (they throw as evaluate_trial does).
Evaluation begin_evaluation(const io::Trial& t, const EvalSettings& s) {
  Evaluation e;
  e.t = &t;
  e.res.trial = t.path;
  e.res.samples = t.size();
  e.rate = trial_rate(t, s.params);
  // Reported to 9 significant digits: 1 / median dt of a 100 Hz clock is 100.00000000000213, which is
  // 100 Hz; the estimators are sized with the exact value.
  e.res.rate_hz = std::stod(fmt::format("{:.9g}", e.rate));
  e.res.duration_s = t.size() > 1 ? t.t_s.back() - t.t_s.front() : 0.0;
  e.res.ref_cutoff_hz = s.ref_cutoff_hz;
  e.res.ref_order = s.ref_order;
  e.res.central_velocity = s.velocity_diff == VelocityDiff::kCentral;
  if (t.size() < 3) throw io::InputError(t.path, 1, 1, "too few samples to evaluate (need at least 3)");
  try {
    e.ref = process_reference(t.t_s, t.ref_knee_deg, s.ref_cutoff_hz, s.ref_order, s.velocity_diff);
  } catch (const std::invalid_argument& ex) {
    throw Error{kUsage, fmt::format("{}: reference processing: {}", t.path, ex.what())};
  }
  e.raw_vel = difference_velocity(t.t_s, t.ref_knee_deg, s.velocity_diff);
  e.kp = s.params.knee_params(t.thigh_previous_null_dps, t.shank_previous_null_dps, e.rate);
  return e;
}

/// Method m (not Acc) on the scalar path.
Series run_scalar(const Evaluation& e, Method m, const EvalSettings& s) {
  if (m == Method::Robust && e.t->six_axis()) return six_axis_series(*e.t, s.params, e.rate);
  return run_method(*e.t, m, e.kp, e.rate, {}, m == Method::Robust ? s.params.robust_params(e.rate) : RobustParams{});
}

void add_method_row(Evaluation& e, Method m, const Series& out) {
  RowResult r;
  r.row = std::string(method_name(m));
  fill(r, out.knee_deg, out.knee_vel_dps, e.ref, e.t->ref_knee_deg, e.raw_vel, *e.t);
  e.res.rows.push_back(std::move(r));
}

/// The rows after the methods': the accelerometer alone and the goniometer, at every cut-off.
TrialResult finish_evaluation(Evaluation& e, const EvalSettings& s) {
  const io::Trial& t = *e.t;
  const double rate = e.rate;
  const bool with_acc = std::find(s.methods.begin(), s.methods.end(), Method::Acc) != s.methods.end();
  for (double c : s.cutoffs) {
    if (!(c < rate / 2)) {
      throw Error{kUsage, fmt::format("{}: --cutoffs {} Hz is not below half the sample rate ({} Hz)", t.path, c, rate / 2)};
    }
  }
  if (with_acc) {
    for (double c : s.cutoffs) {
      const Series out = run_method(t, Method::Acc, e.kp, rate, AccelOnlyParams{c, 2});
      RowResult r;
      r.row = row_key("acc", c);
      fill(r, out.knee_deg, out.knee_vel_dps, e.ref, t.ref_knee_deg, e.raw_vel, t);
      e.res.rows.push_back(std::move(r));
    }
  }
  // The goniometer itself, causally filtered at each cut-off (Table 2's "Gonio" rows): against
  // the processed reference always, against truth when the trial has it.
  for (double c : s.cutoffs) {
    const auto angle = causal_lowpass(t.ref_knee_deg, 2, c, rate);
    const auto vel = difference_velocity(t.t_s, angle, s.velocity_diff);  // as the reference's (--velocity-diff)
    RowResult r;
    r.row = row_key("gonio", c);
    fill(r, angle, vel, e.ref, t.ref_knee_deg, e.raw_vel, t);
    e.res.rows.push_back(std::move(r));
  }
  return std::move(e.res);
}

/// Method m (one of A–F) over every live trial, in lock-step: one estimate_batch call per nominal
/// rate, as the lanes share one rate and one parameter set (the trials' KneeParams differ only in
/// the stored nulls, which BatchTrial carries). `out[i]` receives trial i's angle and velocity.
void run_lanes(std::span<const std::optional<Evaluation>> ev, Method m, std::span<Series> out, BatchStats* stats) {
  std::vector<bool> done(ev.size(), false);
  std::vector<BatchTrial<double>> trials;
  std::vector<BatchOutput<double>> outputs;
  for (std::size_t i = 0; i < ev.size(); ++i) {
    if (!ev[i] || done[i]) continue;
    const double rate = ev[i]->rate;
    trials.clear();
    outputs.clear();
    for (std::size_t j = i; j < ev.size(); ++j) {
      if (!ev[j] || done[j] || ev[j]->rate != rate) continue;
      done[j] = true;
      const Evaluation& e = *ev[j];
      const std::size_t n = e.t->size();
      out[j].knee_deg.resize(n);
      out[j].knee_vel_dps.resize(n);
      trials.push_back({e.t->t_s, e.t->thigh, e.t->shank, e.kp.thigh.previous_null_dps, e.kp.shank.previous_null_dps});
      outputs.push_back({.knee_deg = out[j].knee_deg, .knee_vel_dps = out[j].knee_vel_dps});
    }
    const BatchStats b = estimate_batch<double>(m, ev[i]->kp, rate, trials, outputs);
    if (stats != nullptr) {
      stats->lane_trials += b.lane_trials;
      stats->scalar_trials += b.scalar_trials;
      stats->lane_width = b.lane_width;
    }
  }
}

}  // namespace

TrialResult evaluate_trial(const io::Trial& t, const EvalSettings& s) {
  Evaluation e = begin_evaluation(t, s);
  for (Method m : s.methods) {
    if (m != Method::Acc) add_method_row(e, m, run_scalar(e, m, s));
  }
  return finish_evaluation(e, s);
}

void evaluate_trials(std::span<const io::Trial> trials, const EvalSettings& s, std::span<TrialResult> results,
                     std::span<std::exception_ptr> errors, BatchStats* stats) {
  if (results.size() != trials.size() || errors.size() != trials.size()) {
    throw std::invalid_argument("evaluate_trials: results and errors must be as long as trials");
  }
  // Each trial meets the same checks in the same order as in evaluate_trial, so its first failure
  // (and thus its exception) is the same; a failed trial drops out of the later steps.
  std::vector<std::optional<Evaluation>> ev(trials.size());
  auto guarded = [&](std::size_t i, auto&& step) {
    try {
      step();
    } catch (...) {
      errors[i] = std::current_exception();
      ev[i].reset();
    }
  };
  for (std::size_t i = 0; i < trials.size(); ++i) guarded(i, [&] { ev[i].emplace(begin_evaluation(trials[i], s)); });
  std::vector<Series> series(trials.size());
  for (Method m : s.methods) {
    if (m == Method::Acc) continue;
    if (batch_lanes_support(m)) {
      run_lanes(ev, m, series, stats);
      for (std::size_t i = 0; i < trials.size(); ++i) {
        // The lanes know no restarts: a trial with some (an .lcmlog's REINIT) runs on the scalar path.
        if (ev[i] && !trials[i].restarts.empty()) guarded(i, [&] { series[i] = run_scalar(*ev[i], m, s); });
        if (ev[i]) add_method_row(*ev[i], m, series[i]);
      }
    } else {
      for (std::size_t i = 0; i < trials.size(); ++i) {
        if (ev[i]) guarded(i, [&] { add_method_row(*ev[i], m, run_scalar(*ev[i], m, s)); });
      }
    }
  }
  for (std::size_t i = 0; i < trials.size(); ++i) {
    if (ev[i]) guarded(i, [&] { results[i] = finish_evaluation(*ev[i], s); });
  }
}

std::string json_string(std::string_view s) {
  std::string o = "\"";
  for (char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\r': o += "\\r"; break;
      case '\t': o += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          o += fmt::format("\\u{:04x}", static_cast<unsigned>(static_cast<unsigned char>(c)));
        } else {
          o += c;
        }
    }
  }
  return o + "\"";
}

std::string json_number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : "null"; }

std::string to_json_line(const TrialResult& r) {
  std::string s = fmt::format("{{\"trial\":{},\"samples\":{},\"rate_hz\":{},\"duration_s\":{},\"rows\":[",
                              json_string(r.trial), r.samples, json_number(r.rate_hz), json_number(r.duration_s));
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    const auto& row = r.rows[i];
    s += fmt::format("{}{{\"row\":{}", i ? "," : "", json_string(row.row));
    for (int k = 0; k < kMetricCount; ++k) s += fmt::format(",\"{}\":{}", kMetricNames[k], json_number(metric(row, k)));
    s += "}";
  }
  s += "]";
  // Only a non-default reference filter is written, so that default results stay as they were.
  if (r.ref_cutoff_hz != 2.5 || r.ref_order != 2) {
    s += fmt::format(",\"ref_cutoff_hz\":{},\"ref_order\":{}", json_number(r.ref_cutoff_hz), r.ref_order);
  }
  if (r.central_velocity) s += ",\"velocity_diff\":\"central\"";
  return s + "}";
}

namespace {

/// A minimal JSON reader for the lines to_json_line writes (objects, arrays, strings, numbers,
/// true/false/null), with byte columns for errors.
struct Json {
  enum Kind { kNull, kBool, kNumber, kString, kArray, kObject } kind{kNull};
  double number{0};
  bool boolean{false};
  std::string str;
  std::vector<Json> items;
  std::vector<std::pair<std::string, Json>> members;
  const Json* get(std::string_view k) const {
    for (const auto& [key, v] : members) {
      if (key == k) return &v;
    }
    return nullptr;
  }
};

class JsonParser {
 public:
  JsonParser(std::string_view text, const std::string& file, std::size_t line) : s_(text), file_(file), line_(line) {}
  Json parse_document() {
    Json v = value();
    ws();
    if (p_ != s_.size()) fail("unexpected text after the JSON value");
    return v;
  }
  [[noreturn]] void fail(const std::string& m) const { throw io::InputError(file_, line_, p_ + 1, m); }

 private:
  void ws() {
    while (p_ < s_.size() && (s_[p_] == ' ' || s_[p_] == '\t' || s_[p_] == '\r')) ++p_;
  }
  bool lit(std::string_view w) {
    if (s_.substr(p_, w.size()) == w) {
      p_ += w.size();
      return true;
    }
    return false;
  }
  Json value() {
    if (++depth_ > 64) fail("JSON nested too deeply");
    ws();
    Json v;
    if (p_ >= s_.size()) fail("expected a JSON value, found the end of the line");
    const char c = s_[p_];
    if (c == '{') {
      v.kind = Json::kObject;
      ++p_;
      ws();
      if (p_ < s_.size() && s_[p_] == '}') {
        ++p_;
      } else {
        for (;;) {
          ws();
          if (p_ >= s_.size() || s_[p_] != '"') fail("expected a string key");
          std::string k = string();
          ws();
          if (p_ >= s_.size() || s_[p_] != ':') fail("expected ':'");
          ++p_;
          v.members.emplace_back(std::move(k), value());
          ws();
          if (p_ < s_.size() && s_[p_] == ',') { ++p_; continue; }
          if (p_ < s_.size() && s_[p_] == '}') { ++p_; break; }
          fail("expected ',' or '}'");
        }
      }
    } else if (c == '[') {
      v.kind = Json::kArray;
      ++p_;
      ws();
      if (p_ < s_.size() && s_[p_] == ']') {
        ++p_;
      } else {
        for (;;) {
          v.items.push_back(value());
          ws();
          if (p_ < s_.size() && s_[p_] == ',') { ++p_; continue; }
          if (p_ < s_.size() && s_[p_] == ']') { ++p_; break; }
          fail("expected ',' or ']'");
        }
      }
    } else if (c == '"') {
      v.kind = Json::kString;
      v.str = string();
    } else if (lit("null")) {
      v.kind = Json::kNull;
    } else if (lit("true")) {
      v.kind = Json::kBool;
      v.boolean = true;
    } else if (lit("false")) {
      v.kind = Json::kBool;
    } else {
      v.kind = Json::kNumber;
      std::size_t e = p_;
      while (e < s_.size() && std::string_view("+-0123456789.eE").find(s_[e]) != std::string_view::npos) ++e;
      if (e == p_ || !io::parse_double(s_.substr(p_, e - p_), v.number) || !std::isfinite(v.number)) {
        fail("expected a JSON value");
      }
      p_ = e;
    }
    --depth_;
    return v;
  }
  std::string string() {
    ++p_;  // opening quote
    std::string o;
    while (p_ < s_.size() && s_[p_] != '"') {
      char c = s_[p_++];
      if (c == '\\') {
        if (p_ >= s_.size()) break;
        const char e = s_[p_++];
        switch (e) {
          case 'n': o += '\n'; break;
          case 'r': o += '\r'; break;
          case 't': o += '\t'; break;
          case 'b': o += '\b'; break;
          case 'f': o += '\f'; break;
          case 'u': {
            unsigned cp = 0;
            if (p_ + 4 > s_.size()) fail("truncated \\u escape");
            const auto r = std::from_chars(s_.data() + p_, s_.data() + p_ + 4, cp, 16);
            if (r.ptr != s_.data() + p_ + 4) fail("bad \\u escape");
            p_ += 4;
            if (cp < 0x80) {
              o += static_cast<char>(cp);
            } else if (cp < 0x800) {
              o += static_cast<char>(0xC0 | (cp >> 6));
              o += static_cast<char>(0x80 | (cp & 0x3F));
            } else {
              o += static_cast<char>(0xE0 | (cp >> 12));
              o += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
              o += static_cast<char>(0x80 | (cp & 0x3F));
            }
            break;
          }
          default: o += e;
        }
      } else {
        o += c;
      }
    }
    if (p_ >= s_.size()) fail("unterminated string");
    ++p_;
    return o;
  }
  std::string_view s_;
  const std::string& file_;
  std::size_t line_;
  std::size_t p_{0};
  int depth_{0};
};

}  // namespace

std::vector<TrialResult> read_json_lines(const std::string& path) {
  std::FILE* f = path == "-" ? stdin : std::fopen(path.c_str(), "rb");
  if (f == nullptr) io::throw_io_error("cannot open", path);
  std::string text;
  char buf[1 << 16];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  const bool err = std::ferror(f) != 0;
  if (f != stdin) std::fclose(f);
  if (err) io::throw_io_error("cannot read", path);
  std::vector<TrialResult> out;
  std::size_t line = 0, pos = 0;
  while (pos < text.size()) {
    auto nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    std::string_view l(text.data() + pos, nl - pos);
    pos = nl + 1;
    ++line;
    if (l.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    JsonParser p(l, path, line);
    const Json j = p.parse_document();
    auto need = [&](const char* key, Json::Kind kind) -> const Json& {
      const Json* v = j.kind == Json::kObject ? j.get(key) : nullptr;
      if (v == nullptr || v->kind != kind) {
        throw io::InputError(path, line, 1, fmt::format("expected a results line from `gyrogonio eval --results`: "
                                                        "no valid \"{}\"", key));
      }
      return *v;
    };
    // A value is a JSON number or null (absent); a number written as a string, or one out of its
    // range, is not silently taken or dropped (issue 12, class 9).
    auto number = [&](const Json* v, const std::string& what, double lo, bool lo_open) -> double {
      if (v == nullptr || v->kind == Json::kNull) return NAN;
      if (v->kind != Json::kNumber) {
        throw io::InputError(path, line, 1, fmt::format("{}: expected a number or null, found a {}", what,
                                                        v->kind == Json::kString ? "string" : "non-number"));
      }
      if (lo_open ? !(v->number > lo) : !(v->number >= lo)) {
        throw io::InputError(path, line, 1, fmt::format("{} = {} is out of range: {} {}", what, v->number,
                                                        lo_open ? ">" : ">=", lo));
      }
      return v->number;
    };
    TrialResult r;
    r.trial = need("trial", Json::kString).str;
    const double samples = number(&need("samples", Json::kNumber), "samples", 0.0, false);
    if (samples != std::floor(samples) || samples > 1e15) {
      throw io::InputError(path, line, 1, fmt::format("samples = {} is not a count", samples));
    }
    r.samples = static_cast<std::size_t>(samples);
    r.rate_hz = number(j.get("rate_hz"), "rate_hz", 0.0, true);
    r.duration_s = number(j.get("duration_s"), "duration_s", 0.0, false);
    r.ref_cutoff_hz = number(j.get("ref_cutoff_hz"), "ref_cutoff_hz", 0.0, true);
    if (std::isnan(r.ref_cutoff_hz)) r.ref_cutoff_hz = 2.5;
    const double order = number(j.get("ref_order"), "ref_order", 1.0, false);
    r.ref_order = std::isnan(order) ? 2 : static_cast<int>(order);
    if (!std::isnan(order) && (order != std::floor(order) || order > 8)) {
      throw io::InputError(path, line, 1, fmt::format("ref_order = {} is out of range: 1 to 8", order));
    }
    if (const Json* vd = j.get("velocity_diff")) {
      if (vd->kind != Json::kString || (vd->str != "central" && vd->str != "backward")) {
        throw io::InputError(path, line, 1, "velocity_diff: expected \"backward\" or \"central\"");
      }
      r.central_velocity = vd->str == "central";
    }
    for (const Json& row : need("rows", Json::kArray).items) {
      const Json* name = row.kind == Json::kObject ? row.get("row") : nullptr;
      if (name == nullptr || name->kind != Json::kString) {
        throw io::InputError(path, line, 1, "a row without a \"row\" name");
      }
      RowResult rr;
      rr.row = name->str;
      for (int k = 0; k < kMetricCount; ++k) {
        // RMS differences: never negative.
        set_metric(rr, k, number(row.get(kMetricNames[k]), fmt::format("{} of row \"{}\"", kMetricNames[k], rr.row), 0.0,
                                 false));
      }
      r.rows.push_back(std::move(rr));
    }
    out.push_back(std::move(r));
  }
  return out;
}

std::optional<std::string> short_trial_warning(const std::string& trial, double duration_s, double init_window_s) {
  if (!(duration_s < init_window_s)) return std::nullopt;
  return fmt::format("{}: the trial lasts {:.6g} s, less than the initialisation window (--init-window-s {:g}): "
                     "every sample is initialising, nothing after it is scored or estimated",
                     trial, duration_s, init_window_s);
}

}  // namespace gyrogonio::cli
