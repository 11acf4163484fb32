// SPDX-License-Identifier: MIT
// Knee flexion about the identified hinge axis, at random board mountings, against the same motion
// measured with boards aligned to the segments (x along the segment, z the hinge). The simulated
// leg: thigh orientation from flexion, ab/adduction and rotation angles, shank = thigh turned by
// the knee angle about the hinge, 3 s of standing first (the static pose: knee 0). Each board sees
// the same gyro noise and bias in the segment's axes, rotated into its own (so the two cases differ
// by the mounting alone), and a linear acceleration of up to 0.3 g. Done-criterion (issue 14):
// within 0.2° of the aligned boards, hinge axes within 2° of the truth, for at least 20 seeds.
#include "gyrogonio/hinge.hpp"
#include "gyrogonio/inclination.hpp"
#include "gyrogonio/six_axis_knee.hpp"

#include <catch2/catch_test_macros.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <type_traits>
#include <vector>

using namespace gyrogonio;
namespace dq = gyrogonio::detail;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRate = 100.0;

dq::Quat axis_angle(int axis, double rad) {
  dq::Quat q{std::cos(rad / 2), 0, 0, 0};
  q[static_cast<std::size_t>(axis + 1)] = std::sin(rad / 2);
  return q;
}

struct Motion {
  double p1, p2, p3, p4;
  double ramp(double t) const { return t < 3 ? 0.0 : (t < 5 ? (1 - std::cos(kPi * (t - 3) / 2)) / 2 : 1.0); }
  /// thigh (segment → world) and knee angle (rad) at t
  dq::Quat thigh(double t) const {
    const double r = ramp(t), f = 2 * kPi * 0.9 * t;
    const double flex = r * 30 * std::sin(f + p3) * kPi / 180, abd = r * 8 * std::sin(2 * kPi * 0.6 * t + p2) * kPi / 180,
                 rot = r * 10 * std::sin(2 * kPi * 0.45 * t + p1) * kPi / 180;
    // standing: segment x up, z (hinge) along world y, y along world x... z = x × y
    const dq::Quat stand = dq::quat_mul(axis_angle(2, kPi / 2), axis_angle(1, -kPi / 2));
    return dq::quat_mul(stand, dq::quat_mul(axis_angle(0, rot), dq::quat_mul(axis_angle(1, abd), axis_angle(2, flex))));
  }
  double knee(double t) const {
    return ramp(t) * (30 + 30 * std::sin(2 * kPi * 0.9 * t + p4)) * kPi / 180 * (t < 3 ? 0 : 1);
  }
  dq::Quat shank(double t) const { return dq::quat_mul(thigh(t), axis_angle(2, knee(t))); }
};

/// Body rate (°/s, body axes) of q(t) by a central difference: 2 vec(q* ⊗ q').
template <class F>
dq::Vec3 body_rate(const F& q, double t) {
  const double h = 1e-5;
  const dq::Quat a = q(t - h), b = q(t + h), m = q(t);
  dq::Quat d{};
  for (int i = 0; i < 4; ++i) d[static_cast<std::size_t>(i)] = (b[static_cast<std::size_t>(i)] - a[static_cast<std::size_t>(i)]) / (2 * h);
  const dq::Quat w = dq::quat_mul(dq::quat_conj(m), d);
  return {2 * w[1] * 180 / kPi, 2 * w[2] * 180 / kPi, 2 * w[3] * 180 / kPi};
}

struct Boards {
  std::vector<ImuSample<double>> thigh, shank;
};

Boards measure(const Motion& mo, const dq::Mat3& m1, const dq::Mat3& m2, unsigned seed, double duration_s) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gn(0, 0.1), an(0, 0.002);
  std::uniform_real_distribution<double> ub(-0.3, 0.3);
  const dq::Vec3 b1{ub(rng), ub(rng), ub(rng)}, b2{ub(rng), ub(rng), ub(rng)};
  Boards out;
  const long n = std::lround(duration_s * kRate);
  for (long i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / kRate;
    const dq::Vec3 al{0.3 * std::sin(6.3 * t) * mo.ramp(t), 0.2 * std::cos(8.2 * t) * mo.ramp(t),
                      0.2 * std::sin(5.0 * t) * mo.ramp(t)};
    auto board = [&](const dq::Quat& q, const dq::Vec3& w, const dq::Vec3& b, const dq::Mat3& m) {
      const dq::Mat3 r = dq::quat_matrix(q);
      const dq::Vec3 f = dq::mat_t_vec(r, {al[0], al[1], al[2] + 1.0});  // segment axes
      const dq::Vec3 g{w[0] + b[0] + gn(rng), w[1] + b[1] + gn(rng), w[2] + b[2] + gn(rng)};
      const dq::Vec3 fa{f[0] + an(rng), f[1] + an(rng), f[2] + an(rng)};
      const dq::Vec3 gs = dq::mat_t_vec(m, g), fs = dq::mat_t_vec(m, fa);  // into the board's axes
      return ImuSample<double>{fs[0], fs[1], fs[2], gs[0], gs[1], gs[2]};
    };
    out.thigh.push_back(board(mo.thigh(t), body_rate([&](double s) { return mo.thigh(s); }, t), b1, m1));
    out.shank.push_back(board(mo.shank(t), body_rate([&](double s) { return mo.shank(s); }, t), b2, m2));
  }
  return out;
}

