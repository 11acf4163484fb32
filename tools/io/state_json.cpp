// SPDX-License-Identifier: MIT
// An estimator's state as JSON (state_json.hpp, docs/state.md). One description of every struct
// (describe()) serves the writer, the reader and the parameter comparison alike.
#include "io/state_json.hpp"

#include "io/errors.hpp"
#include "io/output.hpp"

#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <type_traits>
#include <vector>

namespace gyrogonio::io {

namespace {

// --- a small JSON tree with positions ------------------------------------------------------------

struct JValue {
  enum Kind { kNull, kBool, kNumber, kString, kArray, kObject } kind{kNull};
  bool b{false};
  std::string text;  // the number's token, or the string's value
  std::vector<JValue> items;
  // An object's members as two parallel vectors: std::pair<std::string, JValue> would need JValue
  // complete here (clang with libstdc++ refuses it; std::vector of an incomplete type is allowed).
  std::vector<std::string> keys;
  std::vector<JValue> values;
  std::size_t line{1}, column{1};

  const JValue* find(std::string_view key) const {
    for (std::size_t i = 0; i < keys.size(); ++i) {
      if (keys[i] == key) return &values[i];
    }
    return nullptr;
  }
};

class Parser {
 public:
  Parser(std::string_view s, const std::string& file) : s_(s), file_(file) {}

  JValue document() {
    JValue v = value();
    skip_ws();
    if (i_ < s_.size()) fail("unexpected text after the JSON document");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& m) const { throw InputError(file_, line_, col_, m); }

  void advance() {
    if (s_[i_] == '\n') {
      ++line_;
      col_ = 1;
    } else {
      ++col_;
    }
    ++i_;
  }
  void skip_ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) advance();
  }
  void expect(char c) {
    skip_ws();
    if (i_ >= s_.size() || s_[i_] != c) fail(std::string("expected '") + c + "'");
    advance();
  }
  bool literal(std::string_view w) {
    if (s_.substr(i_, w.size()) != w) return false;
    for (std::size_t k = 0; k < w.size(); ++k) advance();
    return true;
  }

  JValue value() {
    skip_ws();
    if (++depth_ > 64) fail("nested too deeply");
    JValue v;
    v.line = line_;
    v.column = col_;
    if (i_ >= s_.size()) fail("unexpected end of the file: a value was expected");
    const char c = s_[i_];
    if (c == '{') {
      v.kind = JValue::kObject;
      advance();
      skip_ws();
      if (i_ < s_.size() && s_[i_] == '}') {
        advance();
      } else {
        for (;;) {
          skip_ws();
          if (i_ >= s_.size() || s_[i_] != '"') fail("expected a member name in quotes");
          std::string key = string_token();
          for (const auto& k : v.keys) {
            if (k == key) fail("member \"" + key + "\" appears twice");
          }
          expect(':');
          JValue member = value();
          v.keys.push_back(std::move(key));
          v.values.push_back(std::move(member));
          skip_ws();
          if (i_ < s_.size() && s_[i_] == ',') {
            advance();
            continue;
          }
          expect('}');
          break;
        }
      }
    } else if (c == '[') {
      v.kind = JValue::kArray;
      advance();
      skip_ws();
      if (i_ < s_.size() && s_[i_] == ']') {
        advance();
      } else {
        for (;;) {
          v.items.push_back(value());
          skip_ws();
          if (i_ < s_.size() && s_[i_] == ',') {
            advance();
            continue;
          }
          expect(']');
          break;
        }
      }
    } else if (c == '"') {
      v.kind = JValue::kString;
      v.text = string_token();
    } else if (literal("true")) {
      v.kind = JValue::kBool;
      v.b = true;
    } else if (literal("false")) {
      v.kind = JValue::kBool;
    } else if (literal("null")) {
      v.kind = JValue::kNull;
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      v.kind = JValue::kNumber;
      const std::size_t b = i_;
      while (i_ < s_.size() && (std::isdigit(static_cast<unsigned char>(s_[i_])) || s_[i_] == '-' || s_[i_] == '+' ||
                                s_[i_] == '.' || s_[i_] == 'e' || s_[i_] == 'E')) {
        advance();
      }
      v.text = std::string(s_.substr(b, i_ - b));
    } else {
      fail(std::string("unexpected character '") + c + "'");
    }
    --depth_;
    return v;
  }

