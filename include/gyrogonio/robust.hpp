// SPDX-License-Identifier: MIT
#pragma once
/// @file robust.hpp
/// `--method robust`: a continuous-correction knee estimator beside the paper's methods A–F.
///
/// Williamson & Andrews 2001 correct the gyro integral by discrete resets toward the low-passed
/// accelerometer tilt (eqs. 8–9) and re-null only when the accelerometer tilt is still (eqs. 6–7).
/// Under sustained motion the low-passed tilt is itself biased (centripetal and tangential terms do
/// not average out in the cluster frame), and the stillness test depends on an absolute threshold
/// that real accelerometer noise exceeds. This estimator keeps the paper's sensors (a 2-axis
/// accelerometer and one rate gyro per segment) and replaces both mechanisms:
///
/// - **Continuous inclination correction.** The specific force is rotated by the gyro-propagated
///   tilt into a near-inertial frame and low-passed there; the tilt is the gyro tilt corrected so
///   that the low-passed vector is vertical. In the inertial frame every acceleration of the cluster
///   averages to zero over any interval that starts and ends at the same velocity, so the low-pass
///   converges to gravity during continuous swinging, where a low-passed tilt angle does not.
///   This is the planar form of the inclination correction of D. Laidig and T. Seel, "VQF: Highly
///   accurate IMU orientation estimation with bias estimation and magnetic disturbance rejection",
///   Information Fusion 91:187–204, 2023 (doi:10.1016/j.inffus.2022.10.014), written from the idea.
/// - **Rest detection** from the gyro and the accelerometer together, over rest_window_s, with
///   thresholds a factor above each sensor's measured noise; at rest the null moves toward the mean
///   gyro minus the accelerometer tilt's slope (so slow postural sway does not bias it).
/// - **A bias bound** relative to the last trusted null (one held through a long rest), and optional
///   slow bias tracking during motion from the drift of the correction itself (the integral path of
///   a PI complementary filter; off by default, see RobustParams::bias_motion_tau_s).
/// - **Chain compensation.** The cluster's own tangential and centripetal acceleration (from its
///   gyro and the gyro's derivative) and the acceleration of its joint (from the other segment's
///   rate, angular acceleration and the current knee angle) are subtracted from the specific force,
///   for a chain whose hip (or ankle) is taken as fixed. fit_chain_geometry() estimates the
///   distances from a recording.
/// - **Saturation.** A gyro at full scale suspends nulling and marks the tilt kUncertain until the
///   correction has re-converged (reconverge_s, with tau_recover_s); the rate above full scale is
///   bridged by a cubic through the slopes on entry and exit (detail::ClipBridge); clipped
///   accelerometer samples are left out of the correction.
/// - **Alignment.** A static pose of stated angles removes each cluster's mounting offset.
///
/// The method in one header per concept: robust/params.hpp (RobustParams), robust/segment.hpp
/// (RobustSegmentEstimator), robust/chain.hpp (the compensation's kinematics), robust/knee.hpp
/// (RobustKneeEstimator). The offline distance fit is robust/fit.hpp, included separately (it needs
/// <Eigen/Dense>; this header and everything it includes is real-time code and does not).

#include "gyrogonio/robust/chain.hpp"
#include "gyrogonio/robust/knee.hpp"
#include "gyrogonio/robust/params.hpp"
#include "gyrogonio/robust/segment.hpp"
