// SPDX-License-Identifier: MIT
// Uses the installed headers beyond the estimator: design, offline filtering, evaluation.
#include <gyrogonio/butterworth.hpp>
#include <gyrogonio/eval.hpp>
#include <gyrogonio/gyrogonio.hpp>
#include <gyrogonio/version.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

static_assert(GYROGONIO_VERSION == GYROGONIO_VERSION_MAJOR * 10000 + GYROGONIO_VERSION_MINOR * 100 + GYROGONIO_VERSION_PATCH);

int main() {
  std::printf("gyrogonio %s\n", gyrogonio::kVersionString);
  const auto sos = gyrogonio::butterworth_lowpass(4, 2.5, 100.0);
  std::vector<double> x(200, 1.0);
  const auto y = gyrogonio::sosfiltfilt(sos, x);
  const double rms = gyrogonio::rms_difference(x, y);
  std::printf("group_delay_samples=%.3f rms=%.3g\n", gyrogonio::group_delay_samples(sos), rms);
  return (std::abs(gyrogonio::group_delay_samples(sos) - 16.6) < 0.01 && rms < 1e-9) ? 0 : 1;
}