/// Knee flexion (degrees) from the boards: inclination per segment, the hinge planes, the offset
/// of the static pose (0.5–2.5 s, knee 0) removed.
std::vector<double> knee_from(const Boards& b, const HingePlane& pt, const HingePlane& ps) {
  InclinationEstimator<double> et(InclinationParams{}, kRate), es(InclinationParams{}, kRate);
  std::vector<double> k(b.thigh.size());
  double off = 0;
  int n = 0;
  for (std::size_t i = 0; i < b.thigh.size(); ++i) {
    const double t = static_cast<double>(i) / kRate;
    const auto ot = et.update(t, b.thigh[i]);
    const auto os = es.update(t, b.shank[i]);
    k[i] = hinge_knee_deg(pt, ot.up, ps, os.up);
    if (t >= 0.5 && t < 2.5) {
      off += k[i];
      ++n;
    }
  }
  for (auto& x : k) x = std::remainder(x - off / n, 360.0);
  return k;
}

dq::Quat random_quat(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  return dq::quat_normalised({n(rng), n(rng), n(rng), n(rng)});
}

double angle_deg(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  const double c = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180 / kPi;
}

}  // namespace

TEST_CASE("knee about the identified hinge: random mountings match aligned boards", "[six_axis][hinge]") {
  const dq::Mat3 eye{1, 0, 0, 0, 1, 0, 0, 0, 1};
  double worst_rms = 0, worst_axis = 0, worst_truth = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    std::mt19937 rng(1000 + seed);
    std::uniform_real_distribution<double> ph(0, 2 * kPi);
    const Motion mo{ph(rng), ph(rng), ph(rng), ph(rng)};
    // The sign rule (the axis points the way of the board's +z within 90°) gives flexion its sign
    // when each board's z is within 90° of the lateral direction (the usual strapping): a random
    // mounting with z medial is turned half a turn about the board's own x.
    auto lateral_z = [](dq::Mat3 m) {
      if (dq::mat_t_vec(m, {0, 0, 1})[2] >= 0) return m;
      for (int r = 0; r < 3; ++r) {  // m · diag(1, −1, −1)
        m[3 * r + 1] = -m[3 * r + 1];
        m[3 * r + 2] = -m[3 * r + 2];
      }
      return m;
    };
    const dq::Mat3 m1 = lateral_z(dq::quat_matrix(random_quat(rng)));
    const dq::Mat3 m2 = lateral_z(dq::quat_matrix(random_quat(rng)));
    const double duration = 40;
    const Boards aligned = measure(mo, eye, eye, seed, duration);
    const Boards mounted = measure(mo, m1, m2, seed, duration);
    // identified axes from the mounted boards' gyros
    std::vector<std::array<double, 3>> g1, g2;
    for (std::size_t i = 0; i < mounted.thigh.size(); ++i) {
      g1.push_back({mounted.thigh[i].gx_dps, mounted.thigh[i].gy_dps, mounted.thigh[i].gz_dps});
      g2.push_back({mounted.shank[i].gx_dps, mounted.shank[i].gy_dps, mounted.shank[i].gz_dps});
    }
    const HingeAxes h = identify_hinge_axes(g1, g2);
    REQUIRE(h.valid);
    const double e1 = angle_deg(h.thigh, dq::mat_t_vec(m1, {0, 0, 1}));
    const double e2 = angle_deg(h.shank, dq::mat_t_vec(m2, {0, 0, 1}));
    const auto ka = knee_from(aligned, HingePlane{}, HingePlane{});
    const auto km = knee_from(mounted, HingePlane::from_axis(h.thigh), HingePlane::from_axis(h.shank));
    // control: the mounted boards read as if aligned (z taken as the hinge) are far off
    const auto kw = knee_from(mounted, HingePlane{}, HingePlane{});
    double s = 0, st = 0, sw = 0;
    long n = 0;
    for (std::size_t i = 0; i < ka.size(); ++i) {
      const double t = static_cast<double>(i) / kRate;
      if (t < 5) continue;
      s += std::pow(km[i] - ka[i], 2);
      st += std::pow(ka[i] - mo.knee(t) * 180 / kPi, 2);
      sw += std::pow(std::remainder(kw[i] - ka[i], 360.0), 2);
      ++n;
    }
    const double rms = std::sqrt(s / static_cast<double>(n)), truth = std::sqrt(st / static_cast<double>(n));
    const double wrong = std::sqrt(sw / static_cast<double>(n));
    CAPTURE(seed, e1, e2, rms, truth, wrong);
    CHECK(wrong > 2.0);
    CHECK(e1 < 2.0);
    CHECK(e2 < 2.0);
    CHECK(rms < 0.2);
    CHECK(truth < 1.0);  // the aligned boards themselves follow the true knee angle
    worst_rms = std::max(worst_rms, rms);
    worst_axis = std::max({worst_axis, e1, e2});
    worst_truth = std::max(worst_truth, truth);
  }
  std::printf("knee about the hinge, 20 random mountings: worst RMS vs aligned boards %.3f deg, worst axis error "
              "%.3f deg, aligned boards vs truth worst %.3f deg\n",
              worst_rms, worst_axis, worst_truth);
}

