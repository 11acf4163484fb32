// SPDX-License-Identifier: MIT
// `simulate --imu 6axis`: the scenario's sagittal motion made 3-D (hip ab/adduction and rotation,
// the shank following the thigh about the knee's hinge), read by two 6-axis IMUs mounted on the
// segments at any orientation. Conventions: docs/conventions.md ("6-axis trials").
//
// World frame W: x up, y forward in the sagittal plane, z = x × y lateral (the planar world's axes
// relabelled; a segment at sagittal tilt θ with no out-of-plane motion has R = Rz(θ)). Segment
// frames are those of the planar clusters (x proximal, z the hinge). Thigh R_t = Ry(α)·Rz(θ_t)·Rx(ρ)
// (α ab/adduction, ρ rotation about the thigh's long axis), shank R_s = R_t·Rz(θ_s − θ_t)·Ry(λ)
// (λ knee laxity, 0 by default: an exact hinge). Rates are exact (the angles are analytic profiles);
// cluster accelerations are the second central difference of the exact cluster position (h = 1 ms).
// A board on a segment has the fixed mounting M (board → segment): it reads Mᵀ·f and Mᵀ·ω.
#include "sim.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace gyrogonio::sim {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRad2Deg = 180.0 / kPi;

using V3 = std::array<double, 3>;
using M3 = std::array<double, 9>;  // row-major

M3 mul(const M3& a, const M3& b) noexcept {
  M3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[3 * i + j] += a[3 * i + k] * b[3 * k + j];
  return c;
}
V3 mv(const M3& a, const V3& v) noexcept {
  return {a[0] * v[0] + a[1] * v[1] + a[2] * v[2], a[3] * v[0] + a[4] * v[1] + a[5] * v[2],
          a[6] * v[0] + a[7] * v[1] + a[8] * v[2]};
}
V3 mtv(const M3& a, const V3& v) noexcept {  // aᵀ·v
  return {a[0] * v[0] + a[3] * v[1] + a[6] * v[2], a[1] * v[0] + a[4] * v[1] + a[7] * v[2],
          a[2] * v[0] + a[5] * v[1] + a[8] * v[2]};
}
M3 rot(int axis, double r) noexcept {
  const double c = std::cos(r), s = std::sin(r);
  if (axis == 0) return {1, 0, 0, 0, c, -s, 0, s, c};
  if (axis == 1) return {c, 0, s, 0, 1, 0, -s, 0, c};
  return {c, -s, 0, s, c, 0, 0, 0, 1};
}
V3 e(int axis) noexcept {
  V3 v{};
  v[static_cast<std::size_t>(axis)] = 1.0;
  return v;
}
V3 add(const V3& a, const V3& b, double k = 1.0) noexcept { return {a[0] + k * b[0], a[1] + k * b[1], a[2] + k * b[2]}; }

/// Rotation matrix → unit quaternion (w, x, y, z), w >= 0.
std::array<double, 4> quat(const M3& m) noexcept {
  std::array<double, 4> q{};
  const double tr = m[0] + m[4] + m[8];
  if (tr > 0) {
    const double s = std::sqrt(tr + 1.0) * 2;
    q = {0.25 * s, (m[7] - m[5]) / s, (m[2] - m[6]) / s, (m[3] - m[1]) / s};
  } else if (m[0] > m[4] && m[0] > m[8]) {
    const double s = std::sqrt(1.0 + m[0] - m[4] - m[8]) * 2;
    q = {(m[7] - m[5]) / s, 0.25 * s, (m[1] + m[3]) / s, (m[2] + m[6]) / s};
  } else if (m[4] > m[8]) {
    const double s = std::sqrt(1.0 + m[4] - m[0] - m[8]) * 2;
    q = {(m[2] - m[6]) / s, (m[1] + m[3]) / s, 0.25 * s, (m[5] + m[7]) / s};
  } else {
    const double s = std::sqrt(1.0 + m[8] - m[0] - m[4]) * 2;
    q = {(m[3] - m[1]) / s, (m[2] + m[6]) / s, (m[5] + m[7]) / s, 0.25 * s};
  }
  if (q[0] < 0)
    for (auto& x : q) x = -x;
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (auto& x : q) x /= n;
  return q;
}

/// The random streams of this mode (beside sensors.cpp's, which stay as they are).
enum Stream6 : std::uint32_t { kMotion3d = 60, kMounting, kBias6, kNoise6, kAccel6, kRandomWalk6, kThermal6, kScale6 };

