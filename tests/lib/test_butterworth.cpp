// SPDX-License-Identifier: MIT
// Butterworth design, SosFilter, sosfilt/sosfiltfilt against scipy (tests/golden/gen_golden.py)
// and against analytic properties.
#include <gyrogonio/butterworth.hpp>

#include <catch2/catch_template_test_macros.hpp>
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <random>
#include <span>
#include <vector>

#include "../golden/golden_vectors.hpp"

// Every member of the class template must compile.
template class gyrogonio::SosFilter<float>;
template class gyrogonio::SosFilter<double>;

namespace {

using gyrogonio::Biquad;
using gyrogonio::Sos;
using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

std::complex<double> response(const Sos& sos, double f_hz, double fs_hz) {
  const std::complex<double> zi = std::polar(1.0, -2.0 * std::numbers::pi * f_hz / fs_hz);  // z^-1
  std::complex<double> h{1.0, 0.0};
  for (int i = 0; i < sos.n_sections; ++i) {
    const Biquad& s = sos.sections[static_cast<std::size_t>(i)];
    h *= (s.b0 + zi * (s.b1 + zi * s.b2)) / (1.0 + zi * (s.a1 + zi * s.a2));
  }
  return h;
}

Sos design(int order, bool highpass, double fc, double fs) {
  return highpass ? gyrogonio::butterworth_highpass(order, fc, fs) : gyrogonio::butterworth_lowpass(order, fc, fs);
}

Sos from_scipy(const double (&rows)[4][6], int n) {
  Sos s;
  s.n_sections = n;
  for (int i = 0; i < n; ++i) {
    const auto& r = rows[i];
    REQUIRE(r[3] == 1.0);
    s.sections[static_cast<std::size_t>(i)] = Biquad{r[0], r[1], r[2], r[4], r[5]};
  }
  return s;
}

double max_abs(std::span<const double> x) {
  double m = 0.0;
  for (double v : x) m = std::max(m, std::abs(v));
  return m;
}

double max_dev(std::span<const double> a, std::span<const double> b) {
  REQUIRE(a.size() == b.size());
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

const std::span<const double> kSignal{golden::kSignal};

}  // namespace

TEST_CASE("Butterworth design agrees with scipy.signal.butter", "[butterworth][golden]") {
  // One SECTION per property, each looping over every golden design (a SECTION
  // inside the loop would run for the first design only).
  SECTION("section count") {
    for (const auto& g : golden::kDesigns) {
      CAPTURE(g.order, g.highpass, g.cutoff_hz, g.sample_rate_hz);
      const Sos sos = design(g.order, g.highpass, g.cutoff_hz, g.sample_rate_hz);
      CHECK(sos.n_sections == g.n_sections);
      CHECK(sos.n_sections == (g.order + 1) / 2);
    }
  }
  SECTION("frequency response") {
    for (const auto& g : golden::kDesigns) {
      CAPTURE(g.order, g.highpass, g.cutoff_hz, g.sample_rate_hz);
      const Sos sos = design(g.order, g.highpass, g.cutoff_hz, g.sample_rate_hz);
      for (int k = 0; k < 5; ++k) {
        CAPTURE(g.freq_hz[k]);
        const auto h = response(sos, g.freq_hz[k], g.sample_rate_hz);
        CHECK_THAT(h.real(), WithinAbs(g.h_re[k], 1e-10));
        CHECK_THAT(h.imag(), WithinAbs(g.h_im[k], 1e-10));
      }
    }
  }
  SECTION("sections, after sorting, have scipy's poles and zeros") {
    // scipy keeps the whole gain in section 0; gyrogonio spreads it, so
    // compare denominators sorted, numerators normalised, and the total gain.
    for (const auto& g : golden::kDesigns) {
      CAPTURE(g.order, g.highpass, g.cutoff_hz, g.sample_rate_hz);
      const Sos sos = design(g.order, g.highpass, g.cutoff_hz, g.sample_rate_hz);
      REQUIRE(sos.n_sections == g.n_sections);
      std::vector<std::pair<double, double>> ours, theirs;
      double gain_ours = 1.0, gain_theirs = 1.0;
      for (int i = 0; i < g.n_sections; ++i) {
        const Biquad& s = sos.sections[static_cast<std::size_t>(i)];
        ours.emplace_back(s.a2, s.a1);
        theirs.emplace_back(g.sos[i][5], g.sos[i][4]);
        gain_ours *= s.b0;
        gain_theirs *= g.sos[i][0];
        const bool first_order = s.a2 == 0.0;
        CHECK(s.b2 == (first_order ? 0.0 : s.b0));
        CHECK_THAT(s.b1 / s.b0, WithinAbs((first_order ? 1.0 : 2.0) * (g.highpass ? -1.0 : 1.0), 1e-14));
      }
      std::sort(ours.begin(), ours.end());
      std::sort(theirs.begin(), theirs.end());
      for (std::size_t i = 0; i < ours.size(); ++i) {
        CHECK_THAT(ours[i].first, WithinAbs(theirs[i].first, 1e-12));
        CHECK_THAT(ours[i].second, WithinAbs(theirs[i].second, 1e-12));
      }
      CHECK_THAT(gain_ours, WithinRel(gain_theirs, 1e-10));
    }
  }
  SECTION("section order follows scipy's zpk2sos (least damped pair last)") {
    for (const auto& g : golden::kDesigns) {
      CAPTURE(g.order, g.highpass, g.cutoff_hz, g.sample_rate_hz);
      const Sos sos = design(g.order, g.highpass, g.cutoff_hz, g.sample_rate_hz);
      REQUIRE(sos.n_sections == g.n_sections);
      for (int i = 0; i < g.n_sections; ++i) {
        const Biquad& s = sos.sections[static_cast<std::size_t>(i)];
        CHECK_THAT(s.a2, WithinAbs(g.sos[i][5], 1e-12));
        CHECK_THAT(s.a1, WithinAbs(g.sos[i][4], 1e-12));
      }
    }
  }
  SECTION("low-frequency group delay") {
    for (const auto& g : golden::kDesigns) {
      CAPTURE(g.order, g.highpass, g.cutoff_hz, g.sample_rate_hz);
      const Sos sos = design(g.order, g.highpass, g.cutoff_hz, g.sample_rate_hz);
      CHECK_THAT(gyrogonio::group_delay_samples(sos), WithinRel(g.group_delay, 1e-9));
    }
  }
  SECTION("unit passband gain and -3 dB at the cutoff") {
    for (const auto& g : golden::kDesigns) {
      CAPTURE(g.order, g.highpass, g.cutoff_hz, g.sample_rate_hz);
      const Sos sos = design(g.order, g.highpass, g.cutoff_hz, g.sample_rate_hz);
      const double pass = g.highpass ? 0.5 * g.sample_rate_hz : 0.0;
      CHECK_THAT(std::abs(response(sos, pass, g.sample_rate_hz)), WithinAbs(1.0, 1e-14));
      // Passband gain is exact by construction; the -3 dB point carries the
      // coefficient rounding, ~1e-12 for poles this close to z = 1 (3 Hz at 1 kHz).
      CHECK_THAT(std::norm(response(sos, g.cutoff_hz, g.sample_rate_hz)), WithinAbs(0.5, 1e-11));
      if (g.highpass)
        CHECK(std::abs(sos.dc_gain()) < 1e-14);
      else
        CHECK_THAT(sos.dc_gain(), WithinAbs(1.0, 1e-14));
    }
  }
}

TEST_CASE("The paper's accelerometer filter: 4th order, 2.5 Hz at 100 Hz, gd = 16", "[butterworth]") {
  const Sos sos = gyrogonio::butterworth_lowpass(4, 2.5, 100.0);
  const double gd = gyrogonio::group_delay_samples(sos);
  CHECK_THAT(gd, WithinAbs(16.6, 0.01));
  CHECK(static_cast<int>(gd) == 16);  // Williamson & Andrews truncate to gd = 16
}

TEST_CASE("Offline filtering agrees with scipy on scipy's own sections", "[butterworth][golden]") {
  const auto each = [](auto&& check) {
    for (const auto& g : golden::kFilterCases) {
      CAPTURE(g.order, g.highpass, g.cutoff_hz);
      check(g, from_scipy(g.sos, g.n_sections), max_abs(std::span<const double>(g.sosfilt)));
    }
  };
  SECTION("sosfilt_zi") {
    each([](const auto& g, const Sos& sos, double) {
      const auto zi = gyrogonio::sosfilt_zi(sos);
      for (int i = 0; i < g.n_sections; ++i)
        for (int j = 0; j < 2; ++j)
          CHECK_THAT(zi[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)],
                     WithinAbs(g.zi[i][j], 1e-12 * std::max(1.0, std::abs(g.zi[i][j]))));
    });
  }
  SECTION("default pad length") {
    each([](const auto& g, const Sos& sos, double) { CHECK(gyrogonio::sosfiltfilt_default_padlen(sos) == g.padlen); });
  }
  SECTION("sosfilt from zero") {
    each([](const auto& g, const Sos& sos, double scale) {
      CHECK(max_dev(gyrogonio::sosfilt(sos, kSignal), g.sosfilt) <= 1e-12 * scale);
    });
  }
  SECTION("sosfilt from steady state") {
    each([](const auto& g, const Sos& sos, double scale) {
      CHECK(max_dev(gyrogonio::sosfilt(sos, kSignal, kSignal[0]), g.sosfilt_ss) <= 1e-12 * scale);
    });
  }
  SECTION("sosfiltfilt") {
    each([](const auto& g, const Sos& sos, double scale) {
      CHECK(max_dev(gyrogonio::sosfiltfilt(sos, kSignal), g.sosfiltfilt) <= 1e-12 * scale);
    });
  }
}