  std::string string_token() {
    advance();  // the opening quote
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\\') {
        advance();
        if (i_ >= s_.size()) break;
        const char e = s_[i_];
        if (e == '"' || e == '\\' || e == '/') out.push_back(e);
        else if (e == 'n') out.push_back('\n');
        else if (e == 't') out.push_back('\t');
        else fail("unsupported escape in a string");
        advance();
        continue;
      }
      if (s_[i_] == '\n') fail("a string does not end on its line");
      out.push_back(s_[i_]);
      advance();
    }
    if (i_ >= s_.size()) fail("unterminated string");
    advance();
    return out;
  }

  std::string_view s_;
  const std::string& file_;
  std::size_t i_{0}, line_{1}, col_{1};
  int depth_{0};
};

// --- numbers ---------------------------------------------------------------------------------------

std::string number_text(double v) {
  if (std::isnan(v)) return "\"nan\"";
  if (std::isinf(v)) return v > 0 ? "\"inf\"" : "\"-inf\"";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round trip
  return std::string(buf, r.ptr);
}

template <class I>
std::string int_text(I v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// --- what every struct holds ----------------------------------------------------------------------

template <class V>
void describe(V& v, SegmentParams& p) {
  v.field("init_window_s", p.init_window_s);
  v.field("check_period_s", p.check_period_s);
  v.field("null_window_s", p.null_window_s);
  v.field("still_sigma_deg", p.still_sigma_deg);
  v.field("init_still_gyro_sd_dps", p.init_still_gyro_sd_dps);
  v.field("init_still_accel_sd_g", p.init_still_accel_sd_g);
  v.field("reset_window_s", p.reset_window_s);
  v.field("reset_threshold_deg", p.reset_threshold_deg);
  v.field("accel_filter_order", p.accel_filter_order);
  v.field("accel_filter_hz", p.accel_filter_hz);
  v.field("reset_rule", p.reset_rule);
  v.field("max_gap_s", p.max_gap_s);
  v.field("gyro_range_dps", p.gyro_range_dps);
  v.field("accel_range_g", p.accel_range_g);
  v.field("fast_atan2", p.fast_atan2);
  // previous_null_dps is not compared: methods A and D carry their stored null in the state.
}
template <class V>
void describe(V& v, KneeParams& p) {
  v.field("thigh", p.thigh);
  v.field("shank", p.shank);
  v.field("velocity_lowpass_hz", p.velocity_lowpass_hz);
}
template <class V>
void describe(V& v, AccelOnlyParams& p) {
  v.field("cutoff_hz", p.cutoff_hz);
  v.field("order", p.order);
  v.field("accel_range_g", p.accel_range_g);
  v.field("fast_atan2", p.fast_atan2);
}
template <class V>
void describe(V& v, ChainGeometry& g) {
  v.field("thigh_length_m", g.thigh_length_m);
  v.field("shank_length_m", g.shank_length_m);
  v.field("thigh_cluster_m", g.thigh_cluster_m);
  v.field("thigh_offset_m", g.thigh_offset_m);
  v.field("shank_cluster_m", g.shank_cluster_m);
  v.field("shank_offset_m", g.shank_offset_m);
}
template <class V>
void describe(V& v, RobustParams& p) {
  v.field("init_window_s", p.init_window_s);
  v.field("tau_motion_s", p.tau_motion_s);
  v.field("tau_rest_s", p.tau_rest_s);
  v.field("tau_recover_s", p.tau_recover_s);
  v.field("reconverge_s", p.reconverge_s);
  v.field("rest_window_s", p.rest_window_s);
  v.field("rest_check_period_s", p.rest_check_period_s);
  v.field("rest_noise_factor", p.rest_noise_factor);
  v.field("rest_gyro_min_dps", p.rest_gyro_min_dps);
  v.field("rest_gyro_max_dps", p.rest_gyro_max_dps);
  v.field("rest_accel_min_g", p.rest_accel_min_g);
  v.field("rest_accel_max_g", p.rest_accel_max_g);
  v.field("rest_null_tau_s", p.rest_null_tau_s);
  v.field("trusted_rest_s", p.trusted_rest_s);
  v.field("bias_bound_dps", p.bias_bound_dps);
  v.field("bias_motion_tau_s", p.bias_motion_tau_s);
  v.field("start_bias_tau_s", p.start_bias_tau_s);
  v.field("start_bias_max_dps", p.start_bias_max_dps);
  v.field("converged_drift_dps", p.converged_drift_dps);
  v.field("bridge_clipped_gyro", p.bridge_clipped_gyro);
  v.field("saturation_margin", p.saturation_margin);
  v.field("chain", p.chain);
  v.field("geometry", p.geometry);
  v.field("angular_accel_lowpass_hz", p.angular_accel_lowpass_hz);
  v.field("align_at_start", p.align_at_start);
  v.field("align_knee_deg", p.align_knee_deg);
  v.field("align_shank_tilt_deg", p.align_shank_tilt_deg);
}

template <class V>
void describe(V& v, PreviousDayNuller::State& s) {
  v.field("stored_null_dps", s.stored_null_dps);
}
template <class V>
void describe(V&, StartOfTrialNuller::State&) {}
template <class V>
void describe(V& v, AutoNuller::State& s) {
  v.field("acc_tilt_deg", s.acc_tilt_deg);
  v.field("gyro_dps", s.gyro_dps);
  v.field("last_sd_deg", s.last_sd_deg);
}
template <class V>
void describe(V&, NoResetter::State&) {}
template <class V>
void describe(V& v, AutoResetter::State& s) {
  v.field("filter", s.filter);
  v.field("gyro_tilt_deg", s.gyro_tilt_deg);
  v.field("acc_lp_deg", s.acc_lp_deg);
  v.field("valid_run", s.valid_run);
  v.field("restart", s.restart);
  v.field("last_lp_deg", s.last_lp_deg);
}
template <class V>
void describe(V& v, detail::StillnessSums& s) {
  v.field("ref_ax_g", s.ref_ax);
  v.field("ref_ay_g", s.ref_ay);
  v.field("ref_gz_dps", s.ref_gz);
  v.field("dx", s.dx);
  v.field("dy", s.dy);
  v.field("dg", s.dg);
  v.field("dx2", s.dx2);
  v.field("dy2", s.dy2);
  v.field("dg2", s.dg2);
  v.field("n", s.n);
}
template <class V, class NS, class RS>
void describe(V& v, SegmentState<NS, RS>& s) {
  v.field("t_prev_s", s.t_prev_s);
  v.field("started", s.started);
  v.field("have_acc", s.have_acc);
  v.field("acc_prev_deg", s.acc_prev_deg);
  v.field("acc_sum_deg", s.acc_sum_deg);
  v.field("gyro_sum_dps", s.gyro_sum_dps);
  v.field("init_count", s.init_count);
  v.field("since_init", s.since_init);
  v.field("tilt_deg", s.tilt_deg);
  v.field("null_dps", s.null_dps);
  v.field("last_rate_dps", s.last_rate_dps);
  v.field("null_preset", s.null_preset);
  v.field("init_in_motion", s.init_in_motion);
  v.field("init_window", s.still);
  v.field("nuller", s.nuller);
  v.field("resetter", s.resetter);
}
template <class V>
void describe(V& v, AccelOnlySegmentState& s) {
  v.field("filter", s.filter);
  v.field("have", s.have);
  v.field("t_seen_s", s.t_seen_s);
  v.field("seen", s.seen);
  v.field("t_prev_s", s.t_prev_s);
  v.field("raw_prev_deg", s.raw_prev_deg);
  v.field("tilt_deg", s.tilt_deg);
  v.field("rate_dps", s.rate_dps);
}
template <class V>
void describe(V& v, detail::KneeCombiner::State& s) {
  v.field("filter", s.filter);
  v.field("started", s.started);
}
template <class V, class SS>
void describe(V& v, KneeState<SS>& s) {
  v.field("thigh", s.thigh);
  v.field("shank", s.shank);
  v.field("velocity_filter", s.combiner);
}
template <class V>
void describe(V& v, detail::RestWindow::State& s) {
  v.field("t_s", s.t_s);
  v.field("gz_dps", s.gz_dps);
  v.field("ax_g", s.ax_g);
  v.field("ay_g", s.ay_g);
  v.field("tilt_deg", s.tilt_deg);
}
template <class V>
void describe(V& v, detail::ClipBridge::State& s) {
  v.field("history", s.hist);
  v.field("n_history", s.n_hist);
  v.field("phase", s.phase);
  v.field("sign", s.sign);
  v.field("t0_s", s.t0_s);
  v.field("T_s", s.T_s);
  v.field("last_T_s", s.last_T_s);
  v.field("slope_in", s.slope_in);
  v.field("integrated", s.integrated);
  v.field("pending", s.pending);
  v.field("after", s.after);
}
template <class V>
void describe(V& v, RobustSegmentState& s) {
  v.field("t_prev_s", s.t_prev_s);
  v.field("started", s.started);
  v.field("have_acc", s.have_acc);
  v.field("acc_prev_deg", s.acc_prev_deg);
  v.field("init_count", s.init_count);
  v.field("ref_ax", s.ref_ax);
  v.field("ref_ay", s.ref_ay);
  v.field("ref_gz", s.ref_gz);
  v.field("sum_ax", s.sum_ax);
  v.field("sum_ay", s.sum_ay);
  v.field("sum_gz", s.sum_gz);
  v.field("sum_dx", s.sum_dx);
  v.field("sum_dy", s.sum_dy);
  v.field("sum_ax2", s.sum_ax2);
  v.field("sum_ay2", s.sum_ay2);
  v.field("sum_gz2", s.sum_gz2);
  v.field("converged", s.converged);
  v.field("tracking", s.tracking);
  v.field("prior_null_dps", s.prior_null_dps);
  v.field("unconverged_since_s", s.unconverged_since_s);
  v.field("drift_lp_dps", s.drift_lp_dps);
  v.field("settled_from_s", s.settled_from_s);
  v.field("theta_g_deg", s.theta_g_deg);
  v.field("delta_deg", s.delta_deg);
  v.field("lp_x_g", s.lp_x_g);
  v.field("lp_y_g", s.lp_y_g);
  v.field("null_dps", s.null_dps);
  v.field("trusted_null_dps", s.trusted_null_dps);
  v.field("gyro_noise_dps", s.gyro_noise_dps);
  v.field("accel_noise_g", s.accel_noise_g);
  v.field("at_rest", s.at_rest);
  v.field("rest_since_s", s.rest_since_s);
  v.field("rest_gyro_mean_dps", s.rest_gyro_mean_dps);
  v.field("since_check", s.since_check);
  v.field("recover_until_s", s.recover_until_s);
  v.field("offset_deg", s.offset_deg);
  v.field("last_rate_dps", s.last_rate_dps);
  v.field("rest_window", s.rest);
  v.field("clip_bridge", s.bridge);
}
template <class V>
void describe(V& v, detail::AngularMotion::State& s) {
  v.field("have", s.have);
  v.field("rate_rps", s.w_rps);
  v.field("accel_rps2", s.acc_rps2);
}
template <class V>
void describe(V& v, RobustKneeState& s) {
  v.field("thigh", s.thigh);
  v.field("shank", s.shank);
  v.field("thigh_motion", s.thigh_motion);
  v.field("shank_motion", s.shank_motion);
  v.field("t_prev_s", s.t_prev_s);
  v.field("started", s.started);
  v.field("velocity_filter", s.combiner);
}

/// The parameters a method's estimator is made with, as one object.
struct ParamsView {
  Method method;
  StateSpec* spec;
};
template <class V>
void describe(V& v, ParamsView& p) {
  v.field("knee", p.spec->knee);
  if (p.method == Method::Acc) v.field("accel", p.spec->accel);
  if (p.method == Method::Robust) v.field("robust", p.spec->robust);
}

// --- enums as names ----------------------------------------------------------------------------

std::string enum_name(ResetRule r) { return r == ResetRule::kLiteral ? "literal" : "cumulative"; }
std::string enum_name(ChainModel c) {
  return c == ChainModel::kNone ? "none" : (c == ChainModel::kAnkleFixed ? "ankle" : "hip");
}
bool enum_parse(std::string_view s, ResetRule& r) {
  if (s == "cumulative") r = ResetRule::kCumulative;
  else if (s == "literal") r = ResetRule::kLiteral;
  else return false;
  return true;
}
bool enum_parse(std::string_view s, ChainModel& c) {
  if (s == "none") c = ChainModel::kNone;
  else if (s == "hip") c = ChainModel::kHipFixed;
  else if (s == "ankle") c = ChainModel::kAnkleFixed;
  else return false;
  return true;
}

// --- the describing visitors ---------------------------------------------------------------------

/// Writes members of one object; nested objects through describe().
class Writer {
 public:
  explicit Writer(int indent) : indent_(indent) {}
  std::string take() { return std::move(out_); }

  template <class T>
  void field(const char* key, T& v) {
    sep(key);
    put(v);
  }

  template <class T>
  void put(T& v);

  void sep(const char* key) {
    out_ += first_ ? "\n" : ",\n";
    first_ = false;
    out_.append(static_cast<std::size_t>(indent_ * 2), ' ');
    out_ += '"';
    out_ += key;
    out_ += "\": ";
  }

 private:
  void pair(double a, double b) {
    out_ += '[';
    out_ += number_text(a);
    out_ += ", ";
    out_ += number_text(b);
    out_ += ']';
  }
  std::string out_;
  int indent_;
  bool first_{true};
};

template <class T>
void Writer::put(T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    out_ += v ? "true" : "false";
  } else if constexpr (std::is_floating_point_v<T>) {
    out_ += number_text(static_cast<double>(v));
  } else if constexpr (std::is_integral_v<T>) {
    out_ += int_text(v);
  } else if constexpr (std::is_same_v<T, detail::Ring<double>>) {
    out_ += "{\"capacity\": ";
    out_ += int_text(v.capacity());
    out_ += ", \"values\": [";
    for (std::size_t i = v.size(); i-- > 0;) {
      out_ += number_text(v.back(i));
      if (i) out_ += ", ";
    }
    out_ += "]}";
  } else if constexpr (std::is_same_v<T, std::array<std::array<double, 2>, 4>>) {
    out_ += "[";
    for (std::size_t i = 0; i < 4; ++i) {
      pair(v[i][0], v[i][1]);
      if (i < 3) out_ += ", ";
    }
    out_ += "]";
  } else if constexpr (std::is_same_v<T, detail::ClipBridge::TG[detail::ClipBridge::kSlopeSamples]>) {
    out_ += "[";
    for (int i = 0; i < detail::ClipBridge::kSlopeSamples; ++i) {
      pair(v[i].t, v[i].g);
      if (i + 1 < detail::ClipBridge::kSlopeSamples) out_ += ", ";
    }
    out_ += "]";
  } else if constexpr (std::is_enum_v<T>) {
    out_ += '"';
    out_ += enum_name(v);
    out_ += '"';
  } else {
    Writer w(indent_ + 1);
    describe(w, v);
    std::string body = w.take();
    if (body.empty()) {
      out_ += "{}";
    } else {
      out_ += '{';
      out_ += body;
      out_ += '\n';
      out_.append(static_cast<std::size_t>(indent_ * 2), ' ');
      out_ += '}';
    }
  }
}

