// SPDX-License-Identifier: MIT
#pragma once
/// @file eval.hpp
/// Offline evaluation as in Williamson & Andrews 2001, from series in memory to the figures of its
/// tables. None of it runs in the real-time path, so it allocates freely.
///  - eval/stats.hpp: RMS, mean (SD), paired t-tests, Holm, the reference processing (section 3.1),
///    the causal low-pass and the high-frequency residual of Table 5.
///  - eval/trial.hpp: one trial's (or many trials', in lock-step) RMS differences of every method,
///    the accelerometer and the goniometer (Tables 1–4, a trial's row), with typed parameters.
///  - eval/summary.hpp: across trials, the rows in order, each column's best and t-tests.
///  - eval/noise.hpp: one trial's residuals of Table 5.
#include "gyrogonio/eval/noise.hpp"
#include "gyrogonio/eval/stats.hpp"
#include "gyrogonio/eval/summary.hpp"
#include "gyrogonio/eval/trial.hpp"