/// Angles of the out-of-plane motion, each a sum of enveloped sines over the movement periods.
struct Motion3d {
  Profile abduction, rotation, laxity;  // rad
};

Motion3d make_motion3d(const SimConfig& c, const Motion& m) {
  Motion3d o;
  Rng r(c.seed, kMotion3d);
  std::vector<Interval> on = m.moving;
  if (on.empty()) on.push_back({0.0, m.duration_s});
  const double fa = 0.6 * r.uniform(0.8, 1.2), fr = 0.45 * r.uniform(0.8, 1.2), fl = 0.8 * r.uniform(0.8, 1.2);
  const double pa = r.uniform(0, 2 * kPi), pr = r.uniform(0, 2 * kPi), pl = r.uniform(0, 2 * kPi);
  for (const auto& iv : on) {
    const double len = iv.t1_s - iv.t0_s;
    if (len <= 0.1) continue;
    const double ramp = std::min(0.5, 0.25 * len);
    o.abduction.add_sine(c.hip_abduction_deg / kRad2Deg, fa, pa, iv.t0_s, iv.t1_s, ramp);
    o.rotation.add_sine(c.hip_rotation_deg / kRad2Deg, fr, pr, iv.t0_s, iv.t1_s, ramp);
    o.laxity.add_sine(c.knee_laxity_deg / kRad2Deg, fl, pl, iv.t0_s, iv.t1_s, ramp);
  }
  return o;
}

struct Pose {
  M3 rt, rs;    // segment → world
  V3 wt, ws;    // body rates, segment axes, rad/s
  V3 pt, ps;    // cluster positions, world, m
  double knee_rad, knee_rps, thigh_tilt_rad, shank_tilt_rad;
};

Pose pose(const Motion& m, const Motion3d& o, const Body& b, double t) {
  const Pva tt = m.thigh_tilt.eval(t), ts = m.shank_tilt.eval(t);
  const Pva al = o.abduction.eval(t), rh = o.rotation.eval(t), lx = o.laxity.eval(t);
  const double kp = ts.p - tt.p, kv = ts.v - tt.v;
  Pose p;
  const M3 a = rot(1, al.p), f = rot(2, tt.p), r = rot(0, rh.p);
  p.rt = mul(a, mul(f, r));
  // ω_body of A(α)·F(θ)·R(ρ): Rᵀ Fᵀ e_y α' + Rᵀ e_z θ' + e_x ρ'.
  const V3 w1 = mtv(r, mtv(f, e(1))), w2 = mtv(r, e(2));
  p.wt = {w1[0] * al.v + w2[0] * tt.v + rh.v, w1[1] * al.v + w2[1] * tt.v, w1[2] * al.v + w2[2] * tt.v};
  const M3 k = rot(2, kp), l = rot(1, lx.p), kl = mul(k, l);
  p.rs = mul(p.rt, kl);
  const V3 w3 = mtv(kl, p.wt), w4 = mtv(l, e(2));
  p.ws = {w3[0] + w4[0] * kv, w3[1] + w4[1] * kv + lx.v, w3[2] + w4[2] * kv};
  // The chain: anchor from the planar profiles (planar (x_p, y_p) is W (y_p, −x_p, 0)).
  const V3 anchor{m.anchor_y.eval(t).p, -m.anchor_x.eval(t).p, 0.0};
  const V3 xt = mv(p.rt, e(0)), xs = mv(p.rs, e(0)), yt = mv(p.rt, e(1)), ys = mv(p.rs, e(1));
  V3 knee{}, ankle{};
  if (m.anchor == Anchor::kAnkle) {
    ankle = anchor;
    knee = add(ankle, xs, b.shank_length_m);
  } else {
    knee = add(anchor, xt, -b.thigh_length_m);
    ankle = add(knee, xs, -b.shank_length_m);
  }
  p.pt = add(add(knee, xt, b.thigh_cluster_m), yt, b.thigh_offset_m);
  p.ps = add(add(ankle, xs, b.shank_cluster_m), ys, b.shank_offset_m);
  p.knee_rad = kp;
  p.knee_rps = kv;
  p.thigh_tilt_rad = tt.p;
  p.shank_tilt_rad = ts.p;
  return p;
}

