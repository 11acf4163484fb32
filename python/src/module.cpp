// SPDX-License-Identifier: MIT
// gyrogonio._gyrogonio: the Python extension (nanobind). The estimators of the header-only library on
// numpy arrays, with the command line's option names and the command line's rules (the sample rate
// from the median step of the first 256 samples, the options validated by the library), so that
// gyrogonio.estimate() gives the numbers `gyrogonio estimate` prints, bit for bit before printing.
// The Python layer (python/gyrogonio/__init__.py) adds the column mapping, DataFrames and docs.
#include <gyrogonio/methods.hpp>

#include "cli/results.hpp"
#include "cli/six_axis.hpp"
#include "cli/tables.hpp"
#include "io/state_json.hpp"
#include "io/trial.hpp"
#include "sim.hpp"

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/map.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/variant.h>
#include <nanobind/stl/vector.h>

#include <cmath>
#include <cstdint>
#include <exception>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace nb = nanobind;
using namespace gyrogonio;

namespace {

using Value = std::variant<bool, std::int64_t, double, std::string>;
using Options = std::map<std::string, Value>;

/// Everything one estimator is built from: the CLI's MethodOptions in typed form.
struct Config {
  Method method{Method::F};
  KneeParams knee{};
  AccelOnlyParams acc{};
  RobustParams robust{};
  double sample_rate_hz{0.0};  // 0: from the time column
  bool included{false};        // --convention included
  bool thigh_null_given{false}, shank_null_given{false};  // methods A/D: given here, not from a sidecar
  double thigh_null_dps{std::numeric_limits<double>::quiet_NaN()};  // robust: prior null (NaN: none)
  double shank_null_dps{std::numeric_limits<double>::quiet_NaN()};
  cli::SixAxisOptions six{};   // 6-axis trials (estimate() only): hinge axes and inclination constants
  std::string six_given;       // the first 6-axis option given ("" none), refused by KneeEstimator
};

double as_double(const std::string& name, const Value& v) {
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  if (const auto* b = std::get_if<bool>(&v)) return *b ? 1.0 : 0.0;
  throw std::invalid_argument(name + ": expected a number, got '" + std::get<std::string>(v) + "'");
}
int as_int(const std::string& name, const Value& v) {
  const double d = as_double(name, v);
  if (d != std::floor(d) || std::abs(d) > 1e9) throw std::invalid_argument(name + ": expected a whole number");
  return static_cast<int>(d);
}
bool as_bool(const std::string& name, const Value& v) {
  if (const auto* b = std::get_if<bool>(&v)) return *b;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return *i != 0;
  throw std::invalid_argument(name + ": expected True or False");
}
std::string as_string(const std::string& name, const Value& v) {
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  throw std::invalid_argument(name + ": expected a string");
}

using Setter = std::function<void(Config&, const std::string&, const Value&)>;
struct OptionInfo {
  const char* name;
  Setter set;
  const char* help;
};

template <class F>
Setter dbl(F f) {
  return [f](Config& c, const std::string& n, const Value& v) { f(c) = as_double(n, v); };
}
/// A 6-axis option: `as` converts the value into the field `f` gives; the first such option given is
/// remembered (KneeEstimator, which runs planar samples, refuses them by name).
template <class F, class As>
Setter six_axis(F f, As as) {
  return [f, as](Config& c, const std::string& n, const Value& v) {
    f(c.six) = as(n, v);
    if (c.six_given.empty()) c.six_given = n;
  };
}
template <class F>
Setter both(F f) {  // a SegmentParams field set on thigh and shank alike, as the CLI does
  return [f](Config& c, const std::string& n, const Value& v) {
    const double d = as_double(n, v);
    f(c.knee.thigh) = d;
    f(c.knee.shank) = d;
  };
}

/// The options, named as the command line's long options with '_' for '-' (`gyrogonio estimate --help`).
const std::vector<OptionInfo>& option_table() {
  static const std::vector<OptionInfo> t = {
      {"init_window_s", both([](SegmentParams& s) -> double& { return s.init_window_s; }),
       "initial tilt and null averaged over this, eqs. (2)-(3), s"},
      {"check_period_s", both([](SegmentParams& s) -> double& { return s.check_period_s; }),
       "auto-null and auto-reset checked this often, s"},
      {"null_window_s", both([](SegmentParams& s) -> double& { return s.null_window_s; }),
       "stillness window of eq. (6), null average of eq. (7), s"},
      {"still_sigma_deg", both([](SegmentParams& s) -> double& { return s.still_sigma_deg; }),
       "sigma of eq. (6): accelerometer-tilt SD that counts as still, deg"},
      {"reset_window_s", both([](SegmentParams& s) -> double& { return s.reset_window_s; }),
       "averaging window of eqs. (8)-(9), s"},
      {"reset_threshold_deg", both([](SegmentParams& s) -> double& { return s.reset_threshold_deg; }),
       "lambda of eq. (8), deg"},
      {"accel_filter_order",
       [](Config& c, const std::string& n, const Value& v) { c.knee.thigh.accel_filter_order = c.knee.shank.accel_filter_order = as_int(n, v); },
       "Butterworth order of the accelerometer tilt used for resets"},
      {"accel_filter_hz", both([](SegmentParams& s) -> double& { return s.accel_filter_hz; }), "its cut-off, Hz"},
      {"reset_rule",
       [](Config& c, const std::string& n, const Value& v) {
         const std::string s = as_string(n, v);
         if (s != "cumulative" && s != "literal") throw std::invalid_argument("reset_rule '" + s + "': expected cumulative or literal");
         c.knee.thigh.reset_rule = c.knee.shank.reset_rule = s == "literal" ? ResetRule::kLiteral : ResetRule::kCumulative;
       },
       "cumulative, or literal (eq. 9 read literally: unstable)"},
      {"max_gap_s", both([](SegmentParams& s) -> double& { return s.max_gap_s; }), "a time step above this is a gap, s"},
      {"gyro_range_dps", both([](SegmentParams& s) -> double& { return s.gyro_range_dps; }), "gyro full scale, deg/s"},
      {"accel_range_g", both([](SegmentParams& s) -> double& { return s.accel_range_g; }), "accelerometer full scale, g"},
      {"fast_atan2",
       [](Config& c, const std::string& n, const Value& v) { c.knee.thigh.fast_atan2 = c.knee.shank.fast_atan2 = as_bool(n, v); },
       "accelerometer tilt by the polynomial atan2 (|error| <= 3.4e-7 deg)"},
      {"velocity_lowpass_hz", dbl([](Config& c) -> double& { return c.knee.velocity_lowpass_hz; }),
       "2nd-order low-pass on the velocity output; 0 = off (paper: 10), Hz"},
      {"thigh_previous_null_dps",
       [](Config& c, const std::string& n, const Value& v) {
         c.knee.thigh.previous_null_dps = as_double(n, v);
         c.thigh_null_given = true;
       },
       "methods A/D: thigh gyro null from a previous day, deg/s (default 0; evaluate(): the trial's sidecar, else 0)"},
      {"shank_previous_null_dps",
       [](Config& c, const std::string& n, const Value& v) {
         c.knee.shank.previous_null_dps = as_double(n, v);
         c.shank_null_given = true;
       },
       "methods A/D: shank gyro null from a previous day, deg/s (as for the thigh)"},
      {"thigh_null_dps", dbl([](Config& c) -> double& { return c.thigh_null_dps; }),
       "robust: the thigh's prior gyro null, used when the start is not still (docs/robust.md), deg/s"},
      {"shank_null_dps", dbl([](Config& c) -> double& { return c.shank_null_dps; }),
       "robust: the shank's prior gyro null, as for the thigh, deg/s"},
      {"sample_rate_hz", dbl([](Config& c) -> double& { return c.sample_rate_hz; }),
       "nominal rate the windows are sized for; 0 = 1 / median dt of the first 256 samples, Hz"},
      {"accel_cutoff_hz", dbl([](Config& c) -> double& { return c.acc.cutoff_hz; }),
       "method acc: 2nd-order low-pass cut-off, 0 = unfiltered, Hz"},
      {"accel_order", [](Config& c, const std::string& n, const Value& v) { c.acc.order = as_int(n, v); },
       "method acc: Butterworth order"},
      {"convention",
       [](Config& c, const std::string& n, const Value& v) {
         const std::string s = as_string(n, v);
         if (s != "flexion" && s != "included") throw std::invalid_argument("convention '" + s + "': expected flexion or included");
         c.included = s == "included";
       },
       "knee_deg as flexion (0 = straight) or included (180 - flexion, the paper's)"},
      {"robust_init_window_s", dbl([](Config& c) -> double& { return c.robust.init_window_s; }),
       "robust: initial tilt, null and sensor noise measured over this, s"},
      {"robust_tau_motion_s", dbl([](Config& c) -> double& { return c.robust.tau_motion_s; }),
       "robust: inclination-correction time constant while moving, s"},
      {"robust_tau_rest_s", dbl([](Config& c) -> double& { return c.robust.tau_rest_s; }), "robust: correction time constant at rest, s"},
      {"robust_tau_recover_s", dbl([](Config& c) -> double& { return c.robust.tau_recover_s; }),
       "robust: correction time constant after saturation or a gap, s"},
      {"robust_rest_window_s", dbl([](Config& c) -> double& { return c.robust.rest_window_s; }), "robust: rest-detection window, s"},
      {"robust_rest_noise_factor", dbl([](Config& c) -> double& { return c.robust.rest_noise_factor; }),
       "robust: rest if the SDs are below this times the measured noise"},
      {"robust_rest_null_tau_s", dbl([](Config& c) -> double& { return c.robust.rest_null_tau_s; }),
       "robust: at rest the null follows the rest estimate with this, s"},
      {"robust_bias_bound_dps", dbl([](Config& c) -> double& { return c.robust.bias_bound_dps; }),
       "robust: the null stays within this of the last trusted null, deg/s"},
      {"robust_bias_motion_tau_s", dbl([](Config& c) -> double& { return c.robust.bias_motion_tau_s; }),
       "robust: bias tracking during motion, time constant; 0 = off, s"},
      {"robust_no_clip_bridge",
       [](Config& c, const std::string& n, const Value& v) { c.robust.bridge_clipped_gyro = !as_bool(n, v); },
       "robust: do not estimate the rate above the gyro's full scale"},
      {"robust_chain",
       [](Config& c, const std::string& n, const Value& v) {
         const std::string s = as_string(n, v);
         if (s == "none") c.robust.chain = ChainModel::kNone;
         else if (s == "hip") c.robust.chain = ChainModel::kHipFixed;
         else if (s == "ankle") c.robust.chain = ChainModel::kAnkleFixed;
         else throw std::invalid_argument("robust_chain '" + s + "': expected none, hip or ankle");
       },
       "robust: specific-force compensation, none, hip (hip fixed) or ankle (ankle fixed)"},
      {"thigh_length_m", dbl([](Config& c) -> double& { return c.robust.geometry.thigh_length_m; }), "robust: hip to knee, m"},
      {"shank_length_m", dbl([](Config& c) -> double& { return c.robust.geometry.shank_length_m; }), "robust: knee to ankle, m"},
      {"thigh_cluster_m", dbl([](Config& c) -> double& { return c.robust.geometry.thigh_cluster_m; }),
       "robust: knee to thigh cluster, along the thigh, m"},
      {"shank_cluster_m", dbl([](Config& c) -> double& { return c.robust.geometry.shank_cluster_m; }),
       "robust: ankle to shank cluster, along the shank, m"},
      {"thigh_offset_m", dbl([](Config& c) -> double& { return c.robust.geometry.thigh_offset_m; }),
       "robust: thigh cluster off the segment axis, along its y, m"},
      {"shank_offset_m", dbl([](Config& c) -> double& { return c.robust.geometry.shank_offset_m; }),
       "robust: shank cluster off the segment axis, along its y, m"},
      {"robust_align", [](Config& c, const std::string& n, const Value& v) { c.robust.align_at_start = as_bool(n, v); },
       "robust: remove mounting offsets at the end of the initial window (subject in the stated pose)"},
      {"robust_align_knee_deg", dbl([](Config& c) -> double& { return c.robust.align_knee_deg; }),
       "robust: knee flexion of that pose, deg"},
      {"robust_align_shank_tilt_deg", dbl([](Config& c) -> double& { return c.robust.align_shank_tilt_deg; }),
       "robust: shank tilt of that pose, deg"},
      // 6-axis trials (estimate() on data with the six axes per board; docs/six-axis.md)
      {"thigh_hinge_axis",
       six_axis([](cli::SixAxisOptions& o) -> auto& { return o.thigh_hinge_axis; }, as_string),
       "6-axis trials: the knee's hinge axis in the thigh board's axes, \"X,Y,Z\" or 3 numbers (with shank_hinge_axis; "
       "default: identified)"},
      {"shank_hinge_axis",
       six_axis([](cli::SixAxisOptions& o) -> auto& { return o.shank_hinge_axis; }, as_string),
       "6-axis trials: as thigh_hinge_axis, in the shank board's axes"},
      {"hinge_online",
       six_axis([](cli::SixAxisOptions& o) -> auto& { return o.hinge_online; }, as_bool),
       "6-axis trials, method robust: identify the hinge axes online (as the live bridge does)"},
      {"tau_acc_s",
       six_axis([](cli::SixAxisOptions& o) -> auto& { return o.incl.tau_acc_s; }, as_double),
       "6-axis trials: inertial-frame accelerometer low-pass time constant, s"},
      {"bias_motion_tau_s",
       six_axis([](cli::SixAxisOptions& o) -> auto& { return o.incl.bias_motion_tau_s; }, as_double),
       "6-axis trials: gyro bias from the correction in motion; 0 = off, s"},
      {"output_lead_s",
       six_axis([](cli::SixAxisOptions& o) -> auto& { return o.incl.output_lead_s; }, as_double),
       "6-axis trials: carry each segment's inclination this far ahead (the sensor's delay), s"},
      {"align_window_s",
       six_axis([](cli::SixAxisOptions& o) -> auto& { return o.align_window_s; }, as_double),
       "6-axis trials with robust_align: the static pose at the start lasts this long, s"},
  };
  return t;
}

Config make_config(const std::string& method, const Options& options) {
  Config c;
  c.method = parse_method(method);
  for (const auto& [name, value] : options) {
    const OptionInfo* info = nullptr;
    for (const auto& o : option_table()) {
      if (name == o.name) info = &o;
    }
    if (info == nullptr) {
      std::string known;
      for (const auto& o : option_table()) known += (known.empty() ? "" : ", ") + std::string(o.name);
      throw std::invalid_argument("unknown option '" + name + "'; the options are: " + known);
    }
    info->set(c, name, value);
  }
  return c;
}

/// The rate the CLI would use: the option, else 1 / median step of the first 256 samples.
double resolve_rate(const Config& c, const double* t, std::size_t n) {
  if (c.sample_rate_hz < 0.0 || !(c.sample_rate_hz <= 1e6)) {
    throw std::invalid_argument("sample_rate_hz = " + std::to_string(c.sample_rate_hz) + " is out of range: 0 <= sample_rate_hz <= 1e6");
  }
  if (c.sample_rate_hz > 0.0) return c.sample_rate_hz;
  std::vector<double> probe(t, t + std::min<std::size_t>(n, 256));
  const double r = io::median_rate_hz(probe);
  if (!std::isfinite(r)) throw std::invalid_argument("fewer than two samples give no sample rate: give sample_rate_hz");
  return r;
}

AnyKneeEstimator<double> make_estimator(const Config& c, double rate) {
  c.knee.validate(rate);
  if (c.method == Method::Acc) c.acc.validate(rate);
  if (c.method == Method::Robust) c.robust.validate(rate);
  const bool priors = !std::isnan(c.thigh_null_dps) || !std::isnan(c.shank_null_dps);
  if (priors && c.method != Method::Robust) {
    throw std::invalid_argument("thigh_null_dps/shank_null_dps are for method robust (methods A and D: "
                                "thigh_previous_null_dps/shank_previous_null_dps)");
  }
  for (double v : {c.thigh_null_dps, c.shank_null_dps}) {
    if (!std::isnan(v) && !(std::abs(v) <= kMaxPlausibleRateDps)) {
      throw std::invalid_argument("thigh_null_dps/shank_null_dps = " + std::to_string(v) + " is out of range: |value| <= 1e5");
    }
  }
  AnyKneeEstimator<double> e(c.method, c.knee, rate, c.acc, c.robust);
  if (c.method == Method::Robust) {  // as `gyrogonio estimate` sets them
    auto& r = std::get<MethodEstimator<Method::Robust, double>>(e.variant());
    if (!std::isnan(c.thigh_null_dps)) r.thigh().set_null_dps(c.thigh_null_dps);
    if (!std::isnan(c.shank_null_dps)) r.shank().set_null_dps(c.shank_null_dps);
  }
  return e;
}

using Col = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using OutArray = nb::ndarray<nb::numpy, double, nb::ndim<1>>;
using FlagArray = nb::ndarray<nb::numpy, std::uint32_t, nb::ndim<1>>;

template <class T, class A>
A owned(std::vector<T>&& v) {
  auto* p = new std::vector<T>(std::move(v));
  nb::capsule owner(p, [](void* q) noexcept { delete static_cast<std::vector<T>*>(q); });
  return A(p->data(), {p->size()}, owner);
}

constexpr const char* kColumns[] = {"knee_deg",       "knee_vel_dps",   "thigh_tilt_deg", "shank_tilt_deg",
                                    "thigh_rate_dps", "shank_rate_dps", "thigh_null_dps", "shank_null_dps"};

/// Runs `e` over the columns; returns the estimate's columns (and t_s).
nb::dict run(AnyKneeEstimator<double>& e, bool included, const Col& t, const Col& tax, const Col& tay, const Col& tgz,
             const Col& sax, const Col& say, const Col& sgz) {
  const std::size_t n = t.shape(0);
  for (const Col* c : {&tax, &tay, &tgz, &sax, &say, &sgz}) {
    if (c->shape(0) != n) throw std::invalid_argument("every column must be as long as t_s (" + std::to_string(n) + ")");
  }
  std::vector<std::vector<double>> out(8, std::vector<double>(n));
  std::vector<std::uint32_t> flags(n);
  {
    nb::gil_scoped_release release;  // the inputs are read in place; nothing Python is touched
    const double *pt = t.data(), *a = tax.data(), *b = tay.data(), *g = tgz.data();
    const double *d = sax.data(), *f = say.data(), *h = sgz.data();
    for (std::size_t k = 0; k < n; ++k) {
      const KneeOutput<double> o = e.update(pt[k], {a[k], b[k], g[k]}, {d[k], f[k], h[k]});
      out[0][k] = included ? 180.0 - o.knee_deg : o.knee_deg;
      out[1][k] = included ? -o.knee_vel_dps : o.knee_vel_dps;
      out[2][k] = o.thigh.tilt_deg;
      out[3][k] = o.shank.tilt_deg;
      out[4][k] = o.thigh.rate_dps;
      out[5][k] = o.shank.rate_dps;
      out[6][k] = o.thigh.null_dps;
      out[7][k] = o.shank.null_dps;
      flags[k] = o.flags;
    }
  }
  nb::dict r;
  r["t_s"] = owned<double, OutArray>(std::vector<double>(t.data(), t.data() + n));
  for (std::size_t i = 0; i < 8; ++i) r[kColumns[i]] = owned<double, OutArray>(std::move(out[i]));
  r["flags"] = owned<std::uint32_t, FlagArray>(std::move(flags));
  return r;
}

/// A stateful estimator for Python: one sample or whole arrays at a time.
class PyKneeEstimator {
 public:
  PyKneeEstimator(const std::string& method, double sample_rate_hz, const Options& options)
      : cfg_(make_config(method, options)), rate_(sample_rate_hz > 0.0 ? sample_rate_hz : 0.0),
        est_(make_checked(cfg_, sample_rate_hz)) {}

