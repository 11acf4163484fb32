// SPDX-License-Identifier: MIT
#pragma once
// gyrogonio_sim: planar leg-chain and 2-D model simulator with ground truth.
//
// The motion is a sum of smooth analytic components (minimum-jerk steps, enveloped sines), so
// every tilt, angular velocity and angular acceleration is exact at any instant and the
// accelerometer's specific force follows analytically from the chain kinematics (tangential and
// centripetal terms of every segment above the anchored point). Sensor errors are layered on top,
// each drawn from its own random stream so that switching one effect off leaves every other
// number unchanged. Conventions: docs/conventions.md (cluster x proximal along the
// segment, z = x × y, tilt from vertical about z, knee flexion = shank tilt − thigh tilt).
//
// Williamson & Andrews, Med. Biol. Eng. Comput. 2001, 39, 1–9, §3 gives the protocol mirrored by
// the scenario sets (single-segment sweep, multi-segment model, sit–stand–sit, FES standing).
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace gyrogonio::sim {

/// Standard gravity; accelerations are in g. Its own constant: the simulator shares no code with the
/// library it is the independent truth for (not even this one).
inline constexpr double kGravity_mps2 = 9.80665;

// --- random numbers ------------------------------------------------------------------------

/// xoshiro256** seeded through splitmix64, with its own normal generator (Marsaglia polar),
/// so a seed gives the same numbers with every compiler and standard library.
class Rng {
 public:
  /// A stream identified by (seed, effect, segment): distinct effects never share numbers.
  Rng(std::uint64_t seed, std::uint32_t effect, std::uint32_t segment = 0) noexcept;
  std::uint64_t next_u64() noexcept;
  double uniform() noexcept;                    ///< [0, 1), 53 bits
  double uniform(double lo, double hi) noexcept;
  double symmetric(double half_width) noexcept;  ///< uniform in [−h, h)
  double normal() noexcept;                      ///< standard normal
  double sign() noexcept;                        ///< −1 or +1

 private:
  std::array<std::uint64_t, 4> s_{};
  double spare_{0};
  bool has_spare_{false};
};

// --- smooth analytic motion ------------------------------------------------------------------

/// Value and its first two time derivatives.
struct Pva {
  double p{0}, v{0}, a{0};
};

/// A scalar trajectory: sum of smooth components, each C2 in time, evaluated exactly.
class Profile {
 public:
  void add_const(double c);
  /// Minimum-jerk (quintic) step of `delta` starting at t0 and lasting dur_s.
  void add_step(double t0_s, double dur_s, double delta);
  /// amp·sin(2π·hz·t + phase) under a window that rises over ramp_s from t_on and falls to zero at t_off.
  void add_sine(double amp, double hz, double phase_rad, double t_on_s, double t_off_s, double ramp_s);
  Pva eval(double t_s) const noexcept;

 private:
  struct Step { double t0, dur, delta; };
  struct Sine { double amp, w, phase, t_on, t_off, ramp; };
  double constant_{0};
  std::vector<Step> steps_;
  std::vector<Sine> sines_;
};

/// Which point of the chain is driven (fixed or moved along a prescribed path).
enum class Anchor { kAnkle, kHip };

struct Interval {
  double t0_s, t1_s;
};

/// Angles in radians inside the motion; conversion to degrees happens at the output.
struct Motion {
  Profile thigh_tilt, shank_tilt;  ///< rad
  Profile anchor_x, anchor_y;      ///< m, world frame: y up, x in-plane with z = x × y out of plane
  Anchor anchor{Anchor::kAnkle};
  double duration_s{0};
  std::vector<Interval> fes_on;  ///< stimulated periods
  std::vector<Interval> moving;  ///< periods of deliberate movement (goniometer slip happens in one)
  /// Seat contacts, seat-offs and heel strikes: they set the soft tissue under a cluster ringing.
  struct Impact {
    double t_s;
    int segment;   ///< 0 thigh, 1 shank
    double scale;  ///< relative to SimConfig::impact_g
  };
  std::vector<Impact> impacts;
};

/// Segment lengths and cluster mounting (distance along the segment from its distal joint and
/// perpendicular offset along the cluster y axis, positive anterior at zero tilt).
struct Body {
  double thigh_length_m{0.45}, shank_length_m{0.43};
  double thigh_cluster_m{0.20}, thigh_offset_m{0.04};
  double shank_cluster_m{0.20}, shank_offset_m{0.03};
};

struct Vec2 {
  double x{0}, y{0};
};

struct SegmentKinematics {
  double tilt_rad{0}, rate_rps{0}, acc_rps2{0};
  double fx_g{0}, fy_g{0};  ///< specific force at the cluster, in ideal (aligned) cluster axes
  Vec2 cluster_pos_m;       ///< cluster position, world frame
};

struct ChainKinematics {
  SegmentKinematics thigh, shank;
  Vec2 ankle_m, knee_m, hip_m;
};

/// Exact kinematics and specific forces of the chain at time t.
ChainKinematics evaluate(const Motion& m, const Body& b, double t_s);

/// Specific force (in g, cluster axes) of a cluster at distance d along a segment with tilt
/// (θ, θ', θ'') from a joint whose acceleration is `joint_acc_mps2`, offset e along cluster y.
std::pair<double, double> specific_force_g(const Pva& tilt_rad, Vec2 joint_acc_mps2, double d_m, double e_m) noexcept;

// --- configuration ---------------------------------------------------------------------------

/// Every parameter of one simulated trial. Each sensor error has "0 = off" semantics.
struct SimConfig {
  // trial
  std::string scenario{"sit-stand-sit"};
  std::uint64_t seed{1};
  double rate_hz{100.0};
  double duration_s{0.0};  ///< 0 = the scenario's own length
  /// The recording starts this far into the scenario: earlier rows are simulated (every random
  /// stream advances alike) but not written, so a start in motion is the same recording cut. t_s keeps
  /// the scenario's time. 0 = from the start.
  double start_s{0.0};
  int reps{0};             ///< 0 = the scenario's default number of repetitions
  std::string profile{"able"};  ///< able | paraplegic (sit–stand style)
  std::string fes{"off"};       ///< off | stand (during rising and standing) | on (whole trial)

  // motion
  double sweep_deg{95.0}, sweep_s{2.0}, still_s{2.0};
  double rise_s{2.2}, rest_s{4.0};
  double swing_deg{15.0}, swing_hz{0.75};
  double stride_hz{0.9};
  double sway_deg{0.4};
  double variability{0.15};

  Body body;

  // gyroscope
  double gyro_null_dps{2.0};
  double gyro_between_days_dps{3.0};
  double gyro_rw_dps_per_sqrt_s{0.01};
  double gyro_thermal_dps{0.5};
  double gyro_thermal_tau_s{120.0};
  double gyro_noise_dps{0.5};
  double gyro_scale_error{0.03};
  double gyro_range_dps{100.0};
  int gyro_adc_bits{12};

  // accelerometer
  double accel_noise_g{0.001};
  double accel_offset_g{0.005};
  double accel_scale_error{0.005};
  double accel_misalign_deg{1.0};
  double accel_range_g{2.0};
  int accel_adc_bits{12};

  // FES artefacts (only while stimulated)
  double fes_hz{25.0};
  double fes_vib_accel_g{0.05};
  double fes_vib_gyro_dps{15.0};
  double fes_pickup_accel_g{0.3};
  double fes_pickup_gyro_dps{30.0};
  double fes_pickup_tau_s{0.002};
  double fes_shank_factor{0.3};

  // soft tissue under the clusters
  double impact_g{0.3};   ///< peak wobble acceleration after a seat contact or heel strike (×scale)
  double impact_hz{12.0};  ///< wobble frequency; damping ratio 0.3

  // acquisition
  int oversample{10};
  double aa_cutoff_hz{40.0};
  double jitter_s{0.0};
  double drop_prob{0.0};

  // 6-axis IMUs (`--imu 6axis`, sim6.cpp; ignored by the planar default)
  std::string imu{"planar"};        ///< planar | 6axis
  std::string mounting{"aligned"};  ///< aligned | random (from the seed) | TX,TY,TZ,SX,SY,SZ (degrees)
  double hip_abduction_deg{6.0};    ///< hip ab/adduction amplitude while moving
  double hip_rotation_deg{8.0};     ///< thigh rotation about its long axis while moving
  double knee_laxity_deg{0.0};      ///< shank ab/adduction relative to the thigh (0: an exact hinge)
  std::string errors_frame{"board"};  ///< board | segment: the axes the per-axis sensor errors act on

  // electrogoniometer
  double gonio_noise_deg{0.3};
  double gonio_nonlinearity_deg{2.0};
  double gonio_crosstalk_deg{3.0};
  double gonio_slip_deg{0.0};

  void validate() const;  ///< throws std::invalid_argument naming the parameter and its range
};

/// One parameter of SimConfig as the command line and the manifest see it.
struct ParamInfo {
  std::string flag;   ///< e.g. "--gyro-noise-dps"
  std::string group;  ///< help section
  std::string help;   ///< meaning and unit
  bool is_error;      ///< a sensor/acquisition error that --ideal turns off (set to 0)
  std::variant<std::function<double&(SimConfig&)>, std::function<int&(SimConfig&)>,
               std::function<std::uint64_t&(SimConfig&)>, std::function<std::string&(SimConfig&)>>
      ref;
};
const std::vector<ParamInfo>& param_table();

/// Names and one-line descriptions of the scenarios.
const std::vector<std::pair<std::string, std::string>>& scenarios();

/// The same config with every sensor/acquisition error off (motion and seed unchanged).
SimConfig ideal(SimConfig c);

/// Sensor error models by name, each with a line for --help: "paper" (the hand-set defaults) and
/// "broad" (measured from real recordings, docs/sensor-models.md).
const std::vector<std::pair<std::string, std::string>>& sensor_models();
/// The same config with the named model's sensor errors; ranges, ADC and the rest unchanged.
/// Throws std::invalid_argument for an unknown name.
SimConfig with_sensor_model(SimConfig c, std::string_view name);

/// Set a parameter by its flag ("--gyro-noise-dps") from text; throws std::invalid_argument.
void set_param(SimConfig& c, std::string_view flag, std::string_view value);

/// A complete `gyrogonio simulate` command line that regenerates this trial into `output`.
std::string command_line(const SimConfig& c, std::string_view output);

// --- simulation ------------------------------------------------------------------------------

Motion make_motion(const SimConfig& c);

struct Row {
  double t_s;
  double thigh_ax_g, thigh_ay_g, thigh_gz_dps;
  double shank_ax_g, shank_ay_g, shank_gz_dps;
  double ref_knee_deg;
  int fes;
  double true_knee_deg, true_knee_vel_dps, true_thigh_tilt_deg, true_shank_tilt_deg;
};

struct Trial {
  std::vector<Row> rows;
  double thigh_previous_day_null_dps{0}, shank_previous_day_null_dps{0};
  double thigh_null_at_start_dps{0}, shank_null_at_start_dps{0};  ///< today's null at t = 0
};

Trial simulate(const SimConfig& c);

std::string trial_csv(const Trial& t);  ///< canonical trial CSV with fes and truth columns
std::string nulls_csv(const Trial& t);  ///< the `<stem>.nulls.csv` sidecar

/// One trial of a scenario set: file name (without directory) and its configuration.
struct SetEntry {
  std::string file;
  SimConfig config;
};
/// "paper" (= "tuning"): the paper's protocol plus the harder scenarios, the set every default was
/// chosen on; "evaluation": the same scenarios with other seeds and anthropometric bodies, the set
/// the documented figures come from; "shipped": the data/ subset of "evaluation".
std::vector<SetEntry> scenario_set(std::string_view name);
/// The names scenario_set accepts, each with a line for --help.
const std::vector<std::pair<std::string, std::string>>& set_names();

// --- 6-axis IMUs (sim6.cpp) ------------------------------------------------------------------

struct Row6 {
  double t_s;
  std::array<std::array<double, 6>, 2> imu;  ///< thigh, shank: ax ay az (g), gx gy gz (deg/s), board axes
  double ref_knee_deg, true_knee_deg, true_knee_vel_dps, true_thigh_tilt_deg, true_shank_tilt_deg;
  std::array<std::array<double, 4>, 2> quat;   ///< board → world (x up, y forward, z lateral), w x y z
  std::array<std::array<double, 3>, 2> up;     ///< world up in board axes
  std::array<std::array<double, 3>, 2> hinge;  ///< the knee's hinge axis in board axes
};

struct Trial6 {
  std::vector<Row6> rows;
  double thigh_previous_day_null_dps{0}, shank_previous_day_null_dps{0};  ///< along the true hinge axis
};

/// The scenario's motion in 3-D read by two 6-axis boards at `--mounting`.
Trial6 simulate6(const SimConfig& c);
std::string trial6_csv(const Trial6& t);
std::string nulls6_csv(const Trial6& t);
/// `--mounting TX,TY,TZ,SX,SY,SZ`: per board, rotations about the segment's x, y, z (degrees,
/// applied z first: M = Rx·Ry·Rz, board → segment). std::invalid_argument when malformed.
std::array<std::array<double, 3>, 2> parse_mounting_deg(std::string_view text);
/// `--imu 6axis`: the full scales and converters of a modern MEMS IMU (±2000 °/s, ±16 g, 16 bits)
/// for each of --gyro-range-dps, --accel-range-g, --gyro-adc-bits, --accel-adc-bits not `given`.
void apply_imu_defaults(SimConfig& c, const std::function<bool(std::string_view flag)>& given);
/// The two boards' mountings (board → segment, row-major 3×3) for c.mounting.
std::array<std::array<double, 9>, 2> mounting_matrices(const SimConfig& c);

// --- anti-alias filter (also used by the tests) ----------------------------------------------

/// 4th-order Butterworth low-pass as two biquads (bilinear transform, pre-warped), run at the
/// simulator's internal high rate before sampling.
class AntiAlias {
 public:
  AntiAlias(double cutoff_hz, double rate_hz);
  double update(double x) noexcept;

 private:
  struct Biquad { double b0, b1, b2, a1, a2, z1, z2; };
  std::array<Biquad, 2> s_{};
};

}  // namespace gyrogonio::sim