double quantise(double x, double range, int bits) noexcept {
  if (bits <= 0 || !(range > 0.0)) return x;
  const double half = std::ldexp(1.0, bits - 1);
  const double lsb = range / half;
  return std::clamp(std::nearbyint(x / lsb), -half, half - 1.0) * lsb;
}
double clip(double x, double range) noexcept { return range > 0.0 ? std::clamp(x, -range, range) : x; }

/// A uniformly random rotation with the board's z on the lateral side (within 90° of the segment's
/// +z): the strapping that gives flexion its sign from the hinge axes' sign rule (docs/six-axis.md).
M3 random_mounting(std::uint64_t seed, std::uint32_t seg) {
  Rng r(seed, kMounting, seg);
  double q[4];
  double n = 0;
  do {
    n = 0;
    for (double& x : q) {
      x = r.normal();
      n += x * x;
    }
  } while (n < 1e-12);
  n = std::sqrt(n);
  const double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
  M3 m{1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
       2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
       2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
  if (m[8] < 0) {  // board z (column 2) medial: turn the board half a turn about its own x
    for (int i = 0; i < 3; ++i) {
      m[3 * i + 1] = -m[3 * i + 1];
      m[3 * i + 2] = -m[3 * i + 2];
    }
  }
  return m;
}

}  // namespace

std::array<std::array<double, 3>, 2> parse_mounting_deg(std::string_view text) {
  std::array<std::array<double, 3>, 2> v{};
  std::size_t at = 0;
  for (std::size_t k = 0; k < 6; ++k) {
    const std::size_t comma = text.find(',', at);
    if ((k < 5) == (comma == std::string_view::npos))
      throw std::invalid_argument(fmt::format(
          "--mounting '{}': expected aligned, random or six angles TX,TY,TZ,SX,SY,SZ in degrees", text));
    std::string_view item = text.substr(at, k < 5 ? comma - at : std::string_view::npos);
    double x = 0;
    const auto r = std::from_chars(item.data(), item.data() + item.size(), x);
    if (item.empty() || r.ec != std::errc() || r.ptr != item.data() + item.size() || !std::isfinite(x) ||
        std::abs(x) > 360.0)
      throw std::invalid_argument(fmt::format(
          "--mounting '{}': angle {} is not a number within +/-360 degrees (expected TX,TY,TZ,SX,SY,SZ)", text, k + 1));
    v[k / 3][k % 3] = x;
    at = comma + 1;
  }
  return v;
}

void apply_imu_defaults(SimConfig& c, const std::function<bool(std::string_view flag)>& given) {
  if (c.imu != "6axis") return;
  if (!given("--gyro-range-dps")) c.gyro_range_dps = 2000.0;
  if (!given("--accel-range-g")) c.accel_range_g = 16.0;
  if (!given("--gyro-adc-bits")) c.gyro_adc_bits = 16;
  if (!given("--accel-adc-bits")) c.accel_adc_bits = 16;
}

std::array<std::array<double, 9>, 2> mounting_matrices(const SimConfig& c) {
  std::array<std::array<double, 9>, 2> out{};
  for (std::uint32_t s = 0; s < 2; ++s) {
    if (c.mounting == "aligned") {
      out[s] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    } else if (c.mounting == "random") {
      out[s] = random_mounting(c.seed, s);
    } else {
      const auto a = parse_mounting_deg(c.mounting);
      out[s] = mul(rot(0, a[s][0] / kRad2Deg), mul(rot(1, a[s][1] / kRad2Deg), rot(2, a[s][2] / kRad2Deg)));
    }
  }
  return out;
}