  nb::dict update(double t_s, double tax, double tay, double tgz, double sax, double say, double sgz) {
    const KneeOutput<double> o = est_.update(t_s, {tax, tay, tgz}, {sax, say, sgz});
    nb::dict r;
    r["t_s"] = o.t_s;
    r["knee_deg"] = cfg_.included ? 180.0 - o.knee_deg : o.knee_deg;
    r["knee_vel_dps"] = cfg_.included ? -o.knee_vel_dps : o.knee_vel_dps;
    r["thigh_tilt_deg"] = o.thigh.tilt_deg;
    r["shank_tilt_deg"] = o.shank.tilt_deg;
    r["thigh_rate_dps"] = o.thigh.rate_dps;
    r["shank_rate_dps"] = o.shank.rate_dps;
    r["thigh_null_dps"] = o.thigh.null_dps;
    r["shank_null_dps"] = o.shank.null_dps;
    r["flags"] = o.flags;
    return r;
  }
  nb::dict update_batch(const Col& t, const Col& tax, const Col& tay, const Col& tgz, const Col& sax, const Col& say,
                        const Col& sgz) {
    return run(est_, cfg_.included, t, tax, tay, tgz, sax, say, sgz);
  }
  void reset() { est_.reset(); }
  /// The state as the JSON text of docs/state.md (what `estimate --state-out` writes).
  std::string get_state() const { return io::state_to_json(est_, spec()); }
  /// Continues from a state (JSON text); refused, naming the parameter, when made with others.
  void set_state(const std::string& text) {
    try {
      io::state_from_json(text, "<state>", est_, spec());
    } catch (const io::InputError& e) {
      throw std::invalid_argument(e.what());
    }
  }
  std::string method() const { return std::string(method_name(cfg_.method)); }
  double sample_rate_hz() const { return rate_; }

