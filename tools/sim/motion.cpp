// SPDX-License-Identifier: MIT
// Random numbers, smooth analytic profiles, chain kinematics and the scenario motions.
#include "sim.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace gyrogonio::sim {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double deg(double d) noexcept { return d * kPi / 180.0; }

std::uint64_t splitmix64(std::uint64_t& x) noexcept {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }

/// Minimum-jerk step shape s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ and its derivatives in τ.
Pva quintic(double tau) noexcept {
  if (tau <= 0.0) return {0, 0, 0};
  if (tau >= 1.0) return {1, 0, 0};
  const double t2 = tau * tau;
  return {t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2), 30.0 * t2 * (1.0 - tau) * (1.0 - tau),
          60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)};
}

/// Window rising over [on, on+ramp] and falling over [off−ramp, off], with time derivatives.
Pva window(double t, double on, double off, double ramp) noexcept {
  const Pva up = quintic((t - on) / ramp);
  const Pva dn = quintic((t - (off - ramp)) / ramp);
  return {up.p - dn.p, (up.v - dn.v) / ramp, (up.a - dn.a) / (ramp * ramp)};
}

}  // namespace

// --- Rng ---------------------------------------------------------------------------------------

Rng::Rng(std::uint64_t seed, std::uint32_t effect, std::uint32_t segment) noexcept {
  std::uint64_t x = seed ^ (0xD1B54A32D192ED03ull * (std::uint64_t{effect} * 64u + segment + 1u));
  for (auto& s : s_) s = splitmix64(x);
}