Trial6 simulate6(const SimConfig& c) {
  c.validate();
  const Motion m = make_motion(c);
  const Motion3d o = make_motion3d(c, m);
  const auto n = static_cast<std::size_t>(std::floor(m.duration_s * c.rate_hz + 1e-9)) + 1;
  const auto mount = mounting_matrices(c);

  // Per board and axis: null (bias), thermal ramp, scale errors, accelerometer offsets.
  struct Board {
    V3 null_dps, thermal_dps, gyro_scale, acc_offset_g, acc_scale;
    double previous_day_null_dps;  // along the true hinge axis (what methods A and D use)
  };
  Board bd[2]{};
  for (std::uint32_t s = 0; s < 2; ++s) {
    Rng rb(c.seed, kBias6, s), rt(c.seed, kThermal6, s), rs(c.seed, kScale6, s), ra(c.seed, kAccel6, s);
    for (std::size_t k = 0; k < 3; ++k) {
      bd[s].null_dps[k] = rb.symmetric(c.gyro_null_dps);
      bd[s].thermal_dps[k] = rt.sign() * c.gyro_thermal_dps * rt.uniform(0.5, 1.0);
      bd[s].gyro_scale[k] = 1.0 + rs.symmetric(c.gyro_scale_error);
      bd[s].acc_scale[k] = 1.0 + rs.symmetric(c.accel_scale_error);
      bd[s].acc_offset_g[k] = ra.symmetric(c.accel_offset_g);
    }
    const V3 j = c.errors_frame == "segment" ? e(2) : mtv(mount[s], e(2));  // the hinge in the errors' frame
    const double along = bd[s].null_dps[0] * j[0] + bd[s].null_dps[1] * j[1] + bd[s].null_dps[2] * j[2];
    bd[s].previous_day_null_dps = along + rb.sign() * c.gyro_between_days_dps * rb.uniform(0.75, 1.25);
  }
  Rng gyro_noise[2] = {Rng(c.seed, kNoise6, 0), Rng(c.seed, kNoise6, 1)};
  Rng acc_noise[2] = {Rng(c.seed, kNoise6, 2), Rng(c.seed, kNoise6, 3)};
  Rng rw_rng[2] = {Rng(c.seed, kRandomWalk6, 0), Rng(c.seed, kRandomWalk6, 1)};
  V3 rw[2]{};
  Rng rj(c.seed, 40), rd(c.seed, 41);  // jitter and drops, as the planar mode
  Rng gn(c.seed, 50);
  const double nl_sign = Rng(c.seed, 51).sign();

  Trial6 out;
  out.thigh_previous_day_null_dps = bd[0].previous_day_null_dps;
  out.shank_previous_day_null_dps = bd[1].previous_day_null_dps;
  out.rows.reserve(n);
  const double dt = 1.0 / c.rate_hz, h = 1e-3;
  const double lim = 0.45 / c.rate_hz;
  for (std::size_t k = 0; k < n; ++k) {
    const double jit = std::clamp(c.jitter_s * rj.normal(), -lim, lim);
    const double tk = std::nearbyint((static_cast<double>(k) / c.rate_hz + (k == 0 ? 0.0 : jit)) * 1e6) / 1e6;
    const bool keep = !(k > 0 && rd.uniform() < c.drop_prob);
    const Pose p = pose(m, o, c.body, tk);
    const Pose pm = pose(m, o, c.body, tk - h), pp = pose(m, o, c.body, tk + h);
    Row6 r{};
    r.t_s = tk;
    for (std::uint32_t s = 0; s < 2; ++s) {
      const M3& R = s == 0 ? p.rt : p.rs;
      const V3& pos = s == 0 ? p.pt : p.ps;
      const V3& pos_m = s == 0 ? pm.pt : pm.ps;
      const V3& pos_p = s == 0 ? pp.pt : pp.ps;
      V3 acc_g{};
      for (std::size_t i = 0; i < 3; ++i) acc_g[i] = (pos_p[i] - 2 * pos[i] + pos_m[i]) / (h * h) / kGravity_mps2;
      acc_g[0] += 1.0;  // specific force: a − g, with g = −1 g along W x (up)
      const V3 f_seg = mtv(R, acc_g);
      const V3 w_seg = s == 0 ? p.wt : p.ws;
      // The sensor errors act on the board's axes, or (--errors-frame segment) on the segment's, the
      // same physical errors whatever the mounting: what a mounting-invariance test compares.
      const bool seg_frame = c.errors_frame == "segment";
      const V3 f = seg_frame ? f_seg : mtv(mount[s], f_seg), w = seg_frame ? w_seg : mtv(mount[s], w_seg);
      Board& b = bd[s];
      if (k > 0)
        for (auto& x : rw[s]) x += c.gyro_rw_dps_per_sqrt_s * std::sqrt(dt) * rw_rng[s].normal();
      V3 gv{}, av{};
      for (std::size_t i = 0; i < 3; ++i) {
        const double null = b.null_dps[i] + b.thermal_dps[i] * (1.0 - std::exp(-tk / c.gyro_thermal_tau_s)) + rw[s][i];
        gv[i] = b.gyro_scale[i] * w[i] * kRad2Deg + null + c.gyro_noise_dps * gyro_noise[s].normal();
        av[i] = b.acc_scale[i] * f[i] + b.acc_offset_g[i] + c.accel_noise_g * acc_noise[s].normal();
      }
      if (seg_frame) {
        gv = mtv(mount[s], gv);
        av = mtv(mount[s], av);
      }
      for (std::size_t i = 0; i < 3; ++i) {
        r.imu[s][i] = quantise(clip(av[i], c.accel_range_g), c.accel_range_g, c.accel_adc_bits);
        r.imu[s][3 + i] = quantise(clip(gv[i], c.gyro_range_dps), c.gyro_range_dps, c.gyro_adc_bits);
      }
      const M3 board_to_world = mul(R, mount[s]);
      r.quat[s] = quat(board_to_world);
      r.up[s] = mtv(board_to_world, e(0));
      r.hinge[s] = mtv(mount[s], e(2));
    }
    r.true_knee_deg = p.knee_rad * kRad2Deg;
    r.true_knee_vel_dps = p.knee_rps * kRad2Deg;
    r.true_thigh_tilt_deg = p.thigh_tilt_rad * kRad2Deg;
    r.true_shank_tilt_deg = p.shank_tilt_rad * kRad2Deg;
    const double knee = r.true_knee_deg;
    r.ref_knee_deg = knee + nl_sign * c.gonio_nonlinearity_deg * std::sin(kPi * knee / 90.0) + c.gonio_noise_deg * gn.normal();
    if (keep && static_cast<double>(k) >= c.start_s * c.rate_hz - 1e-9) out.rows.push_back(r);
  }
  if (out.rows.empty()) {
    throw std::invalid_argument(fmt::format("--start-s = {} is out of range: below the trial's duration, {} s",
                                            c.start_s, m.duration_s));
  }
  return out;
}