 private:
  static AnyKneeEstimator<double> make_checked(const Config& c, double rate) {
    if (!c.six_given.empty()) {
      throw std::invalid_argument(c.six_given + " is for 6-axis trials, in estimate(); KneeEstimator runs the planar "
                                  "estimators");
    }
    if (!(rate > 0.0 && rate <= 1e6)) {
      throw std::invalid_argument("sample_rate_hz = " + std::to_string(rate) + " is out of range: 0 < sample_rate_hz <= 1e6");
    }
    return make_estimator(c, rate);
  }
  io::StateSpec spec() const { return {cfg_.method, rate_, cfg_.knee, cfg_.acc, cfg_.robust}; }
  Config cfg_;
  double rate_;
  AnyKneeEstimator<double> est_;
};

/// The CLI's method options from the typed configuration (eval's settings).
cli::MethodOptions method_options(const Config& c) {
  cli::MethodOptions o;
  o.seg = c.knee.thigh;
  o.reset_rule = c.knee.thigh.reset_rule == ResetRule::kLiteral ? "literal" : "cumulative";
  o.velocity_lowpass_hz = c.knee.velocity_lowpass_hz;
  // Methods A/D: an option given here wins over a trial's sidecar, as on the command line.
  o.thigh_previous_null_dps = c.thigh_null_given ? c.knee.thigh.previous_null_dps : std::numeric_limits<double>::quiet_NaN();
  o.shank_previous_null_dps = c.shank_null_given ? c.knee.shank.previous_null_dps : std::numeric_limits<double>::quiet_NaN();
  o.sample_rate_hz = c.sample_rate_hz;
  o.robust = c.robust;
  o.robust_chain = c.robust.chain == ChainModel::kNone ? "none" : c.robust.chain == ChainModel::kAnkleFixed ? "ankle" : "hip";
  o.six = c.six;
  o.accel = c.acc;
  return o;
}

std::vector<double> column(const nb::dict& d, const char* name, bool required, std::size_t n) {
  if (!d.contains(name)) {
    if (required) throw std::invalid_argument(std::string("missing column '") + name + "'");
    return {};
  }
  const Col a = nb::cast<Col>(d[name]);
  if (n != static_cast<std::size_t>(-1) && a.shape(0) != n) {
    throw std::invalid_argument(std::string("column '") + name + "' is not as long as t_s");
  }
  return std::vector<double>(a.data(), a.data() + a.shape(0));
}

/// A trial from Python: a path (read as `gyrogonio eval` reads it) or (name, dict of float64 arrays).
io::Trial make_trial(const nb::handle& item) {
  if (nb::isinstance<nb::str>(item)) {
    // eval's reading with its default options (ranges and gap from the default method parameters)
    return io::load_trial(nb::cast<std::string>(item), cli::InputOptions{}.to_trial_options(true, SegmentParams{}));
  }
  const nb::tuple tup = nb::cast<nb::tuple>(item);
  io::Trial t;
  t.path = nb::cast<std::string>(tup[0]);
  const nb::dict d = nb::cast<nb::dict>(tup[1]);
  t.t_s = column(d, "t_s", true, static_cast<std::size_t>(-1));
  const std::size_t n = t.t_s.size();
  const auto tax = column(d, "thigh_ax_g", true, n), tay = column(d, "thigh_ay_g", true, n),
             tgz = column(d, "thigh_gz_dps", true, n), sax = column(d, "shank_ax_g", true, n),
             say = column(d, "shank_ay_g", true, n), sgz = column(d, "shank_gz_dps", true, n);
  for (std::size_t k = 0; k < n; ++k) {
    t.thigh.push_back({tax[k], tay[k], tgz[k]});
    t.shank.push_back({sax[k], say[k], sgz[k]});
  }
  t.ref_knee_deg = column(d, "ref_knee_deg", true, n);
  t.fes = column(d, "fes", false, n);
  t.true_knee_deg = column(d, "true_knee_deg", false, n);
  t.true_knee_vel_dps = column(d, "true_knee_vel_dps", false, n);
  t.true_thigh_tilt_deg = column(d, "true_thigh_tilt_deg", false, n);
  t.true_shank_tilt_deg = column(d, "true_shank_tilt_deg", false, n);
  return t;
}

/// `gyrogonio estimate` on a 6-axis trial (the columns of a 6-axis CSV as converted by its reader: the planar
/// columns are each board's ax, ay, gz): the CLI's own code (cli::six_axis_estimate_rows), so the numbers are
/// those it prints before printing. Returns the columns, "sample_rate_hz" and "note" (its stderr line).
nb::dict estimate_six_axis(const std::string& method, const Options& options, const nb::dict& d) {
  const Config c = make_config(method, options);
  io::Trial t;
  t.path = "<data>";
  t.t_s = column(d, "t_s", true, static_cast<std::size_t>(-1));
  const std::size_t n = t.t_s.size();
  const char* names[2][6] = {{"thigh_ax_g", "thigh_ay_g", "thigh_az_g", "thigh_gx_dps", "thigh_gy_dps", "thigh_gz_dps"},
                             {"shank_ax_g", "shank_ay_g", "shank_az_g", "shank_gx_dps", "shank_gy_dps", "shank_gz_dps"}};
  for (int b = 0; b < 2; ++b) {
    std::vector<double> v[6];
    for (int k = 0; k < 6; ++k) v[k] = column(d, names[b][k], true, n);
    auto& six = b == 0 ? t.thigh6 : t.shank6;
    auto& flat = b == 0 ? t.thigh : t.shank;
    for (std::size_t i = 0; i < n; ++i) {
      six.push_back({v[0][i], v[1][i], v[2][i], v[3][i], v[4][i], v[5][i]});
      flat.push_back({v[0][i], v[1][i], v[5][i]});
    }
  }
  cli::MethodOptions mo = method_options(c);
  cli::SixAxisEstimate e;
  e.method = c.method;
  e.params = &mo;
  std::string note;
  double rate = 0.0;
  std::vector<KneeOutput<double>> rows;
  {
    nb::gil_scoped_release release;
    rows = cli::six_axis_estimate_rows(t, e, note, &rate);
  }
  std::vector<std::vector<double>> out(8, std::vector<double>(rows.size()));
  std::vector<std::uint32_t> flags(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const KneeOutput<double>& o = rows[k];
    out[0][k] = c.included ? 180.0 - o.knee_deg : o.knee_deg;
    out[1][k] = c.included ? -o.knee_vel_dps : o.knee_vel_dps;
    out[2][k] = o.thigh.tilt_deg;
    out[3][k] = o.shank.tilt_deg;
    out[4][k] = o.thigh.rate_dps;
    out[5][k] = o.shank.rate_dps;
    out[6][k] = o.thigh.null_dps;
    out[7][k] = o.shank.null_dps;
    flags[k] = o.flags;
  }
  nb::dict r;
  std::vector<double> ts(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) ts[k] = rows[k].t_s;
  r["t_s"] = owned<double, OutArray>(std::move(ts));
  for (std::size_t i = 0; i < 8; ++i) r[kColumns[i]] = owned<double, OutArray>(std::move(out[i]));
  r["flags"] = owned<std::uint32_t, FlagArray>(std::move(flags));
  r["sample_rate_hz"] = rate;
  r["note"] = note;
  return r;
}

/// `gyrogonio eval` on the trials: (the JSON of --format json, the text tables).
std::pair<std::string, std::string> evaluate(const nb::list& trials, const std::vector<std::string>& methods,
                                             const std::vector<std::string>& cutoffs, const Options& options,
                                             double alpha, double ref_cutoff_hz, int ref_order,
                                             const std::string& velocity_diff, const std::string& p_adjust) {
  if (!(alpha > 0.0 && alpha < 1.0)) throw std::invalid_argument("alpha = " + std::to_string(alpha) + " must be in (0, 1)");
  const Config c = make_config("F", options);
  std::vector<Method> ms;
  for (const auto& m : methods) ms.push_back(parse_method(m));
  if (ms.empty()) throw std::invalid_argument("methods: no method given");
  std::vector<double> cuts;
  for (const auto& x : cutoffs) {
    double v = 0.0;
    if (x != "none" && x != "0") {
      std::size_t used = 0;
      v = std::stod(x, &used);
      if (used != x.size() || !(v > 0.0) || !std::isfinite(v)) throw std::invalid_argument("cutoffs: '" + x + "' is neither 'none' nor a positive frequency in Hz");
    }
    cuts.push_back(v);
  }
  const cli::MethodOptions params = method_options(c);
  if (velocity_diff != "backward" && velocity_diff != "central") {
    throw std::invalid_argument("velocity_diff '" + velocity_diff + "': expected backward or central");
  }
  const EvalParams s = cli::eval_params(
      std::move(ms), std::move(cuts), params,
      {ref_cutoff_hz, ref_order, velocity_diff == "central" ? VelocityDiff::kCentral : VelocityDiff::kBackward});
  const PAdjust padj = cli::parse_p_adjust(p_adjust);
  std::vector<io::Trial> loaded;
  for (const auto& item : trials) {
    loaded.push_back(make_trial(item));
    cli::prepare_six_axis_trial(loaded.back(), params);  // a 6-axis file: as `gyrogonio eval` reads it
  }
  std::vector<TrialResult> results(loaded.size());
  std::vector<std::exception_ptr> errors(loaded.size());
  {
    nb::gil_scoped_release release;
    cli::evaluate_loaded(loaded, s, params, results, errors);
  }
  for (const auto& e : errors) {  // the first failing trial's
    if (e) std::rethrow_exception(e);
  }
  cli::sort_results(results);
  return {cli::render(results, alpha, cli::Format::kJson, padj), cli::render(results, alpha, cli::Format::kText, padj)};
}

/// cli::Error (the tools' exception) as a ValueError with its message.
template <class F>
auto translate_cli_errors(F&& f) {
  try {
    return f();
  } catch (const cli::Error& e) {
    throw std::invalid_argument(e.message);
  } catch (const io::InputError& e) {
    throw std::invalid_argument(e.what());
  }
}

}  // namespace

