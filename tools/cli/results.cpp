// SPDX-License-Identifier: MIT
#include "cli/results.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <map>
#include <optional>

namespace gyrogonio::cli {

/// -m robust on a 6-axis trial: the 6-axis knee about the axes its planar columns were projected on.
KneeSeries six_axis_series(const io::Trial& t, const MethodOptions& p, double rate_hz) {
  HingeChoice h;
  h.thigh = t.thigh_hinge_axis;
  h.shank = t.shank_hinge_axis;
  h.stated = true;
  const auto rows = six_axis_knee_rows(t, p, rate_hz, p.six.hinge_online ? nullptr : &h);
  KneeSeries s;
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

EvalParams eval_params(std::vector<Method> methods, std::vector<double> cutoffs_hz, const MethodOptions& p,
                       ReferenceParams reference) {
  EvalParams s;
  s.methods = std::move(methods);
  s.cutoffs_hz = std::move(cutoffs_hz);
  s.knee = p.resolve_knee(std::nullopt, std::nullopt);
  if (std::find(s.methods.begin(), s.methods.end(), Method::Robust) != s.methods.end()) s.robust = p.resolve_robust();
  s.reference = reference;
  return s;
}

EvalTrial trial_view(const io::Trial& t, double rate_hz) {
  EvalTrial v;
  v.name = t.path;
  v.t_s = t.t_s;
  v.thigh = t.thigh;
  v.shank = t.shank;
  v.ref_knee_deg = t.ref_knee_deg;
  v.true_knee_deg = t.true_knee_deg;
  v.true_knee_vel_dps = t.true_knee_vel_dps;
  v.restarts = t.restarts;
  v.rate_hz = rate_hz;
  return v;
}

EvalTrial eval_trial(const io::Trial& t, const EvalParams& s, const MethodOptions& p) {
  const double rate = trial_rate(t, p);
  if (t.size() < 3) throw io::InputError(t.path, 1, 1, "too few samples to evaluate (need at least 3)");
  const KneeParams kp = p.knee_params(t.thigh_previous_null_dps, t.shank_previous_null_dps, rate);
  EvalTrial v = trial_view(t, rate);
  v.thigh_previous_null_dps = kp.thigh.previous_null_dps;
  v.shank_previous_null_dps = kp.shank.previous_null_dps;
  if (std::find(s.methods.begin(), s.methods.end(), Method::Robust) != s.methods.end()) {
    if (t.six_axis()) {
      v.robust_series = [&t, &p, rate] { return six_axis_series(t, p, rate); };
    } else {
      (void)p.robust_params(rate);  // its range errors, with the options' names
    }
  }
  for (double c : s.cutoffs_hz) {
    if (!(c < rate / 2)) {
      throw Error{kUsage, fmt::format("{}: --cutoffs {} Hz is not below half the sample rate ({} Hz)", t.path, c, rate / 2)};
    }
  }
  return v;
}

void evaluate_loaded(std::span<const io::Trial> trials, const EvalParams& s, const MethodOptions& p,
                     std::span<TrialResult> results, std::span<std::exception_ptr> errors) {
  std::vector<EvalTrial> views;
  std::vector<std::size_t> view_of(trials.size());  // trials[k] is views[view_of[k]] unless eval_trial failed
  for (std::size_t k = 0; k < trials.size(); ++k) {
    try {
      views.push_back(eval_trial(trials[k], s, p));
      view_of[k] = views.size() - 1;
    } catch (...) {
      errors[k] = std::current_exception();
    }
  }
  std::vector<TrialResult> out(views.size());
  std::vector<std::exception_ptr> failed(views.size());
  evaluate_trials(views, s, out, failed);
  for (std::size_t k = 0; k < trials.size(); ++k) {
    if (errors[k]) continue;
    if (failed[view_of[k]]) {
      errors[k] = failed[view_of[k]];
    } else {
      results[k] = std::move(out[view_of[k]]);
    }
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
