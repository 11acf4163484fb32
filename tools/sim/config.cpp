// SPDX-License-Identifier: MIT
// Parameters: validation, the table shared by the command line and the manifest, scenario sets.
#include "sim.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <system_error>

namespace gyrogonio::sim {

namespace {

void require(bool ok, std::string_view name, double value, std::string_view range) {
  if (!ok) throw std::invalid_argument(fmt::format("{}: {} is out of range, must be {}", name, value, range));
}

bool one_of(const std::string& s, std::initializer_list<std::string_view> v) {
  for (auto x : v)
    if (s == x) return true;
  return false;
}

using D = std::function<double&(SimConfig&)>;
using I = std::function<int&(SimConfig&)>;
using U = std::function<std::uint64_t&(SimConfig&)>;
using S = std::function<std::string&(SimConfig&)>;

}  // namespace

void SimConfig::validate() const {
  bool known = false;
  for (const auto& s : scenarios()) known = known || s.first == scenario;
  if (!known) throw std::invalid_argument(fmt::format("--scenario: unknown '{}'", scenario));
  if (!one_of(profile, {"able", "paraplegic"}))
    throw std::invalid_argument(fmt::format("--profile: '{}' must be able or paraplegic", profile));
  if (!one_of(fes, {"off", "stand", "on"}))
    throw std::invalid_argument(fmt::format("--fes: '{}' must be off, stand or on", fes));
  require(rate_hz >= 10.0 && rate_hz <= 10000.0, "--rate-hz", rate_hz, "in [10, 10000] Hz");
  // A positive duration below 1 s gives no trial (1e-300 s wrote a row of NaN: issue 12, class 2).
  require(duration_s == 0.0 || (duration_s >= 1.0 && duration_s <= 86400.0), "--duration-s", duration_s,
          "0 (the scenario's own) or in [1, 86400] s");
  require(start_s >= 0.0 && start_s <= 86400.0, "--start-s", start_s, "in [0, 86400] s");
  require(reps >= 0 && reps <= 1000, "--reps", reps, "in [0, 1000]");
  require(sweep_deg > 0.0 && sweep_deg <= 170.0, "--sweep-deg", sweep_deg, "in (0, 170] deg");
  require(sweep_s >= 0.2 && sweep_s <= 60.0, "--sweep-s", sweep_s, "in [0.2, 60] s");
  require(still_s >= 0.0 && still_s <= 600.0, "--still-s", still_s, "in [0, 600] s");
  require(rise_s >= 0.5 && rise_s <= 20.0, "--rise-s", rise_s, "in [0.5, 20] s");
  require(rest_s >= 0.5 && rest_s <= 600.0, "--rest-s", rest_s, "in [0.5, 600] s");
  require(swing_deg >= 0.0 && swing_deg <= 45.0, "--swing-deg", swing_deg, "in [0, 45] deg");
  require(swing_hz > 0.0 && swing_hz <= 3.0, "--swing-hz", swing_hz, "in (0, 3] Hz");
  require(stride_hz > 0.0 && stride_hz <= 2.0, "--stride-hz", stride_hz, "in (0, 2] Hz");
  require(sway_deg >= 0.0 && sway_deg <= 5.0, "--sway-deg", sway_deg, "in [0, 5] deg");
  require(variability >= 0.0 && variability <= 0.5, "--variability", variability, "in [0, 0.5]");
  require(body.thigh_length_m > 0.05 && body.thigh_length_m < 2.0, "--thigh-length-m", body.thigh_length_m, "in (0.05, 2) m");
  require(body.shank_length_m > 0.05 && body.shank_length_m < 2.0, "--shank-length-m", body.shank_length_m, "in (0.05, 2) m");
  require(body.thigh_cluster_m >= 0.0 && body.thigh_cluster_m <= body.thigh_length_m, "--thigh-cluster-m",
          body.thigh_cluster_m, "in [0, thigh_length_m]");
  require(body.shank_cluster_m >= 0.0 && body.shank_cluster_m <= body.shank_length_m, "--shank-cluster-m",
          body.shank_cluster_m, "in [0, shank_length_m]");
  require(std::abs(body.thigh_offset_m) <= 0.3, "--thigh-offset-m", body.thigh_offset_m, "in [-0.3, 0.3] m");
  require(std::abs(body.shank_offset_m) <= 0.3, "--shank-offset-m", body.shank_offset_m, "in [-0.3, 0.3] m");
  SimConfig self = *this;  // the table hands out references into a config
  for (const auto& p : param_table()) {
    if (!p.is_error) continue;
    if (const auto* d = std::get_if<D>(&p.ref)) require((*d)(self) >= 0.0, p.flag, (*d)(self), ">= 0");
    if (const auto* i = std::get_if<I>(&p.ref)) require((*i)(self) >= 0, p.flag, (*i)(self), ">= 0");
  }
  require(gyro_thermal_tau_s > 0.0, "--gyro-thermal-tau-s", gyro_thermal_tau_s, "> 0 s");
  require(gyro_adc_bits == 0 || (gyro_adc_bits >= 4 && gyro_adc_bits <= 24), "--gyro-adc-bits", gyro_adc_bits,
          "0 (off) or in [4, 24]");
  require(accel_adc_bits == 0 || (accel_adc_bits >= 4 && accel_adc_bits <= 24), "--accel-adc-bits", accel_adc_bits,
          "0 (off) or in [4, 24]");
  require(accel_misalign_deg <= 20.0, "--accel-misalign-deg", accel_misalign_deg, "<= 20 deg");
  require(fes_hz >= 1.0 && fes_hz <= 0.45 * rate_hz * oversample, "--fes-hz", fes_hz,
          "in [1, 0.45 * rate_hz * oversample] Hz");
  require(fes_pickup_tau_s > 0.0 && fes_pickup_tau_s <= 0.1, "--fes-pickup-tau-s", fes_pickup_tau_s, "in (0, 0.1] s");
  require(fes_shank_factor >= 0.0 && fes_shank_factor <= 10.0, "--fes-shank-factor", fes_shank_factor, "in [0, 10]");
  require(impact_hz >= 1.0 && impact_hz <= 0.45 * rate_hz * oversample, "--impact-hz", impact_hz,
          "in [1, 0.45 * rate_hz * oversample] Hz");
  require(oversample >= 1 && oversample <= 100, "--oversample", oversample, "in [1, 100]");
  require(aa_cutoff_hz == 0.0 || aa_cutoff_hz < 0.5 * rate_hz * oversample, "--aa-cutoff-hz", aa_cutoff_hz,
          "0 (off) or below half the internal rate (rate_hz * oversample / 2); useful below rate_hz / 2");
  require(jitter_s <= 0.2 / rate_hz, "--jitter-s", jitter_s, "<= 0.2 / rate_hz s");
  require(drop_prob <= 0.5, "--drop-prob", drop_prob, "in [0, 0.5]");
  if (!one_of(imu, {"planar", "6axis"}))
    throw std::invalid_argument(fmt::format("--imu: '{}' must be planar or 6axis", imu));
  if (!one_of(mounting, {"aligned", "random"})) parse_mounting_deg(mounting);
  if (!one_of(errors_frame, {"board", "segment"}))
    throw std::invalid_argument(fmt::format("--errors-frame: '{}' must be board or segment", errors_frame));
  require(hip_abduction_deg >= 0.0 && hip_abduction_deg <= 45.0, "--hip-abduction-deg", hip_abduction_deg, "in [0, 45] deg");
  require(hip_rotation_deg >= 0.0 && hip_rotation_deg <= 45.0, "--hip-rotation-deg", hip_rotation_deg, "in [0, 45] deg");
  require(knee_laxity_deg >= 0.0 && knee_laxity_deg <= 20.0, "--knee-laxity-deg", knee_laxity_deg, "in [0, 20] deg");
}

const std::vector<ParamInfo>& param_table() {
  static const std::vector<ParamInfo> t{
      {"--scenario", "Trial", "scenario (see Scenarios below)", false, S{[](SimConfig& c) -> std::string& { return c.scenario; }}},
      {"--seed", "Trial", "random seed of motion and every sensor effect", false, U{[](SimConfig& c) -> std::uint64_t& { return c.seed; }}},
      {"--rate-hz", "Trial", "sample rate, Hz", false, D{[](SimConfig& c) -> double& { return c.rate_hz; }}},
      {"--duration-s", "Trial", "trial length, s (0 = the scenario's own; sit/stand scenarios pad their last rest)", false, D{[](SimConfig& c) -> double& { return c.duration_s; }}},
      {"--start-s", "Trial", "the recording starts this far into the scenario (earlier rows are not written; t_s keeps the scenario's time): e.g. walking or pendulum from mid-stride / mid-swing", false, D{[](SimConfig& c) -> double& { return c.start_s; }}},
      {"--reps", "Trial", "repetitions (0 = scenario default: 2 sit-stand-sit, 1 model-sit-stand)", false, I{[](SimConfig& c) -> int& { return c.reps; }}},
      {"--profile", "Trial", "movement style of sit/stand: able | paraplegic (FES-driven quick knee extension, locked knee)", false, S{[](SimConfig& c) -> std::string& { return c.profile; }}},
      {"--fes", "Trial", "stimulation: off | stand (from 0.5 s before each rise until mid sit-down; whole quiet-standing/walking) | on (whole trial)", false, S{[](SimConfig& c) -> std::string& { return c.fes; }}},

      {"--imu", "Trial", "sensors: planar (2-axis accelerometer + one gyro per cluster, the paper's) | 6axis (3-axis accelerometer + 3-axis gyro per cluster, 3-D motion, any mounting; docs/six-axis.md)", false, S{[](SimConfig& c) -> std::string& { return c.imu; }}},
      {"--mounting", "Trial", "6axis: board orientation on each segment: aligned | random (uniform from the seed, board z on the lateral side) | TX,TY,TZ,SX,SY,SZ (thigh then shank board: rotations about the segment's x, y, z, deg)", false, S{[](SimConfig& c) -> std::string& { return c.mounting; }}},
      {"--errors-frame", "Trial", "6axis: the axes the per-axis sensor errors (null, drift, noise, scale, offset) act on: board (physical) | segment (the same errors at any mounting: for comparing mountings)", false, S{[](SimConfig& c) -> std::string& { return c.errors_frame; }}},
      {"--hip-abduction-deg", "Motion", "6axis: hip ab/adduction amplitude while moving, deg", false, D{[](SimConfig& c) -> double& { return c.hip_abduction_deg; }}},
      {"--hip-rotation-deg", "Motion", "6axis: thigh rotation about its long axis while moving, deg", false, D{[](SimConfig& c) -> double& { return c.hip_rotation_deg; }}},
      {"--knee-laxity-deg", "Motion", "6axis: shank ab/adduction relative to the thigh while moving (0: an exact hinge), deg", false, D{[](SimConfig& c) -> double& { return c.knee_laxity_deg; }}},
      {"--sweep-deg", "Motion", "sweep: range of the single-segment sweep, deg", false, D{[](SimConfig& c) -> double& { return c.sweep_deg; }}},
      {"--sweep-s", "Motion", "sweep: duration of the sweep, s", false, D{[](SimConfig& c) -> double& { return c.sweep_s; }}},
      {"--still-s", "Motion", "sweep/model: still time before, between and after moves, s", false, D{[](SimConfig& c) -> double& { return c.still_s; }}},
      {"--rise-s", "Motion", "sit/stand: duration of a rise (a sit-down takes 1.1x), s", false, D{[](SimConfig& c) -> double& { return c.rise_s; }}},
      {"--rest-s", "Motion", "sit/stand: mean rest sitting and standing, s", false, D{[](SimConfig& c) -> double& { return c.rest_s; }}},
      {"--swing-deg", "Motion", "pendulum: shank swing amplitude, deg", false, D{[](SimConfig& c) -> double& { return c.swing_deg; }}},
      {"--swing-hz", "Motion", "pendulum: swing frequency, Hz", false, D{[](SimConfig& c) -> double& { return c.swing_hz; }}},
      {"--stride-hz", "Motion", "walking: stride frequency, Hz", false, D{[](SimConfig& c) -> double& { return c.stride_hz; }}},
      {"--sway-deg", "Motion", "standing postural sway amplitude, deg", false, D{[](SimConfig& c) -> double& { return c.sway_deg; }}},
      {"--variability", "Motion", "relative random variation of durations and amplitudes between repetitions", false, D{[](SimConfig& c) -> double& { return c.variability; }}},

      {"--thigh-length-m", "Body", "thigh (knee to hip; model: upper segment), m", false, D{[](SimConfig& c) -> double& { return c.body.thigh_length_m; }}},
      {"--shank-length-m", "Body", "shank (ankle to knee; model: lower segment), m", false, D{[](SimConfig& c) -> double& { return c.body.shank_length_m; }}},
      {"--thigh-cluster-m", "Body", "thigh cluster distance from the knee along the thigh, m", false, D{[](SimConfig& c) -> double& { return c.body.thigh_cluster_m; }}},
      {"--thigh-offset-m", "Body", "thigh cluster offset perpendicular to the segment (along cluster y), m", false, D{[](SimConfig& c) -> double& { return c.body.thigh_offset_m; }}},
      {"--shank-cluster-m", "Body", "shank cluster distance from the ankle along the shank, m", false, D{[](SimConfig& c) -> double& { return c.body.shank_cluster_m; }}},
      {"--shank-offset-m", "Body", "shank cluster offset perpendicular to the segment (along cluster y), m", false, D{[](SimConfig& c) -> double& { return c.body.shank_offset_m; }}},

      {"--gyro-null-dps", "Gyroscope (0 switches an effect off)", "today's null (offset), drawn per cluster uniformly in +/-value, deg/s", true, D{[](SimConfig& c) -> double& { return c.gyro_null_dps; }}},
      {"--gyro-between-days-dps", "Gyroscope (0 switches an effect off)", "previous-day null minus today's: random sign, magnitude value x U[0.75,1.25], deg/s (written to <stem>.nulls.csv)", true, D{[](SimConfig& c) -> double& { return c.gyro_between_days_dps; }}},
      {"--gyro-rw-dps-per-sqrt-s", "Gyroscope (0 switches an effect off)", "random walk of the null, deg/s/sqrt(s)", true, D{[](SimConfig& c) -> double& { return c.gyro_rw_dps_per_sqrt_s; }}},
      {"--gyro-thermal-dps", "Gyroscope (0 switches an effect off)", "thermal warm-up ramp of the null: final change, random sign, x U[0.5,1], deg/s", true, D{[](SimConfig& c) -> double& { return c.gyro_thermal_dps; }}},
      {"--gyro-thermal-tau-s", "Gyroscope (0 switches an effect off)", "time constant of the thermal ramp, s", false, D{[](SimConfig& c) -> double& { return c.gyro_thermal_tau_s; }}},
      {"--gyro-noise-dps", "Gyroscope (0 switches an effect off)", "white noise, RMS per sample, deg/s", true, D{[](SimConfig& c) -> double& { return c.gyro_noise_dps; }}},
      {"--gyro-scale-error", "Gyroscope (0 switches an effect off)", "scale factor error, uniform in +/-value (fraction; the paper's gyro was not calibrated)", true, D{[](SimConfig& c) -> double& { return c.gyro_scale_error; }}},
      {"--gyro-range-dps", "Gyroscope (0 switches an effect off)", "full scale: readings clip at +/-value, deg/s (paper: 100)", true, D{[](SimConfig& c) -> double& { return c.gyro_range_dps; }}},
      {"--gyro-adc-bits", "Gyroscope (0 switches an effect off)", "ADC quantisation over the full scale, bits", true, I{[](SimConfig& c) -> int& { return c.gyro_adc_bits; }}},

      {"--accel-noise-g", "Accelerometer (0 switches an effect off)", "white noise per axis, RMS per sample, g", true, D{[](SimConfig& c) -> double& { return c.accel_noise_g; }}},
      {"--accel-offset-g", "Accelerometer (0 switches an effect off)", "residual offset per axis after the +/-1 g calibration, uniform in +/-value, g", true, D{[](SimConfig& c) -> double& { return c.accel_offset_g; }}},
      {"--accel-scale-error", "Accelerometer (0 switches an effect off)", "residual scale error per axis, uniform in +/-value (fraction)", true, D{[](SimConfig& c) -> double& { return c.accel_scale_error; }}},
      {"--accel-misalign-deg", "Accelerometer (0 switches an effect off)", "in-plane misalignment of the cluster on the segment, uniform in +/-value, deg", true, D{[](SimConfig& c) -> double& { return c.accel_misalign_deg; }}},
      {"--accel-range-g", "Accelerometer (0 switches an effect off)", "full scale: readings clip at +/-value, g", true, D{[](SimConfig& c) -> double& { return c.accel_range_g; }}},
      {"--accel-adc-bits", "Accelerometer (0 switches an effect off)", "ADC quantisation over the full scale, bits", true, I{[](SimConfig& c) -> int& { return c.accel_adc_bits; }}},

      {"--fes-hz", "FES artefacts while stimulated (0 switches an effect off)", "stimulation pulse rate (vibration fundamental), Hz", false, D{[](SimConfig& c) -> double& { return c.fes_hz; }}},
      {"--fes-vib-accel-g", "FES artefacts while stimulated (0 switches an effect off)", "muscle vibration on the thigh accelerometer, amplitude per axis x U[0.5,1], g", true, D{[](SimConfig& c) -> double& { return c.fes_vib_accel_g; }}},
      {"--fes-vib-gyro-dps", "FES artefacts while stimulated (0 switches an effect off)", "muscle vibration on the thigh gyro, amplitude x U[0.5,1], deg/s", true, D{[](SimConfig& c) -> double& { return c.fes_vib_gyro_dps; }}},
      {"--fes-pickup-accel-g", "FES artefacts while stimulated (0 switches an effect off)", "electrical pick-up spike per pulse on the thigh accelerometer (before the anti-alias filter), g", true, D{[](SimConfig& c) -> double& { return c.fes_pickup_accel_g; }}},
      {"--fes-pickup-gyro-dps", "FES artefacts while stimulated (0 switches an effect off)", "electrical pick-up spike per pulse on the thigh gyro (before the anti-alias filter), deg/s", true, D{[](SimConfig& c) -> double& { return c.fes_pickup_gyro_dps; }}},
      {"--fes-pickup-tau-s", "FES artefacts while stimulated (0 switches an effect off)", "decay time of a pick-up spike, s", false, D{[](SimConfig& c) -> double& { return c.fes_pickup_tau_s; }}},
      {"--fes-shank-factor", "FES artefacts while stimulated (0 switches an effect off)", "shank artefacts relative to the thigh's (the shank cluster is away from the electrodes)", false, D{[](SimConfig& c) -> double& { return c.fes_shank_factor; }}},

      {"--impact-g", "Soft tissue (0 switches an effect off)", "peak wobble of a cluster on the soft tissue after a seat contact (thigh; seat-off 0.3x, shank 0.3x, paraplegic 1.5x) or heel strike (shank 2x, thigh 1x), g", true, D{[](SimConfig& c) -> double& { return c.impact_g; }}},
      {"--impact-hz", "Soft tissue (0 switches an effect off)", "wobble frequency (damping ratio 0.3), Hz", false, D{[](SimConfig& c) -> double& { return c.impact_hz; }}},
      {"--oversample", "Acquisition (0 switches an effect off)", "internal rate of the artefact path = rate_hz x oversample", false, I{[](SimConfig& c) -> int& { return c.oversample; }}},
      {"--aa-cutoff-hz", "Acquisition (0 switches an effect off)", "4th-order Butterworth anti-alias filter on the artefact path before sampling, Hz", true, D{[](SimConfig& c) -> double& { return c.aa_cutoff_hz; }}},
      {"--jitter-s", "Acquisition (0 switches an effect off)", "timestamp jitter, RMS, s (t_s records the actual instants)", true, D{[](SimConfig& c) -> double& { return c.jitter_s; }}},
      {"--drop-prob", "Acquisition (0 switches an effect off)", "probability that a sample is dropped", true, D{[](SimConfig& c) -> double& { return c.drop_prob; }}},

      {"--gonio-noise-deg", "Electrogoniometer ref_knee_deg (0 switches an effect off)", "white noise, RMS, deg", true, D{[](SimConfig& c) -> double& { return c.gonio_noise_deg; }}},
      {"--gonio-nonlinearity-deg", "Electrogoniometer ref_knee_deg (0 switches an effect off)", "non-linearity, peak, zero at the 0 and 90 deg calibration postures, deg", true, D{[](SimConfig& c) -> double& { return c.gonio_nonlinearity_deg; }}},
      {"--gonio-crosstalk-deg", "Electrogoniometer ref_knee_deg (0 switches an effect off)", "cross-talk from out-of-plane motion, peak at 90 deg flexion, deg", true, D{[](SimConfig& c) -> double& { return c.gonio_crosstalk_deg; }}},
      {"--gonio-slip-deg", "Electrogoniometer ref_knee_deg (0 switches an effect off)", "slip on the skin during one movement: offset step, random sign, deg", true, D{[](SimConfig& c) -> double& { return c.gonio_slip_deg; }}},
  };
  return t;
}

SimConfig ideal(SimConfig c) {
  for (const auto& p : param_table()) {
    if (!p.is_error) continue;
    if (const auto* d = std::get_if<D>(&p.ref)) (*d)(c) = 0.0;
    if (const auto* i = std::get_if<I>(&p.ref)) (*i)(c) = 0;
  }
  return c;
}

const std::vector<std::pair<std::string, std::string>>& sensor_models() {
  static const std::vector<std::pair<std::string, std::string>> v{
      {"paper", "the defaults, hand-set for a 2001 cluster"},
      {"broad", "measured on the ten BROAD 6-axis recordings, docs/sensor-models.md"}};
  return v;
}

SimConfig with_sensor_model(SimConfig c, std::string_view name) {
  if (name == "paper") {
    // The hand-set defaults, written back over whatever model c carried (a set's measured sensors).
    const SimConfig d;
    c.accel_noise_g = d.accel_noise_g;
    c.gyro_noise_dps = d.gyro_noise_dps;
    c.gyro_null_dps = d.gyro_null_dps;
    c.gyro_between_days_dps = d.gyro_between_days_dps;
    c.gyro_rw_dps_per_sqrt_s = d.gyro_rw_dps_per_sqrt_s;
    c.gyro_thermal_dps = d.gyro_thermal_dps;
    c.accel_offset_g = d.accel_offset_g;
    c.gyro_scale_error = d.gyro_scale_error;
    return c;
  }
  if (name != "broad") throw std::invalid_argument(fmt::format("--sensor-model: unknown '{}' (paper | broad)", name));
  // `scripts/measure-sensor-model --table preset ../shared/real-data/broad-6axis`, three significant
  // digits; the test sensor_model_preset fails when the measurement and these values part.
  c.accel_noise_g = 0.00338;           // white, per axis, at 100 Hz (flat density from 285.7 Hz)
  c.gyro_noise_dps = 0.0630;           // white, at 100 Hz
  c.gyro_null_dps = 0.444;             // turn-on bias: RMS 0.256 deg/s over 30 axis-trials, as a half-width
  c.gyro_between_days_dps = 0.444;     // the bias spread between sessions is the same spread
  c.gyro_rw_dps_per_sqrt_s = 0.000547; // bound from the start-to-end rest drift (holds any thermal drift)
  c.gyro_thermal_dps = 0.0;            // no warm-up seen: the drift bound above already holds it
  c.accel_offset_g = 0.00724;          // per axis at rest (with the residual optical alignment), half-width
  c.gyro_scale_error = 0.00639;        // median over trials per axis, RMS over axes, as a half-width
  return c;
}

void set_param(SimConfig& c, std::string_view flag, std::string_view value) {
  for (const auto& p : param_table()) {
    if (p.flag != flag) continue;
    const char* b = value.data();
    const char* e = value.data() + value.size();
    std::errc ec{};
    const char* end = e;
    if (const auto* d = std::get_if<D>(&p.ref)) {
      auto r = std::from_chars(b, e, (*d)(c));
      ec = r.ec;
      end = r.ptr;
    } else if (const auto* i = std::get_if<I>(&p.ref)) {
      auto r = std::from_chars(b, e, (*i)(c));
      ec = r.ec;
      end = r.ptr;
    } else if (const auto* u = std::get_if<U>(&p.ref)) {
      auto r = std::from_chars(b, e, (*u)(c));
      ec = r.ec;
      end = r.ptr;
    } else {
      std::get<S>(p.ref)(c) = std::string(value);
    }
    if (ec != std::errc{} || end != e)
      throw std::invalid_argument(fmt::format("{}: cannot read '{}' as a number", flag, value));
    return;
  }
  throw std::invalid_argument(fmt::format("unknown parameter {}", flag));
}

std::string command_line(const SimConfig& c0, std::string_view output) {
  SimConfig c = c0;
  std::string s = "gyrogonio simulate";
  for (const auto& p : param_table()) {
    if (p.flag == "--start-s" && c.start_s == 0.0) continue;  // the default: older command lines stay as they were
    const bool six = p.flag == "--imu" || p.flag == "--mounting" || p.flag == "--errors-frame" || p.flag == "--hip-abduction-deg" ||
                     p.flag == "--hip-rotation-deg" || p.flag == "--knee-laxity-deg";
    if (six && c.imu == "planar") continue;  // likewise: planar command lines do not name the 6-axis options
    s += ' ';
    s += p.flag;
    s += ' ';
    std::visit([&](const auto& f) { s += fmt::format("{}", f(c)); }, p.ref);
  }
  s += fmt::format(" -o {}", output);
  return s;
}

namespace {

/// An adult leg drawn from published anthropometry (Winter, Biomechanics and Motor Control of Human
/// Movement, 4th ed. 2009, Table 4.1: thigh 0.245 H, leg 0.246 H) for a stature H uniform in
/// [1.50, 1.95] m (about the 5th percentile of women to the 99th of men), each segment's proportion
/// ±5 % (individual variation), the clusters where a strap sits (thigh 30–60 % of its length above
/// the knee, shank 40–75 % above the ankle) and 2–7 cm off the bone (soft tissue and the board).
Body anthropometric_leg(std::uint64_t seed) {
  Rng r(seed, 0xB0D1u);
  const double h = r.uniform(1.50, 1.95);
  Body b;
  b.thigh_length_m = 0.245 * h * (1.0 + r.symmetric(0.05));
  b.shank_length_m = 0.246 * h * (1.0 + r.symmetric(0.05));
  b.thigh_cluster_m = b.thigh_length_m * r.uniform(0.30, 0.60);
  b.shank_cluster_m = b.shank_length_m * r.uniform(0.40, 0.75);
  b.thigh_offset_m = r.uniform(0.02, 0.07);
  b.shank_offset_m = r.uniform(0.02, 0.07);
  return b;
}

/// A pin-jointed rig other than the tuning set's: segments 35–45 cm, clusters 20–30 cm from each
/// pin, 1–3 cm off axis.
Body model_rig(std::uint64_t seed) {
  Rng r(seed, 0xB0D2u);
  Body b;
  b.thigh_length_m = r.uniform(0.35, 0.45);
  b.shank_length_m = r.uniform(0.35, 0.45);
  b.thigh_cluster_m = r.uniform(0.20, 0.30);
  b.shank_cluster_m = r.uniform(0.20, 0.30);
  b.thigh_offset_m = r.uniform(0.01, 0.03);
  b.shank_offset_m = r.uniform(0.01, 0.03);
  return b;
}

}  // namespace

const std::vector<std::pair<std::string, std::string>>& set_names() {
  static const std::vector<std::pair<std::string, std::string>> v{
      {"paper", "the paper's protocol plus the harder scenarios (the tuning set under its first name)"},
      {"tuning", "the same trials as 'paper': every default of robust was chosen on these"},
      {"evaluation", "the same scenarios, other seeds, every leg drawn from adult anthropometry: report on these"},
      {"shipped", "the data/ subset of 'evaluation': measured sensors, held-out seeds and legs"}};
  return v;
}

std::vector<SetEntry> scenario_set(std::string_view name) {
  // "shipped" (data/) is the evaluation set less three able-bodied and three FES trials and the
  // 600 s trial: nothing shipped was tuned on, and its sensors are the measured ones (issue 15).
  const bool shipped = name == "shipped";
  const bool evaluation = name == "evaluation" || shipped;
  const bool paper = name == "paper" || name == "tuning" || name == "evaluation";
  if (!paper && !shipped)
    throw std::invalid_argument(fmt::format("set: unknown '{}' (paper | tuning | evaluation | shipped)", name));
  // The evaluation set shares no seed with the tuning set (whose seeds are below 1000).
  const std::uint64_t base = evaluation ? 10000 : 0;
  std::vector<SetEntry> v;
  const auto add = [&](std::string file, SimConfig c) {
    c.seed += base;
    // ... and its sensors are the errors measured on real recordings (ranges and ADC stay the protocol's).
    if (evaluation) c = with_sensor_model(std::move(c), "broad");
    const bool rig = c.scenario == "sweep" || c.scenario.rfind("model", 0) == 0;
    if (evaluation) c.body = rig ? model_rig(c.seed) : anthropometric_leg(c.seed);
    v.push_back({std::move(file), std::move(c)});
  };
  // The pin-jointed 2-D model: 40 cm segments, clusters 25 cm from each pin, 2 cm off axis.
  SimConfig model;
  model.body = {0.40, 0.40, 0.25, 0.02, 0.25, 0.02};
  model.sway_deg = 0.0;
  model.gonio_crosstalk_deg = 0.5;  // a rigid model: little out-of-plane motion at the joint
  for (int i = 1; i <= 8; ++i) {
    SimConfig c = model;
    c.scenario = "sweep";
    c.seed = 100 + static_cast<std::uint64_t>(i);
    add(fmt::format("model_sweep_{:02d}.csv", i), c);
  }
  for (int i = 1; i <= 6; ++i) {
    SimConfig c = model;
    c.scenario = "model-sit-stand";
    c.seed = 200 + static_cast<std::uint64_t>(i);
    add(fmt::format("model_sit_stand_{:02d}.csv", i), c);
  }
  for (int i = 1; i <= (paper ? 6 : 3); ++i) {
    SimConfig c;
    c.scenario = "sit-stand-sit";
    c.seed = 300 + static_cast<std::uint64_t>(i);
    c.reps = 2;
    add(fmt::format("able_sit_stand_sit_{:02d}.csv", i), c);
  }
  for (int i = 1; i <= (paper ? 6 : 3); ++i) {
    SimConfig c;
    c.scenario = "sit-stand-sit";
    c.profile = "paraplegic";
    c.fes = "stand";
    c.rise_s = 2.8;  // arm-assisted, slower overall; the knee extension itself is quick
    c.seed = 400 + static_cast<std::uint64_t>(i);
    c.reps = 1;
    add(fmt::format("fes_sit_stand_sit_{:02d}.csv", i), c);
  }
  for (const bool fes : {false, true}) {
    SimConfig c;
    c.scenario = "quiet-standing";
    c.profile = "paraplegic";
    c.fes = fes ? "on" : "off";
    c.seed = fes ? 502 : 501;
    c.duration_s = 15.0;
    add(fes ? "quiet_standing_fes.csv" : "quiet_standing.csv", c);
  }
  {
    SimConfig c;
    c.scenario = "stand-to-sit";
    c.seed = 601;
    add("stand_to_sit.csv", c);
  }
  {
    SimConfig c;
    c.scenario = "pendulum";
    c.seed = 701;
    add("pendulum.csv", c);
  }
  {
    SimConfig c;
    c.scenario = "walking";
    c.seed = 801;
    c.gyro_range_dps = 400.0;  // a gait study needs a wider-range gyro than the paper's
    add("walking.csv", c);
  }
  if (paper) {
    SimConfig c;
    c.scenario = "long";
    c.seed = 901;
    c.duration_s = 600.0;
    add("long_600s.csv", c);
  }
  return v;
}

}  // namespace gyrogonio::sim