TEST_CASE("Offline filtering with gyrogonio's own design agrees with scipy", "[butterworth][golden]") {
  for (const auto& g : golden::kFilterCases) {
    CAPTURE(g.order, g.highpass, g.cutoff_hz);
    const Sos sos = design(g.order, g.highpass, g.cutoff_hz, g.sample_rate_hz);
    const double scale = max_abs(std::span<const double>(g.sosfilt));
    CHECK(gyrogonio::sosfiltfilt_default_padlen(sos) == g.padlen);
    CHECK(max_dev(gyrogonio::sosfilt(sos, kSignal), g.sosfilt) <= 1e-10 * scale);
    CHECK(max_dev(gyrogonio::sosfilt(sos, kSignal, kSignal[0]), g.sosfilt_ss) <= 1e-10 * scale);
    CHECK(max_dev(gyrogonio::sosfiltfilt(sos, kSignal), g.sosfiltfilt) <= 1e-10 * scale);
  }
}

TEST_CASE("sosfiltfilt on signals shorter than the default pad", "[butterworth][golden]") {
  SECTION("the pad shrinks to n - 1 (scipy with padlen = n - 1)") {
    for (const auto& g : golden::kShortCases) {
      CAPTURE(g.order, g.cutoff_hz, g.n);
      const Sos sos = gyrogonio::butterworth_lowpass(g.order, g.cutoff_hz, g.sample_rate_hz);
      REQUIRE(gyrogonio::sosfiltfilt_default_padlen(sos) >= g.n);
      const auto n = static_cast<std::size_t>(g.n);
      const auto y = gyrogonio::sosfiltfilt(sos, std::span<const double>(g.x, n));
      CHECK(max_dev(y, std::span<const double>(g.y, n)) <= 1e-10 * max_abs(std::span<const double>(g.x, n)));
    }
  }
  SECTION("fewer than two samples come back unchanged") {
    const Sos sos = gyrogonio::butterworth_lowpass(2, 2.5, 100.0);
    CHECK(gyrogonio::sosfiltfilt(sos, std::span<const double>{}).empty());
    const double one[] = {3.25};
    const auto y = gyrogonio::sosfiltfilt(sos, one);
    REQUIRE(y.size() == 1);
    CHECK(y[0] == 3.25);
  }
}