TEST_CASE("SixAxisKnee: online axes and alignment at random mountings", "[six_axis][hinge]") {
  const dq::Mat3 eye{1, 0, 0, 0, 1, 0, 0, 0, 1};
  double worst = 0, worst_stated = 0, worst_vel = 0;
  for (unsigned seed = 31; seed <= 50; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> ph(0, 2 * kPi);
    const Motion mo{ph(rng), ph(rng), ph(rng), ph(rng)};
    auto lateral_z = [](dq::Mat3 m) {
      if (dq::mat_t_vec(m, {0, 0, 1})[2] >= 0) return m;
      for (int r = 0; r < 3; ++r) {
        m[3 * r + 1] = -m[3 * r + 1];
        m[3 * r + 2] = -m[3 * r + 2];
      }
      return m;
    };
    const dq::Mat3 m1 = lateral_z(dq::quat_matrix(random_quat(rng))), m2 = lateral_z(dq::quat_matrix(random_quat(rng)));
    const Boards aligned = measure(mo, eye, eye, seed, 40);
    const Boards mounted = measure(mo, m1, m2, seed, 40);
    SixAxisKneeParams pa;
    pa.thigh_hinge_axis = pa.shank_hinge_axis = std::array<double, 3>{0, 0, 1};
    pa.align_at_start = true;
    SixAxisKneeParams pm;
    pm.align_at_start = true;
    SixAxisKneeParams ps = pm;  // the true axes, stated
    ps.thigh_hinge_axis = dq::mat_t_vec(m1, {0, 0, 1});
    ps.shank_hinge_axis = dq::mat_t_vec(m2, {0, 0, 1});
    SixAxisKnee<double> ka(pa, kRate), km(pm, kRate), kst(ps, kRate);
    double s = 0, s2 = 0, sv = 0;
    long n = 0;
    bool uncertain_before = false;
    for (std::size_t i = 0; i < aligned.thigh.size(); ++i) {
      const double t = static_cast<double>(i) / kRate;
      const auto oa = ka.update(t, aligned.thigh[i], aligned.shank[i]);
      const auto om = km.update(t, mounted.thigh[i], mounted.shank[i]);
      const auto os = kst.update(t, mounted.thigh[i], mounted.shank[i]);
      if (t < 3) uncertain_before |= (om.flags & kUncertain) != 0 && !om.axes_known;
      if (t < 15) continue;  // the online axes: first estimate within the first cycles, then refined
      s += std::pow(om.knee_deg - oa.knee_deg, 2);
      s2 += std::pow(os.knee_deg - oa.knee_deg, 2);
      const double h = 1e-4;  // true knee rate by a central difference
      sv += std::pow(om.knee_vel_dps - (mo.knee(t + h) - mo.knee(t - h)) / (2 * h) * 180 / kPi, 2);
      ++n;
    }
    const double rms = std::sqrt(s / static_cast<double>(n)), rms_stated = std::sqrt(s2 / static_cast<double>(n));
    const double rms_vel = std::sqrt(sv / static_cast<double>(n));
    CAPTURE(seed, rms, rms_stated, rms_vel);
    CHECK(uncertain_before);  // no axes yet: said so
    CHECK(rms < 0.2);
    CHECK(rms_stated < 0.05);
    CHECK(rms_vel < 1.0);  // gyro noise 0.1 °/s per axis, bias removed by the inclination estimator
    worst = std::max(worst, rms);
    worst_stated = std::max(worst_stated, rms_stated);
    worst_vel = std::max(worst_vel, rms_vel);
  }
  std::printf("SixAxisKnee, 20 random mountings, t >= 15 s: online axes %.3f deg, stated true axes %.3f deg RMS "
              "vs aligned boards; knee rate vs truth %.3f deg/s\n",
              worst, worst_stated, worst_vel);
  // parameters
  SixAxisKneeParams bad;
  bad.thigh_hinge_axis = std::array<double, 3>{0, 0, 0};
  bad.shank_hinge_axis = std::array<double, 3>{0, 0, 1};
  CHECK_THROWS_AS((SixAxisKnee<double>(bad, kRate)), std::invalid_argument);
  bad.thigh_hinge_axis = std::array<double, 3>{0, 0, 1};
  bad.shank_hinge_axis.reset();
  CHECK_THROWS_AS((SixAxisKnee<double>(bad, kRate)), std::invalid_argument);
}