/// Reads members of one object into the fields described; `compare` instead checks that every value
/// equals the field's (the parameters), throwing std::invalid_argument naming the first difference.
class Reader {
 public:
  Reader(const JValue& obj, const std::string& file, std::string path, bool compare)
      : obj_(obj), file_(file), path_(std::move(path)), compare_(compare) {}

  template <class T>
  void field(const char* key, T& v) {
    const JValue* j = obj_.find(key);
    const std::string name = path_.empty() ? std::string(key) : path_ + "." + key;
    if (!j) throw InputError(file_, obj_.line, obj_.column, "the member \"" + name + "\" is missing");
    get(*j, name, v);
  }

 private:
  [[noreturn]] void bad(const JValue& j, const std::string& name, const std::string& what) const {
    throw InputError(file_, j.line, j.column, "\"" + name + "\": " + what);
  }

  double number(const JValue& j, const std::string& name) const {
    if (j.kind == JValue::kString) {
      if (j.text == "inf") return std::numeric_limits<double>::infinity();
      if (j.text == "-inf") return -std::numeric_limits<double>::infinity();
      if (j.text == "nan") return std::numeric_limits<double>::quiet_NaN();
    }
    if (j.kind != JValue::kNumber) bad(j, name, "expected a number");
    double d = 0.0;
    const auto r = std::from_chars(j.text.data(), j.text.data() + j.text.size(), d);
    if (r.ec != std::errc{} || r.ptr != j.text.data() + j.text.size()) bad(j, name, "not a number: " + j.text);
    return d;
  }