TEMPLATE_TEST_CASE("SosFilter streams like sosfilt", "[butterworth][SosFilter]", float, double) {
  using T = TestType;
  // Relative to the signal's scale: float output rounding (state is double either way).
  const double tol = std::is_same_v<T, float> ? 1e-6 : 1e-13;

  SECTION("update() and reset() are noexcept") {
    gyrogonio::SosFilter<T> f;
    STATIC_REQUIRE(noexcept(f.update(T{1})));
    STATIC_REQUIRE(noexcept(f.reset(T{1})));
  }
  SECTION("default-constructed filter passes samples through") {
    gyrogonio::SosFilter<T> f;
    CHECK(f.update(T(1.5)) == T(1.5));
    CHECK(f.update(T(-2)) == T(-2));
  }
  SECTION("constant input after reset(x0) gives constant output from sample 0") {
    for (int order = 1; order <= 8; ++order) {
      CAPTURE(order);
      gyrogonio::SosFilter<T> lp(gyrogonio::butterworth_lowpass(order, 2.5, 100.0));
      gyrogonio::SosFilter<T> hp(gyrogonio::butterworth_highpass(order, 2.5, 100.0));
      const T x0 = T(37.5);
      lp.reset(x0);
      hp.reset(x0);
      for (int k = 0; k < 200; ++k) {
        CHECK_THAT(static_cast<double>(lp.update(x0)), WithinAbs(37.5, tol * 37.5));
        CHECK_THAT(static_cast<double>(hp.update(x0)), WithinAbs(0.0, tol * 37.5));
      }
    }
  }
  SECTION("from the zero state, DC gain 1 (low-pass) and Nyquist gain 1 (high-pass)") {
    gyrogonio::SosFilter<T> lp(gyrogonio::butterworth_lowpass(4, 10.0, 100.0));
    gyrogonio::SosFilter<T> hp(gyrogonio::butterworth_highpass(4, 10.0, 100.0));
    lp.reset(T(0));
    for (int k = 0; k < 400; ++k) {
      const T ylp = lp.update(T(2));
      const T x = T(k % 2 == 0 ? 2 : -2);  // a sampled Nyquist tone
      const T yhp = hp.update(x);
      if (k >= 300) {  // transients gone: both pass their band unchanged, phase included
        CHECK_THAT(static_cast<double>(ylp), WithinAbs(2.0, 1e-5));
        CHECK_THAT(static_cast<double>(yhp), WithinAbs(static_cast<double>(x), 1e-5));
      }
    }
  }
  SECTION("matches offline sosfilt from steady state") {
    for (const auto& g : golden::kFilterCases) {
      CAPTURE(g.order, g.highpass, g.cutoff_hz);
      const Sos sos = design(g.order, g.highpass, g.cutoff_hz, g.sample_rate_hz);
      gyrogonio::SosFilter<T> f(sos);
      f.reset(static_cast<T>(kSignal[0]));
      std::vector<double> y;
      for (double x : kSignal) y.push_back(static_cast<double>(f.update(static_cast<T>(x))));
      CHECK(max_dev(y, g.sosfilt_ss) <= tol * max_abs(std::span<const double>(g.sosfilt_ss)));
    }
  }
  SECTION("a non-finite sample returns NaN and leaves the state alone") {
    const Sos sos = gyrogonio::butterworth_lowpass(3, 5.0, 100.0);
    gyrogonio::SosFilter<T> a(sos), b(sos);
    a.reset(T(1));
    b.reset(T(1));
    for (int k = 0; k < 50; ++k) {
      const T x = static_cast<T>(kSignal[static_cast<std::size_t>(k)]);
      if (k == 20) {
        CHECK(std::isnan(a.update(std::numeric_limits<T>::quiet_NaN())));
        CHECK(std::isnan(a.update(std::numeric_limits<T>::infinity())));
      }
      CHECK(a.update(x) == b.update(x));
    }
  }
  SECTION("state can be read back and restored") {
    gyrogonio::SosFilter<T> f(gyrogonio::butterworth_lowpass(4, 2.5, 100.0));
    f.reset(T(5));
    for (int k = 0; k < 10; ++k) f.update(static_cast<T>(kSignal[static_cast<std::size_t>(k)]));
    const auto saved = f.state();
    const T next = f.update(T(3));
    f.set_state(saved);
    CHECK(f.update(T(3)) == next);
  }
}

