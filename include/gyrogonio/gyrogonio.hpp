#pragma once
/// @file gyrogonio.hpp
/// Include this file to get everything: absolute knee angle and angular velocity from two
/// accelerometer + rate-gyroscope clusters, after R. Williamson and B. J. Andrews, "Detecting
/// absolute human knee angle and angular velocity using accelerometers and rate gyroscopes",
/// Med. Biol. Eng. Comput. 39:1–9, 2001.

#include "gyrogonio/accel_only.hpp"
#include "gyrogonio/butterworth.hpp"
#include "gyrogonio/eval.hpp"
#include "gyrogonio/hinge.hpp"
#include "gyrogonio/inclination.hpp"
#include "gyrogonio/knee.hpp"
#include "gyrogonio/methods.hpp"
#include "gyrogonio/nuller.hpp"
#include "gyrogonio/params.hpp"
#include "gyrogonio/resetter.hpp"
#include "gyrogonio/sample.hpp"
#include "gyrogonio/segment.hpp"
#include "gyrogonio/six_axis_knee.hpp"
#include "gyrogonio/tilt.hpp"