  template <class T>
  void check_equal(const std::string& name, const T& mine, const T& theirs, const std::string& shown) const {
    if (!compare_) return;
    bool same;
    if constexpr (std::is_floating_point_v<T>) {
      same = mine == theirs || (std::isnan(mine) && std::isnan(theirs));
    } else {
      same = mine == theirs;
    }
    if (!same) {
      throw std::invalid_argument(file_ + ": the state was made with " + name + " = " + shown + ", this run has " +
                                  shown_of(mine) + ": refusing a state of other parameters");
    }
  }
  template <class T>
  static std::string shown_of(const T& v) {
    if constexpr (std::is_same_v<T, bool>) return v ? "true" : "false";
    else if constexpr (std::is_floating_point_v<T>) return number_text(static_cast<double>(v));
    else if constexpr (std::is_enum_v<T>) return enum_name(v);
    else return int_text(v);
  }

  template <class T>
  void get(const JValue& j, const std::string& name, T& v) {
    if constexpr (std::is_same_v<T, bool>) {
      if (j.kind != JValue::kBool) bad(j, name, "expected true or false");
      check_equal(name, v, j.b, j.b ? "true" : "false");
      v = j.b;
    } else if constexpr (std::is_floating_point_v<T>) {
      const double d = number(j, name);
      check_equal(name, static_cast<double>(v), d, j.kind == JValue::kString ? j.text : j.text);
      v = static_cast<T>(d);
    } else if constexpr (std::is_integral_v<T>) {
      if (j.kind != JValue::kNumber) bad(j, name, "expected an integer");
      T x{};
      const auto r = std::from_chars(j.text.data(), j.text.data() + j.text.size(), x);
      if (r.ec != std::errc{} || r.ptr != j.text.data() + j.text.size()) bad(j, name, "not an integer: " + j.text);
      check_equal(name, v, x, j.text);
      v = x;
    } else if constexpr (std::is_enum_v<T>) {
      T x{};
      if (j.kind != JValue::kString || !enum_parse(j.text, x)) bad(j, name, "unknown value");
      check_equal(name, v, x, j.text);
      v = x;
    } else if constexpr (std::is_same_v<T, detail::Ring<double>>) {
      if (j.kind != JValue::kObject) bad(j, name, "expected {\"capacity\": N, \"values\": [...]}");
      const JValue* cap = j.find("capacity");
      const JValue* vals = j.find("values");
      if (!cap || !vals || vals->kind != JValue::kArray) bad(j, name, "expected {\"capacity\": N, \"values\": [...]}");
      std::size_t c = 0;
      get(*cap, name + ".capacity", c);
      if (c != v.capacity()) {
        bad(*cap, name, "window of " + int_text(c) + " samples, this estimator's holds " + int_text(v.capacity()));
      }
      if (vals->items.size() > c) bad(*vals, name, "more values than the capacity");
      v.clear();
      for (const JValue& x : vals->items) v.push(number(x, name));
    } else if constexpr (std::is_same_v<T, std::array<std::array<double, 2>, 4>>) {
      if (j.kind != JValue::kArray || j.items.size() != 4) bad(j, name, "expected 4 pairs");
      for (std::size_t i = 0; i < 4; ++i) {
        const JValue& p = j.items[i];
        if (p.kind != JValue::kArray || p.items.size() != 2) bad(p, name, "expected a pair of numbers");
        v[i][0] = number(p.items[0], name);
        v[i][1] = number(p.items[1], name);
      }
    } else if constexpr (std::is_same_v<T, detail::ClipBridge::TG[detail::ClipBridge::kSlopeSamples]>) {
      constexpr auto n = static_cast<std::size_t>(detail::ClipBridge::kSlopeSamples);
      if (j.kind != JValue::kArray || j.items.size() != n) bad(j, name, "expected " + int_text(n) + " pairs");
      for (std::size_t i = 0; i < n; ++i) {
        const JValue& p = j.items[i];
        if (p.kind != JValue::kArray || p.items.size() != 2) bad(p, name, "expected a pair of numbers");
        v[i].t = number(p.items[0], name);
        v[i].g = number(p.items[1], name);
      }
    } else {
      if (j.kind != JValue::kObject) bad(j, name, "expected an object");
      Reader r(j, file_, name, compare_);
      describe(r, v);
    }
  }