TEST_CASE("Bad design parameters throw, naming the parameter", "[butterworth][validation]") {
  using gyrogonio::butterworth_highpass;
  using gyrogonio::butterworth_lowpass;
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  constexpr double inf = std::numeric_limits<double>::infinity();
  SECTION("order outside 1..8") {
    REQUIRE_THROWS_AS(butterworth_lowpass(0, 2.5, 100.0), std::invalid_argument);
    REQUIRE_THROWS_WITH(butterworth_lowpass(0, 2.5, 100.0), ContainsSubstring("order = 0") && ContainsSubstring("1..8"));
    REQUIRE_THROWS_WITH(butterworth_highpass(9, 2.5, 100.0), ContainsSubstring("order = 9"));
  }
  SECTION("cutoff outside (0, fs/2)") {
    for (double fc : {0.0, -1.0, 50.0, 60.0, nan, inf}) {
      CAPTURE(fc);
      REQUIRE_THROWS_AS(butterworth_lowpass(2, fc, 100.0), std::invalid_argument);
      REQUIRE_THROWS_WITH(butterworth_highpass(2, fc, 100.0), ContainsSubstring("cutoff_hz") && ContainsSubstring("50"));
    }
    REQUIRE_THROWS_WITH(butterworth_lowpass(2, 60.0, 100.0), ContainsSubstring("cutoff_hz = 60"));
  }
  SECTION("sample rate not positive and finite") {
    for (double fs : {0.0, -100.0, nan, inf}) {
      CAPTURE(fs);
      REQUIRE_THROWS_AS(butterworth_lowpass(2, 2.5, fs), std::invalid_argument);
      REQUIRE_THROWS_WITH(butterworth_lowpass(2, 2.5, fs), ContainsSubstring("sample_rate_hz"));
    }
  }
  SECTION("a hand-made Sos with n_sections outside 0..4") {
    Sos bad;
    bad.n_sections = 5;
    const std::vector<double> x{1.0, 2.0, 3.0};
    REQUIRE_THROWS_WITH(gyrogonio::SosFilter<double>(bad), ContainsSubstring("n_sections = 5") && ContainsSubstring("0..4"));
    REQUIRE_THROWS_WITH(gyrogonio::sosfilt(bad, x), ContainsSubstring("n_sections"));
    REQUIRE_THROWS_WITH(gyrogonio::sosfiltfilt(bad, x), ContainsSubstring("n_sections"));
    REQUIRE_THROWS_WITH(gyrogonio::group_delay_samples(bad), ContainsSubstring("n_sections"));
    bad.n_sections = -1;
    REQUIRE_THROWS_WITH(gyrogonio::sosfilt_zi(bad), ContainsSubstring("n_sections = -1"));
    REQUIRE_THROWS_WITH(gyrogonio::sosfiltfilt_default_padlen(bad), ContainsSubstring("n_sections"));
  }
  SECTION("valid extremes do not throw") {
    REQUIRE_NOTHROW(butterworth_lowpass(1, 49.99, 100.0));
    REQUIRE_NOTHROW(butterworth_highpass(8, 0.01, 100.0));
  }
}
