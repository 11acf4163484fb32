// SPDX-License-Identifier: MIT
#pragma once
/// @file robust/fit.hpp
/// Offline: the robust method's cluster distances from a recording with motion, by least squares
/// (`gyrogonio fit-chain`). The only header of the library that needs <Eigen/Dense>; no real-time
/// header includes it.

#include "gyrogonio/butterworth.hpp"
#include "gyrogonio/robust/params.hpp"
#include "gyrogonio/sample.hpp"
#include "gyrogonio/tilt.hpp"
#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace gyrogonio {

/// One recorded sample for fit_chain_geometry(): the clusters' readings and the tilts (from a first
/// pass of the estimator, or a reference), degrees.
struct ChainFitSample {
  double t_s;
  double thigh_ax_g, thigh_ay_g, thigh_gz_dps;
  double shank_ax_g, shank_ay_g, shank_gz_dps;
  double thigh_tilt_deg, shank_tilt_deg;
  double thigh_null_dps{0.0}, shank_null_dps{0.0};
};

/// What fit_chain() found: the geometry, which of its distances were fitted (the rest are kept
/// from the start geometry) and how many samples, and how many of them with each segment moving.
struct ChainFit {
  ChainGeometry geometry;
  bool thigh_length{false}, thigh_cluster{false}, thigh_offset{false};
  bool shank_length{false}, shank_cluster{false}, shank_offset{false};
  std::size_t samples{0}, thigh_moving{0}, shank_moving{0};
  double thigh_moving_s{0.0}, shank_moving_s{0.0};  ///< time with each segment above 20 °/s, s
};

/// Low-pass cut-off of fit_chain()'s equations: every regressor column and the residual are
/// filtered alike (zero phase, 4th order), at a frequency fixed in hertz, so that the angular
/// acceleration's noise and with it the fit do not depend on the sample rate. 10 Hz keeps
/// walking's and sit-to-stand's content (under 5 Hz) and removes most of the differentiated
/// gyro noise. Default 10 Hz.
inline constexpr double kChainFitLowpassHz = 10.0;