  const JValue& obj_;
  const std::string& file_;
  std::string path_;
  bool compare_;
};

}  // namespace

std::string state_to_json(const AnyKneeEstimator<double>& est, const StateSpec& spec_in,
                          std::optional<std::int64_t> time_origin_utime_us) {
  StateSpec spec = spec_in;
  AnyKneeEstimator<double>::State st = est.get_state();
  Writer body(1);
  ParamsView pv{est.method(), &spec};
  body.field("params", pv);
  std::visit([&](auto& s) { body.field("state", s); }, st);
  return "{\n  \"format\": \"" + std::string(kStateFormat) + "\",\n  \"version\": " + int_text(kStateVersion) +
         ",\n  \"method\": \"" + std::string(method_name(est.method())) + "\",\n  \"sample_rate_hz\": " +
         number_text(spec.sample_rate_hz) + "," +
         (time_origin_utime_us ? "\n  \"time_origin_utime_us\": " + int_text(*time_origin_utime_us) + "," : std::string()) +
         body.take() + "\n}\n";
}

void save_state(const std::string& path, const AnyKneeEstimator<double>& est, const StateSpec& spec,
                std::optional<std::int64_t> time_origin_utime_us) {
  write_file_atomically(path, state_to_json(est, spec, time_origin_utime_us));
}