NB_MODULE(_gyrogonio, m) {
  m.doc() = "gyrogonio's C++ core (use the gyrogonio package, not this module).";
  m.def(
      "estimate",
      [](const std::string& method, const Options& options, const Col& t, const Col& tax, const Col& tay, const Col& tgz,
         const Col& sax, const Col& say, const Col& sgz) {
        const Config c = make_config(method, options);
        const double rate = resolve_rate(c, t.data(), t.shape(0));
        AnyKneeEstimator<double> e = make_estimator(c, rate);
        nb::dict r = run(e, c.included, t, tax, tay, tgz, sax, say, sgz);
        r["sample_rate_hz"] = rate;
        return r;
      },
      nb::arg("method"), nb::arg("options"), nb::arg("t_s"), nb::arg("thigh_ax_g"), nb::arg("thigh_ay_g"),
      nb::arg("thigh_gz_dps"), nb::arg("shank_ax_g"), nb::arg("shank_ay_g"), nb::arg("shank_gz_dps"));
  m.def(
      "estimate_six_axis",
      [](const std::string& method, const Options& options, const nb::dict& columns) {
        return translate_cli_errors([&] { return estimate_six_axis(method, options, columns); });
      },
      nb::arg("method"), nb::arg("options"), nb::arg("columns"));
  m.def("options", [] {
    std::vector<std::pair<std::string, std::string>> v;
    for (const auto& o : option_table()) v.emplace_back(o.name, o.help);
    return v;
  });
  m.def("methods", [] {
    std::vector<std::vector<std::string>> v;
    for (Method k : kEveryMethod) {
      const MethodInfo& i = method_info(k);
      v.push_back({std::string(i.name), std::string(i.label), std::string(i.summary)});
    }
    return v;
  });
  m.def(
      "simulate_csv",
      [](const std::string& scenario, std::uint64_t seed, const std::map<std::string, std::string>& options) {
        sim::SimConfig c;
        sim::set_param(c, "--scenario", scenario);
        sim::set_param(c, "--seed", std::to_string(seed));
        for (const auto& [k, v] : options) sim::set_param(c, k, v);
        sim::apply_imu_defaults(c, [&](std::string_view flag) { return options.count(std::string(flag)) > 0; });
        std::string csv;
        {
          nb::gil_scoped_release release;
          csv = c.imu == "6axis" ? sim::trial6_csv(sim::simulate6(c)) : sim::trial_csv(sim::simulate(c));
        }
        return csv;
      },
      nb::arg("scenario"), nb::arg("seed"), nb::arg("options"));
  m.def("simulate_params", [] {
    std::vector<std::pair<std::string, std::string>> v;
    for (const auto& p : sim::param_table()) v.emplace_back(std::string(p.flag), std::string(p.help));
    return v;
  });
  m.def(
      "evaluate",
      [](const nb::list& trials, const std::vector<std::string>& methods, const std::vector<std::string>& cutoffs,
         const Options& options, double alpha, double ref_cutoff_hz, int ref_order, const std::string& velocity_diff,
         const std::string& p_adjust) {
        return translate_cli_errors([&] {
          return evaluate(trials, methods, cutoffs, options, alpha, ref_cutoff_hz, ref_order, velocity_diff, p_adjust);
        });
      },
      nb::arg("trials"), nb::arg("methods"), nb::arg("cutoffs"), nb::arg("options"), nb::arg("alpha"),
      nb::arg("ref_cutoff_hz"), nb::arg("ref_order"), nb::arg("velocity_diff"), nb::arg("p_adjust"));
  nb::class_<PyKneeEstimator>(m, "KneeEstimator")
      .def(nb::init<const std::string&, double, const Options&>(), nb::arg("method"), nb::arg("sample_rate_hz"),
           nb::arg("options"))
      .def("update", &PyKneeEstimator::update, nb::arg("t_s"), nb::arg("thigh_ax_g"), nb::arg("thigh_ay_g"),
           nb::arg("thigh_gz_dps"), nb::arg("shank_ax_g"), nb::arg("shank_ay_g"), nb::arg("shank_gz_dps"))
      .def("update_batch", &PyKneeEstimator::update_batch, nb::arg("t_s"), nb::arg("thigh_ax_g"), nb::arg("thigh_ay_g"),
           nb::arg("thigh_gz_dps"), nb::arg("shank_ax_g"), nb::arg("shank_ay_g"), nb::arg("shank_gz_dps"))
      .def("reset", &PyKneeEstimator::reset)
      .def("get_state", &PyKneeEstimator::get_state)
      .def("set_state", &PyKneeEstimator::set_state, nb::arg("state"))
      .def_prop_ro("method", &PyKneeEstimator::method)
      .def_prop_ro("sample_rate_hz", &PyKneeEstimator::sample_rate_hz);
}