/// Least-squares estimate of the cluster distances from a recording with motion: the residual
/// specific force (measured − gravity at the given tilt) is linear in the distances, with the
/// rates, angular accelerations (central differences) and knee angle as regressors. The
/// regressors and the residual are low-passed with the same zero-phase filter at `lowpass_hz`
/// before the solve: the distances are constant, so a linear filter applied to both sides of the
/// equation keeps it exact, while the noise of the differentiated gyro, which would otherwise
/// bias the fit towards zero (errors in the regressors; its variance grows with the square of
/// the sample rate: a thigh length of 0.21 m for 0.45 m at 1 kHz), is confined to the pass band
/// whatever the rate. `lowpass_hz` at or above half the sample rate (1 / median step) filters
/// nothing. Contiguous runs of usable samples are filtered separately. Only the
/// combinations the model can see are fitted (e.g. for kHipFixed the hip-to-cluster distance
/// L_t − d_t, the thigh length and the knee-to-shank-cluster distance L_s − d_s); the rest are
/// kept from `start`. A segment that does not move (less than 1 s above 20 °/s) leaves
/// its own distances at `start` (seated swinging fits the shank's, sit-to-stand the thigh's).
/// Samples with a non-finite value or a rate above `max_rate_dps` are skipped.
/// Throws std::invalid_argument when the model is kNone or the motion excites no term.
inline ChainFit fit_chain(ChainModel model, std::span<const ChainFitSample> x, const ChainGeometry& start = {},
                          double max_rate_dps = std::numeric_limits<double>::infinity(),
                          double lowpass_hz = kChainFitLowpassHz) {
  if (model == ChainModel::kNone) throw std::invalid_argument("fit_chain_geometry: model none has no distances");
  // Unknowns: hip/own model   q = [r_t = L_t − d_t, e_t, L_t, r_s = L_s − d_s, e_s]
  //           ankle model     q = [d_t, e_t, L_s, d_s, e_s]
  Eigen::Matrix<double, 5, 5> ata = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Matrix<double, 5, 1> atb = Eigen::Matrix<double, 5, 1>::Zero();
  std::size_t used = 0, moving_t = 0, moving_s = 0;
  constexpr double kMovingRps = 0.35;  // 20 °/s: well above gyro noise
  constexpr double kMinMovingS = 1.0;  // a time, not a count of samples: the same rule at any rate
  double moving_t_s = 0.0, moving_s_s = 0.0;
  // One row per usable sample: the 4×5 regressors A (row-major) and the residual r, 24 values.
  using Row = std::array<double, 24>;
  std::vector<Row> rows;
  std::vector<std::size_t> at_index;  // which sample each row belongs to (runs: consecutive indices)
  rows.reserve(x.size());
  at_index.reserve(x.size());
  for (std::size_t i = 1; i + 1 < x.size(); ++i) {
    const auto& a = x[i - 1];
    const auto& b = x[i];
    const auto& c = x[i + 1];
    const double span = c.t_s - a.t_s;
    const double vals[] = {b.thigh_ax_g, b.thigh_ay_g, b.shank_ax_g, b.shank_ay_g, b.thigh_tilt_deg, b.shank_tilt_deg,
                           a.thigh_gz_dps, b.thigh_gz_dps, c.thigh_gz_dps, a.shank_gz_dps, b.shank_gz_dps,
                           c.shank_gz_dps, span};
    bool ok = span > 0.0;
    for (double v : vals) ok = ok && std::isfinite(v);
    if (!ok) continue;
    if (std::abs(b.thigh_gz_dps) > max_rate_dps || std::abs(b.shank_gz_dps) > max_rate_dps ||
        std::abs(a.thigh_gz_dps) > max_rate_dps || std::abs(c.thigh_gz_dps) > max_rate_dps ||
        std::abs(a.shank_gz_dps) > max_rate_dps || std::abs(c.shank_gz_dps) > max_rate_dps) {
      continue;
    }
    const double wt = (b.thigh_gz_dps - b.thigh_null_dps) * kRadPerDeg, ws = (b.shank_gz_dps - b.shank_null_dps) * kRadPerDeg;
    const double at = (c.thigh_gz_dps - a.thigh_gz_dps) * kRadPerDeg / span;
    const double as = (c.shank_gz_dps - a.shank_gz_dps) * kRadPerDeg / span;
    const double tt = b.thigh_tilt_deg * kRadPerDeg, ts = b.shank_tilt_deg * kRadPerDeg, kd = ts - tt;
    const double sd = std::sin(kd), cd = std::cos(kd);
    // residuals in m/s²
    const double g = kStandardGravity_mps2;
    const double rtx = (b.thigh_ax_g - std::cos(tt)) * g, rty = (b.thigh_ay_g + std::sin(tt)) * g;
    const double rsx = (b.shank_ax_g - std::cos(ts)) * g, rsy = (b.shank_ay_g + std::sin(ts)) * g;
    Eigen::Matrix<double, 4, 5> A = Eigen::Matrix<double, 4, 5>::Zero();
    if (model == ChainModel::kAnkleFixed) {
      A.row(0) << -wt * wt, -at, -as * sd - ws * ws * cd, 0, 0;
      A.row(1) << at, -wt * wt, as * cd - ws * ws * sd, 0, 0;
      A.row(2) << 0, 0, 0, -ws * ws, -as;
      A.row(3) << 0, 0, 0, as, -ws * ws;
    } else {
      const double kt = 1.0;
      A.row(0) << wt * wt, -at, 0, 0, 0;
      A.row(1) << -at, -wt * wt, 0, 0, 0;
      A.row(2) << 0, 0, -kt * (at * sd - wt * wt * cd), ws * ws, -as;
      A.row(3) << 0, 0, -kt * (at * cd + wt * wt * sd), -as, -ws * ws;
    }
    if (std::abs(wt) > kMovingRps) {
      ++moving_t;
      moving_t_s += 0.5 * span;
    }
    if (std::abs(ws) > kMovingRps) {
      ++moving_s;
      moving_s_s += 0.5 * span;
    }
    Row row;
    for (int rr = 0; rr < 4; ++rr) {
      for (int cc = 0; cc < 5; ++cc) row[static_cast<std::size_t>(rr * 5 + cc)] = A(rr, cc);
    }
    row[20] = rtx;
    row[21] = rty;
    row[22] = rsx;
    row[23] = rsy;
    rows.push_back(row);
    at_index.push_back(i);
    ++used;
  }
  // The filter, at the recording's nominal rate.
  Sos sos;
  {
    std::vector<double> dt;
    dt.reserve(x.size());
    for (std::size_t i = 1; i < x.size(); ++i) {
      const double d = x[i].t_s - x[i - 1].t_s;
      if (std::isfinite(d) && d > 0.0) dt.push_back(d);
    }
    if (!dt.empty() && lowpass_hz > 0.0) {
      std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
      const double rate = 1.0 / dt[dt.size() / 2];
      if (std::isfinite(rate) && lowpass_hz < 0.5 * rate) sos = butterworth_lowpass(4, lowpass_hz, rate);
    }
  }
  std::vector<double> col;
  for (std::size_t b = 0; b < rows.size();) {
    std::size_t e = b + 1;
    while (e < rows.size() && at_index[e] == at_index[e - 1] + 1) ++e;
    if (sos.n_sections > 0) {
      for (std::size_t c = 0; c < 24; ++c) {
        col.resize(e - b);
        for (std::size_t k = b; k < e; ++k) col[k - b] = rows[k][c];
        const std::vector<double> f = sosfiltfilt(sos, col);
        for (std::size_t k = b; k < e; ++k) rows[k][c] = f[k - b];
      }
    }
    for (std::size_t k = b; k < e; ++k) {
      Eigen::Matrix<double, 4, 5> A;
      for (int rr = 0; rr < 4; ++rr) {
        for (int cc = 0; cc < 5; ++cc) A(rr, cc) = rows[k][static_cast<std::size_t>(rr * 5 + cc)];
      }
      const Eigen::Vector4d r(rows[k][20], rows[k][21], rows[k][22], rows[k][23]);
      ata.noalias() += A.transpose() * A;
      atb.noalias() += A.transpose() * r;
    }
    b = e;
  }
  // Which unknowns the motion excites: a segment's own distances need it to turn; the distance
  // that carries the other joint's acceleration (hip model: L_t; ankle model: L_s) needs the
  // segment it belongs to. Hip: [r_t e_t L_t | r_s e_s]; ankle: [d_t e_t | L_s d_s e_s].
  // 1e-9 s: a hundred steps of 0.01 s add up to a hair under 1 s.
  const bool mt = moving_t_s >= kMinMovingS - 1e-9, ms = moving_s_s >= kMinMovingS - 1e-9;
  const bool ankle = model == ChainModel::kAnkleFixed;
  const bool on[5] = {mt, mt, ankle ? ms : mt, ms, ms};
  Eigen::Matrix<double, 5, 1> q0;  // the start geometry in the unknowns' terms
  if (ankle) {
    q0 << start.thigh_cluster_m, start.thigh_offset_m, start.shank_length_m, start.shank_cluster_m, start.shank_offset_m;
  } else {
    q0 << start.thigh_length_m - start.thigh_cluster_m, start.thigh_offset_m, start.thigh_length_m,
        start.shank_length_m - start.shank_cluster_m, start.shank_offset_m;
  }
  int idx[5];
  int k = 0;
  for (int i = 0; i < 5; ++i) {
    if (on[i]) idx[k++] = i;
  }
  auto refuse = [&] {
    throw std::invalid_argument("fit_chain_geometry: the recording does not excite the chain (" +
                                std::to_string(used) + " usable samples, " + std::to_string(moving_t) + " with the thigh and " +
                                std::to_string(moving_s) + " with the shank above 20 deg/s; at least 1 s of "
                                "motion of one of them is needed)");
  };
  if (used < 10 || k == 0) refuse();
  // Solve for the excited unknowns with the others held at q0: A_ee q_e = b_e − A_ef q0_f.
  Eigen::MatrixXd a(k, k);
  Eigen::VectorXd b(k);
  for (int r = 0; r < k; ++r) {
    b(r) = atb(idx[r]);
    for (int c = 0; c < 5; ++c) {
      if (!on[c]) b(r) -= ata(idx[r], c) * q0(c);
    }
    for (int c = 0; c < k; ++c) a(r, c) = ata(idx[r], idx[c]);
  }
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(a);
  const double trace = a.trace();
  if (!(trace > 0.0) || ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-9 * trace)) refuse();
  const Eigen::VectorXd qe = ldlt.solve(b);
  Eigen::Matrix<double, 5, 1> q = q0;
  for (int r = 0; r < k; ++r) q(idx[r]) = qe(r);
  ChainFit fit;
  fit.samples = used;
  fit.thigh_moving = moving_t;
  fit.shank_moving = moving_s;
  fit.thigh_moving_s = moving_t_s;
  fit.shank_moving_s = moving_s_s;
  ChainGeometry& out = fit.geometry;
  out = start;
  if (ankle) {
    fit.thigh_cluster = on[0];
    fit.thigh_offset = on[1];
    fit.shank_length = on[2];
    fit.shank_cluster = on[3];
    fit.shank_offset = on[4];
    out.thigh_cluster_m = q(0);
    out.thigh_offset_m = q(1);
    out.shank_length_m = q(2);
    out.shank_cluster_m = q(3);
    out.shank_offset_m = q(4);
  } else {
    fit.thigh_length = on[2];
    fit.thigh_cluster = on[0];  // L_t − r_t: both need the thigh to turn
    fit.thigh_offset = on[1];
    fit.shank_cluster = on[3];
    fit.shank_offset = on[4];
    out.thigh_length_m = q(2);
    out.thigh_cluster_m = out.thigh_length_m - q(0);
    out.thigh_offset_m = q(1);
    out.shank_cluster_m = out.shank_length_m - q(3);
    out.shank_offset_m = q(4);
  }
  return fit;
}

/// fit_chain()'s geometry alone.
inline ChainGeometry fit_chain_geometry(ChainModel model, std::span<const ChainFitSample> x,
                                        const ChainGeometry& start = {},
                                        double max_rate_dps = std::numeric_limits<double>::infinity(),
                                        double lowpass_hz = kChainFitLowpassHz) {
  return fit_chain(model, x, start, max_rate_dps, lowpass_hz).geometry;
}

}  // namespace gyrogonio