std::string trial6_csv(const Trial6& tr) {
  fmt::memory_buffer b;
  fmt::format_to(std::back_inserter(b), "t_s");
  for (const char* s : {"thigh", "shank"})
    for (const char* col : {"ax_g", "ay_g", "az_g", "gx_dps", "gy_dps", "gz_dps"}) fmt::format_to(std::back_inserter(b), ",{}_{}", s, col);
  fmt::format_to(std::back_inserter(b), ",ref_knee_deg,true_knee_deg,true_knee_vel_dps,true_thigh_tilt_deg,true_shank_tilt_deg");
  for (const char* s : {"thigh", "shank"}) {
    for (const char* col : {"qw", "qx", "qy", "qz", "up_x", "up_y", "up_z", "hinge_x", "hinge_y", "hinge_z"})
      fmt::format_to(std::back_inserter(b), ",true_{}_{}", s, col);
  }
  b.push_back('\n');
  for (const Row6& r : tr.rows) {
    fmt::format_to(std::back_inserter(b), "{:.6f}", r.t_s);
    for (int s = 0; s < 2; ++s) {
      const auto& v = r.imu[static_cast<std::size_t>(s)];
      fmt::format_to(std::back_inserter(b), ",{:.6f},{:.6f},{:.6f},{:.4f},{:.4f},{:.4f}", v[0], v[1], v[2], v[3], v[4], v[5]);
    }
    fmt::format_to(std::back_inserter(b), ",{:.4f},{:.5f},{:.4f},{:.5f},{:.5f}", r.ref_knee_deg, r.true_knee_deg,
                   r.true_knee_vel_dps, r.true_thigh_tilt_deg, r.true_shank_tilt_deg);
    for (std::size_t s = 0; s < 2; ++s) {
      const auto& q = r.quat[s];
      fmt::format_to(std::back_inserter(b), ",{:.7f},{:.7f},{:.7f},{:.7f},{:.7f},{:.7f},{:.7f},{:.7f},{:.7f},{:.7f}", q[0],
                     q[1], q[2], q[3], r.up[s][0], r.up[s][1], r.up[s][2], r.hinge[s][0], r.hinge[s][1], r.hinge[s][2]);
    }
    b.push_back('\n');
  }
  return fmt::to_string(b);
}

std::string nulls6_csv(const Trial6& t) {
  return fmt::format("segment,previous_day_null_dps\nthigh,{:.4f}\nshank,{:.4f}\n", t.thigh_previous_day_null_dps,
                     t.shank_previous_day_null_dps);
}

}  // namespace gyrogonio::sim