std::uint64_t Rng::next_u64() noexcept {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform() noexcept { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
double Rng::uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }
double Rng::symmetric(double h) noexcept { return h * (2.0 * uniform() - 1.0); }
double Rng::sign() noexcept { return (next_u64() >> 63) != 0 ? 1.0 : -1.0; }

double Rng::normal() noexcept {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u = 0, v = 0, s = 0;
  do {
    u = 2.0 * uniform() - 1.0;
    v = 2.0 * uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double f = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * f;
  has_spare_ = true;
  return u * f;
}

// --- Profile -----------------------------------------------------------------------------------

void Profile::add_const(double c) { constant_ += c; }

void Profile::add_step(double t0_s, double dur_s, double delta) {
  if (!(dur_s > 0.0)) throw std::invalid_argument("Profile::add_step: duration must be > 0");
  steps_.push_back({t0_s, dur_s, delta});
}

void Profile::add_sine(double amp, double hz, double phase_rad, double t_on_s, double t_off_s, double ramp_s) {
  if (!(ramp_s > 0.0) || !(t_off_s - t_on_s >= 2.0 * ramp_s))
    throw std::invalid_argument("Profile::add_sine: window shorter than its two ramps");
  sines_.push_back({amp, 2.0 * kPi * hz, phase_rad, t_on_s, t_off_s, ramp_s});
}

Pva Profile::eval(double t) const noexcept {
  Pva r{constant_, 0, 0};
  for (const auto& s : steps_) {
    const Pva q = quintic((t - s.t0) / s.dur);
    r.p += s.delta * q.p;
    r.v += s.delta * q.v / s.dur;
    r.a += s.delta * q.a / (s.dur * s.dur);
  }
  for (const auto& s : sines_) {
    if (t <= s.t_on || t >= s.t_off) continue;
    const Pva e = window(t, s.t_on, s.t_off, s.ramp);
    const double ph = s.w * t + s.phase;
    const double x = s.amp * std::sin(ph), xd = s.amp * s.w * std::cos(ph), xdd = -s.w * s.w * x;
    r.p += e.p * x;
    r.v += e.v * x + e.p * xd;
    r.a += e.a * x + 2.0 * e.v * xd + e.p * xdd;
  }
  return r;
}

// --- kinematics --------------------------------------------------------------------------------
// World frame: y up, x in the plane, z = x × y. A segment at tilt θ has its proximal direction
// u = (−sin θ, cos θ) and its cluster y axis v = (−cos θ, −sin θ); du/dt = θ'v, dv/dt = −θ'u.

namespace {

Vec2 unit_u(double th) noexcept { return {-std::sin(th), std::cos(th)}; }
Vec2 unit_v(double th) noexcept { return {-std::cos(th), -std::sin(th)}; }

/// Acceleration of the far end of a rigid segment of length L relative to its near end.
Vec2 segment_acc(const Pva& th, double L) noexcept {
  const Vec2 u = unit_u(th.p), v = unit_v(th.p);
  const double w2 = th.v * th.v;
  return {L * (th.a * v.x - w2 * u.x), L * (th.a * v.y - w2 * u.y)};
}

}  // namespace

std::pair<double, double> specific_force_g(const Pva& th, Vec2 ja, double d, double e) noexcept {
  const Vec2 u = unit_u(th.p), v = unit_v(th.p);
  const double w2 = th.v * th.v;
  // P'' = J'' + d(θ''v − θ'²u) − e(θ''u + θ'²v); specific force f = P'' − g_vec, g_vec = (0, −g).
  const double px = ja.x + d * (th.a * v.x - w2 * u.x) - e * (th.a * u.x + w2 * v.x);
  const double py = ja.y + d * (th.a * v.y - w2 * u.y) - e * (th.a * u.y + w2 * v.y) + kGravity_mps2;
  return {(px * u.x + py * u.y) / kGravity_mps2, (px * v.x + py * v.y) / kGravity_mps2};
}

ChainKinematics evaluate(const Motion& m, const Body& b, double t) {
  const Pva tt = m.thigh_tilt.eval(t), ts = m.shank_tilt.eval(t);
  const Pva axp = m.anchor_x.eval(t), ayp = m.anchor_y.eval(t);
  const Vec2 ut = unit_u(tt.p), us = unit_u(ts.p);
  ChainKinematics k;
  Vec2 ankle_acc, knee_acc;
  if (m.anchor == Anchor::kAnkle) {
    k.ankle_m = {axp.p, ayp.p};
    k.knee_m = {k.ankle_m.x + b.shank_length_m * us.x, k.ankle_m.y + b.shank_length_m * us.y};
    k.hip_m = {k.knee_m.x + b.thigh_length_m * ut.x, k.knee_m.y + b.thigh_length_m * ut.y};
    ankle_acc = {axp.a, ayp.a};
    const Vec2 s = segment_acc(ts, b.shank_length_m);
    knee_acc = {ankle_acc.x + s.x, ankle_acc.y + s.y};
  } else {
    k.hip_m = {axp.p, ayp.p};
    k.knee_m = {k.hip_m.x - b.thigh_length_m * ut.x, k.hip_m.y - b.thigh_length_m * ut.y};
    k.ankle_m = {k.knee_m.x - b.shank_length_m * us.x, k.knee_m.y - b.shank_length_m * us.y};
    const Vec2 th = segment_acc(tt, b.thigh_length_m);
    knee_acc = {axp.a - th.x, ayp.a - th.y};
    const Vec2 s = segment_acc(ts, b.shank_length_m);
    ankle_acc = {knee_acc.x - s.x, knee_acc.y - s.y};
  }
  const auto fill = [](SegmentKinematics& sk, const Pva& th, Vec2 joint, Vec2 joint_acc, double d, double e) {
    sk.tilt_rad = th.p;
    sk.rate_rps = th.v;
    sk.acc_rps2 = th.a;
    const auto [fx, fy] = specific_force_g(th, joint_acc, d, e);
    sk.fx_g = fx;
    sk.fy_g = fy;
    const Vec2 u = unit_u(th.p), v = unit_v(th.p);
    sk.cluster_pos_m = {joint.x + d * u.x + e * v.x, joint.y + d * u.y + e * v.y};
  };
  fill(k.thigh, tt, k.knee_m, knee_acc, b.thigh_cluster_m, b.thigh_offset_m);
  fill(k.shank, ts, k.ankle_m, ankle_acc, b.shank_cluster_m, b.shank_offset_m);
  return k;
}

// --- scenario motions --------------------------------------------------------------------------

namespace {

enum Stream : std::uint32_t { kMotion = 1 };

/// Builds a sit/stand sequence phase by phase, keeping the current posture.
class SitStandBuilder {
 public:
  SitStandBuilder(const SimConfig& c, Motion& m, Rng& rng) : c_(c), m_(m), rng_(rng) {
    para_ = c.profile == "paraplegic";
  }
  double vary(double x) { return x * (1.0 + rng_.symmetric(c_.variability)); }

  void start_sitting() {
    shank_ = deg(vary(6.0));
    thigh_ = shank_ - deg(90.0 + rng_.symmetric(5.0));
    m_.shank_tilt.add_const(shank_);
    m_.thigh_tilt.add_const(thigh_);
  }
  void start_standing() {
    shank_ = deg(stand_shank_deg());
    thigh_ = shank_ - deg(stand_knee_deg());
    m_.shank_tilt.add_const(shank_);
    m_.thigh_tilt.add_const(thigh_);
  }
  void rest_sitting(double dur) { t_ += dur; }
  void rest_standing(double dur) {
    // Postural sway (ankle strategy on the shank, a smaller knee component) while standing.
    const double ramp = std::min(1.0, dur / 4.0);
    if (c_.sway_deg > 0.0 && dur > 2.0 * ramp + 0.1) {
      const double sway = deg(c_.sway_deg) * (para_ ? 0.5 : 1.0);
      const double f1 = rng_.uniform(0.15, 0.35), f2 = rng_.uniform(0.4, 0.8);
      const double p1 = rng_.uniform(0, 2 * kPi), p2 = rng_.uniform(0, 2 * kPi), p3 = rng_.uniform(0, 2 * kPi);
      m_.shank_tilt.add_sine(sway, f1, p1, t_, t_ + dur, ramp);
      m_.thigh_tilt.add_sine(sway, f1, p1, t_, t_ + dur, ramp);
      m_.shank_tilt.add_sine(0.4 * sway, f2, p2, t_, t_ + dur, ramp);
      m_.thigh_tilt.add_sine(0.2 * sway, f2, p3, t_, t_ + dur, ramp);
    }
    t_ += dur;
  }
  /// Sit-to-stand: the shank tilts forward before seat-off, then both segments extend.
  double rise(double T) {
    const double t0 = t_;
    const double s_target = deg(stand_shank_deg()), th_target = s_target - deg(stand_knee_deg());
    const double lean = deg(vary(10.0));
    if (para_) {
      // FES-driven quadriceps: a late, quick knee extension after the arm-assisted lift-off.
      m_.shank_tilt.add_step(t0, 0.40 * T, lean);
      m_.shank_tilt.add_step(t0 + 0.40 * T, 0.55 * T, s_target - shank_ - lean);
      m_.thigh_tilt.add_step(t0 + 0.30 * T, 0.65 * T, th_target - thigh_);
      m_.impacts.push_back({t0 + 0.30 * T, 0, 0.3});  // seat-off
    } else {
      m_.shank_tilt.add_step(t0, 0.45 * T, lean);
      m_.shank_tilt.add_step(t0 + 0.45 * T, 0.55 * T, s_target - shank_ - lean);
      m_.thigh_tilt.add_step(t0 + 0.25 * T, 0.75 * T, th_target - thigh_);
      m_.impacts.push_back({t0 + 0.25 * T, 0, 0.3});  // seat-off
    }
    shank_ = s_target;
    thigh_ = th_target;
    m_.moving.push_back({t0, t0 + T});
    t_ += T;
    return t0;
  }
  /// Stand-to-sit: hips back and down, the shank tilting forward then back to the seated angle.
  double sit(double T) {
    const double t0 = t_;
    const double s_target = deg(vary(6.0)), th_target = s_target - deg(90.0 + rng_.symmetric(5.0));
    const double lean = deg(vary(8.0));
    m_.shank_tilt.add_step(t0, 0.5 * T, lean);
    m_.shank_tilt.add_step(t0 + 0.5 * T, 0.5 * T, s_target - shank_ - lean);
    const double contact = t0 + (para_ ? 0.75 : 0.85) * T;
    m_.thigh_tilt.add_step(t0, contact - t0, th_target - thigh_);
    m_.impacts.push_back({contact, 0, para_ ? 1.5 : 1.0});  // seat contact (a paraplegic lands harder)
    m_.impacts.push_back({contact, 1, 0.3});
    shank_ = s_target;
    thigh_ = th_target;
    m_.moving.push_back({t0, t0 + T});
    t_ += T;
    return t0;
  }
  double now() const { return t_; }

 private:
  double stand_shank_deg() { return para_ ? rng_.uniform(-1.0, 1.0) : rng_.uniform(0.0, 2.0); }
  double stand_knee_deg() { return para_ ? rng_.uniform(-3.0, -1.0) : rng_.uniform(1.5, 5.0); }
  const SimConfig& c_;
  Motion& m_;
  Rng& rng_;
  bool para_{false};
  double t_{0}, shank_{0}, thigh_{0};
};

void sit_stand(const SimConfig& c, Motion& m, Rng& rng, bool long_trial) {
  SitStandBuilder b(c, m, rng);
  b.start_sitting();
  b.rest_sitting(std::max(2.0, b.vary(c.rest_s)));
  const int reps = c.reps > 0 ? c.reps : 2;
  const double target = long_trial ? (c.duration_s > 0 ? c.duration_s : 600.0) : 0.0;
  for (int i = 0; long_trial ? (i == 0 || b.now() < target - 60.0) : i < reps; ++i) {
    const double tr = b.rise(b.vary(c.rise_s));
    b.rest_standing(long_trial ? rng.uniform(5.0, 30.0) : b.vary(c.rest_s));
    const double ts = b.sit(b.vary(c.rise_s * 1.1));
    if (c.fes == "stand") m.fes_on.push_back({tr - 0.5, ts + 0.6 * c.rise_s});
    b.rest_sitting(long_trial ? rng.uniform(15.0, 60.0) : std::max(2.0, b.vary(c.rest_s)));
  }
  m.duration_s = std::max(b.now(), long_trial ? target : c.duration_s);
}

void stand_to_sit(const SimConfig& c, Motion& m, Rng& rng) {
  SitStandBuilder b(c, m, rng);
  b.start_standing();
  b.rest_standing(std::max(2.0, b.vary(c.rest_s)));
  const double ts = b.sit(b.vary(c.rise_s * 1.1));
  if (c.fes == "stand") m.fes_on.push_back({0.0, ts + 0.6 * c.rise_s});
  b.rest_sitting(std::max(2.0, b.vary(c.rest_s)));
  m.duration_s = std::max(b.now(), c.duration_s);
}

/// The paper's single-segment test: the upper segment of the pin-jointed model sweeps ~95° in
/// ~2 s about the pin (the knee), the lower segment stays fixed; still before and after.
void sweep(const SimConfig& c, Motion& m, Rng& rng) {
  const double var = c.variability;
  const double amp = deg(c.sweep_deg * (1.0 + rng.symmetric(var * 0.3)));
  const double dur = c.sweep_s * (1.0 + rng.symmetric(var));
  const double base = deg(rng.symmetric(0.5));  // lower segment, levelled by eye
  m.shank_tilt.add_const(base);
  const bool flexing = rng.sign() > 0;
  m.thigh_tilt.add_const(base + (flexing ? 0.0 : -amp));
  m.thigh_tilt.add_step(c.still_s, dur, flexing ? -amp : amp);
  m.moving.push_back({c.still_s, c.still_s + dur});
  m.duration_s = std::max(2.0 * c.still_s + dur, c.duration_s);
}

/// The paper's multi-segment model moved by hand through sit-to-stand and stand-to-sit.
void model_sit_stand(const SimConfig& c, Motion& m, Rng& rng) {
  const auto vary = [&](double x) { return x * (1.0 + rng.symmetric(c.variability)); };
  double shank = deg(vary(10.0)), thigh = shank - deg(85.0 + rng.symmetric(5.0));
  m.shank_tilt.add_const(shank);
  m.thigh_tilt.add_const(thigh);
  double t = std::max(1.0, vary(c.still_s));
  const int reps = c.reps > 0 ? c.reps : 1;
  const auto tremor = [&](double t0, double dur) {  // hand tremor while moving the model
    for (auto* p : {&m.thigh_tilt, &m.shank_tilt}) {
      p->add_sine(deg(0.15), rng.uniform(1.5, 4.0), rng.uniform(0, 2 * kPi), t0, t0 + dur, dur / 4.0);
    }
  };
  for (int i = 0; i < reps; ++i) {
    double T = vary(c.rise_s * 0.8);
    const double s_up = deg(rng.symmetric(1.0)), th_up = s_up - deg(rng.uniform(0.0, 3.0));
    m.shank_tilt.add_step(t + 0.1 * T, 0.9 * T, s_up - shank);
    m.thigh_tilt.add_step(t, T, th_up - thigh);
    tremor(t, T);
    m.moving.push_back({t, t + T});
    shank = s_up;
    thigh = th_up;
    t += T + vary(c.still_s);
    T = vary(c.rise_s * 0.8);
    const double s_dn = deg(vary(10.0)), th_dn = s_dn - deg(85.0 + rng.symmetric(5.0));
    m.shank_tilt.add_step(t, 0.9 * T, s_dn - shank);
    m.thigh_tilt.add_step(t, T, th_dn - thigh);
    tremor(t, T);
    m.moving.push_back({t, t + T});
    shank = s_dn;
    thigh = th_dn;
    t += T + vary(c.still_s);
  }
  m.duration_s = std::max(t, c.duration_s);
}

void quiet_standing(const SimConfig& c, Motion& m, Rng& rng) {
  SitStandBuilder b(c, m, rng);
  b.start_standing();
  const double dur = c.duration_s > 0 ? c.duration_s : 20.0;
  b.rest_standing(dur);
  if (c.fes == "stand") m.fes_on.push_back({0.0, dur});
  m.duration_s = dur;
}

/// Seated knee swinging: the hip and thigh are still, the shank swings about the knee.
void pendulum(const SimConfig& c, Motion& m, Rng& rng) {
  m.anchor = Anchor::kHip;
  m.anchor_y.add_const(0.45);
  const double thigh = deg(-90.0 + rng.symmetric(3.0));
  m.thigh_tilt.add_const(thigh);
  m.shank_tilt.add_const(deg(rng.symmetric(2.0)));
  const double dur = c.duration_s > 0 ? c.duration_s : 20.0;
  const double on = std::min(3.0, dur / 5.0), off = dur - on, ramp = std::min(1.5, (off - on) / 4.0);
  const double a = deg(c.swing_deg * (1.0 + rng.symmetric(c.variability)));
  const double f = c.swing_hz * (1.0 + rng.symmetric(0.5 * c.variability));
  // Knee extension makes the shank tilt negative: the swing is centred on −a.
  m.shank_tilt.add_step(on, ramp, -a);
  m.shank_tilt.add_step(off - ramp, ramp, a);
  m.shank_tilt.add_sine(a, f, rng.uniform(0, 2 * kPi), on, off, ramp);
  m.shank_tilt.add_sine(0.15 * a, f * 1.05, rng.uniform(0, 2 * kPi), on, off, ramp);  // amplitude beat
  m.moving.push_back({on, off});
  m.duration_s = dur;
}

/// Treadmill-like walking: the hip bobs in place, thigh and knee follow gait-like cycles.
void walking(const SimConfig& c, Motion& m, Rng& rng) {
  m.anchor = Anchor::kHip;
  m.anchor_y.add_const(0.90);
  const double dur = c.duration_s > 0 ? c.duration_s : 20.0;
  const double on = std::min(3.0, dur / 5.0), off = dur - on, ramp = std::min(1.5, (off - on) / 4.0);
  const double f = c.stride_hz * (1.0 + rng.symmetric(0.5 * c.variability));
  const double k0 = deg(rng.uniform(1.0, 4.0));
  const double hip_mean = deg(-10.0), knee_mean = deg(28.0);
  const double ph = rng.uniform(0, 2 * kPi);
  for (auto* p : {&m.thigh_tilt, &m.shank_tilt}) {  // thigh components also move the shank
    p->add_step(on, ramp, hip_mean);
    p->add_step(off - ramp, ramp, -hip_mean);
    p->add_sine(deg(-20.0), f, ph, on, off, ramp);
  }
  m.shank_tilt.add_const(k0);
  m.shank_tilt.add_step(on, ramp, knee_mean - k0);
  m.shank_tilt.add_step(off - ramp, ramp, k0 - knee_mean);
  m.shank_tilt.add_sine(deg(22.0), f, ph + 1.2, on, off, ramp);
  m.shank_tilt.add_sine(deg(6.0), 2.0 * f, 2.0 * ph + 0.5, on, off, ramp);
  m.anchor_y.add_sine(0.02, 2.0 * f, 2.0 * ph, on, off, ramp);  // vertical bob, twice per stride
  m.anchor_x.add_sine(0.01, 2.0 * f, 2.0 * ph + 1.0, on, off, ramp);
  if (c.fes == "stand") m.fes_on.push_back({on, off});
  m.moving.push_back({on, off});
  // Heel strikes once per stride, when the thigh is furthest forward (sin(ωt + ph) = 1).
  const double first = (kPi / 2.0 - ph) / (2.0 * kPi * f);
  for (double th = first; th < off - ramp; th += 1.0 / f) {
    if (th < on + ramp) continue;
    m.impacts.push_back({th, 1, 2.0});
    m.impacts.push_back({th, 0, 1.0});
  }
  m.duration_s = dur;
}

}  // namespace

Motion make_motion(const SimConfig& c) {
  c.validate();
  Motion m;
  Rng rng(c.seed, kMotion);
  const std::string& s = c.scenario;
  if (s == "sit-stand-sit") sit_stand(c, m, rng, false);
  else if (s == "long") sit_stand(c, m, rng, true);
  else if (s == "stand-to-sit") stand_to_sit(c, m, rng);
  else if (s == "sweep") sweep(c, m, rng);
  else if (s == "model-sit-stand") model_sit_stand(c, m, rng);
  else if (s == "quiet-standing") quiet_standing(c, m, rng);
  else if (s == "pendulum") pendulum(c, m, rng);
  else if (s == "walking") walking(c, m, rng);
  else throw std::invalid_argument("scenario: unknown '" + s + "'");
  if (c.fes == "on") m.fes_on = {{0.0, m.duration_s}};
  return m;
}

const std::vector<std::pair<std::string, std::string>>& scenarios() {
  static const std::vector<std::pair<std::string, std::string>> s{
      {"sweep", "2-D model, single segment: upper segment sweeps --sweep-deg in --sweep-s about the pin, "
                "--still-s still before and after (paper 3.3)"},
      {"model-sit-stand", "2-D model, both segments moved by hand through stand-up and sit-down (paper 3.3)"},
      {"sit-stand-sit", "ankle on the floor, shank about the ankle, thigh about the knee; --reps repetitions "
                        "with rests; --profile able|paraplegic (paper 3.4)"},
      {"stand-to-sit", "standing rest, one sit-down, seated rest"},
      {"quiet-standing", "standing with postural sway for --duration-s (default 20 s); with --fes stand|on "
                         "the whole trial is stimulated (paper 3.5)"},
      {"pendulum", "seated, hip and thigh still, shank swinging continuously about the knee (--swing-deg, "
                   "--swing-hz); never still while swinging"},
      {"walking", "treadmill-like gait cycles at --stride-hz with the hip bobbing in place"},
      {"long", "sit-stand-sit for --duration-s (default 600 s) with long rests: the gyro's thermal ramp and "
               "random walk accumulate"},
  };
  return s;
}

}  // namespace gyrogonio::sim