template class gyrogonio::SixAxisKnee<float>;
template class gyrogonio::SixAxisKnee<double>;

// Issue 11 item 6: SixAxisKnee (and its HingeAxisEstimator) have a plain, copyable State. Cut a trial
// anywhere, copy the state into a fresh estimator of the same parameters, and the rest of the run is
// the same bit for bit as the uncut run's; reset() is a freshly built estimator, bit for bit.
TEST_CASE("SixAxisKnee: get_state/set_state continues bit for bit, reset() is as built", "[six_axis][hinge][state]") {
  static_assert(std::is_copy_constructible_v<SixAxisKnee<double>::State>);
  static_assert(std::is_trivially_copyable_v<HingeAxisEstimator<>::State>);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ph(0, 2 * kPi);
  const Motion mo{ph(rng), ph(rng), ph(rng), ph(rng)};
  const dq::Mat3 m1 = dq::quat_matrix(random_quat(rng)), m2 = dq::quat_matrix(random_quat(rng));
  const Boards b = measure(mo, m1, m2, 7, 30);
  auto same = [](const SixAxisKneeOutput<double>& x, const SixAxisKneeOutput<double>& y) {
    return std::memcmp(&x.knee_deg, &y.knee_deg, sizeof(double)) == 0 &&
           std::memcmp(&x.knee_vel_dps, &y.knee_vel_dps, sizeof(double)) == 0 && x.thigh_axis == y.thigh_axis &&
           x.shank_axis == y.shank_axis && x.axes_known == y.axes_known && x.flags == y.flags;
  };
  for (const bool stated : {false, true}) {
    SixAxisKneeParams p;
    p.align_at_start = true;
    if (stated) {
      p.thigh_hinge_axis = dq::mat_t_vec(m1, {0, 0, 1});
      p.shank_hinge_axis = dq::mat_t_vec(m2, {0, 0, 1});
    }
    // The cut points: inside the alignment window, early in the motion, late in it.
    for (const std::size_t cut : {std::size_t{50}, std::size_t{900}, std::size_t{2200}}) {
      auto whole = std::make_unique<SixAxisKnee<double>>(p, kRate);
      auto first = std::make_unique<SixAxisKnee<double>>(p, kRate);
      std::size_t differ = 0;
      for (std::size_t i = 0; i < cut; ++i) {
        const double t = static_cast<double>(i) / kRate;
        differ += !same(whole->update(t, b.thigh[i], b.shank[i]), first->update(t, b.thigh[i], b.shank[i]));
      }
      const SixAxisKnee<double>::State saved = first->get_state();
      first.reset();  // the first estimator is gone: only the copied state carries on
      auto second = std::make_unique<SixAxisKnee<double>>(p, kRate);
      second->set_state(saved);
      bool known = false;
      for (std::size_t i = cut; i < b.thigh.size(); ++i) {
        const double t = static_cast<double>(i) / kRate;
        const auto o = whole->update(t, b.thigh[i], b.shank[i]);
        known |= o.axes_known;
        differ += !same(o, second->update({t, b.thigh[i], b.shank[i]}));
      }
      CAPTURE(stated, cut);
      CHECK(known);  // the run found (or was given) its axes: the state carried something
      CHECK(differ == 0);
      // reset(): the same as an estimator built now, over the whole trial.
      second->reset();
      auto fresh = std::make_unique<SixAxisKnee<double>>(p, kRate);
      std::size_t differ_reset = 0;
      for (std::size_t i = 0; i < b.thigh.size(); ++i) {
        const double t = static_cast<double>(i) / kRate;
        differ_reset += !same(second->update(t, b.thigh[i], b.shank[i]), fresh->update(t, b.thigh[i], b.shank[i]));
      }
      CHECK(differ_reset == 0);
    }
  }
}