std::optional<std::int64_t> state_from_json(std::string_view text, const std::string& file,
                                            AnyKneeEstimator<double>& est, const StateSpec& spec_in) {
  const JValue doc = Parser(text, file).document();
  if (doc.kind != JValue::kObject) throw InputError(file, doc.line, doc.column, "a state file is a JSON object");
  auto member = [&](const char* key, JValue::Kind kind, const char* what) -> const JValue& {
    const JValue* j = doc.find(key);
    if (!j) throw InputError(file, doc.line, doc.column, std::string("the member \"") + key + "\" is missing");
    if (j->kind != kind) throw InputError(file, j->line, j->column, std::string("\"") + key + "\": expected " + what);
    return *j;
  };
  const JValue& format = member("format", JValue::kString, "a string");
  if (format.text != kStateFormat) {
    throw InputError(file, format.line, format.column,
                     "not a gyrogonio state (format \"" + format.text + "\", expected \"" + std::string(kStateFormat) + "\")");
  }
  const JValue& version = member("version", JValue::kNumber, "a number");
  if (version.text != int_text(kStateVersion)) {
    throw InputError(file, version.line, version.column,
                     "state format version " + version.text + " is not supported (this build reads version " +
                         int_text(kStateVersion) + ")");
  }
  const JValue& method = member("method", JValue::kString, "a string");
  if (method.text != method_name(est.method())) {
    throw std::invalid_argument(file + ": the state was made with method " + method.text + ", this run uses " +
                                std::string(method_name(est.method())) + ": refusing a state of another method");
  }
  // Parameters first (compared, nothing changed), then the state into a copy: `est` changes only
  // when everything read.
  StateSpec spec = spec_in;
  {
    Reader r(doc, file, "", true);
    double rate = spec.sample_rate_hz;
    r.field("sample_rate_hz", rate);
    ParamsView pv{est.method(), &spec};
    r.field("params", pv);
  }
  AnyKneeEstimator<double>::State st = est.get_state();
  Reader r(doc, file, "", false);
  std::visit([&](auto& s) { r.field("state", s); }, st);
  std::optional<std::int64_t> origin;
  if (doc.find("time_origin_utime_us")) {
    std::int64_t u = 0;
    r.field("time_origin_utime_us", u);
    origin = u;
  }
  try {
    est.set_state(st);
  } catch (const std::invalid_argument& e) {
    throw InputError(file, doc.line, doc.column, e.what());
  }
  return origin;
}

std::string read_state_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw_io_error("cannot read the state file", path);
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) throw_io_error("error reading the state file", path);
  return text;
}

double state_sample_rate_hz(std::string_view text, const std::string& file) {
  const JValue doc = Parser(text, file).document();
  if (doc.kind != JValue::kObject) throw InputError(file, doc.line, doc.column, "a state file is a JSON object");
  const JValue* j = doc.find("sample_rate_hz");
  if (!j) throw InputError(file, doc.line, doc.column, "the member \"sample_rate_hz\" is missing");
  double d = 0.0;
  const auto r = std::from_chars(j->text.data(), j->text.data() + j->text.size(), d);
  if (j->kind != JValue::kNumber || r.ec != std::errc{} || r.ptr != j->text.data() + j->text.size() ||
      !(d > 0.0 && d <= 1e6)) {
    throw InputError(file, j->line, j->column, "\"sample_rate_hz\": expected a rate in (0, 1e6] Hz");
  }
  return d;
}

std::optional<std::int64_t> load_state(const std::string& path, AnyKneeEstimator<double>& est,
                                       const StateSpec& spec) {
  return state_from_json(read_state_file(path), path, est, spec);
}

}  // namespace gyrogonio::io
