#pragma once
/// @file methods.hpp
/// Methods A–F of Williamson & Andrews 2001 (section 3.2) as named compile-time compositions, and
/// a runtime choice among them (a std::variant chosen once, outside the sample loop).
///
/// | method | null                         | integrator reset |
/// |--------|------------------------------|------------------|
/// | A      | previous day                 | none             |
/// | B      | start of trial (eq. 3)       | none             |
/// | C      | auto (eqs. 6–7)              | none             |
/// | D      | previous day                 | auto (eqs. 8–9)  |
/// | E      | start of trial               | auto             |
/// | F      | auto                         | auto             |
///
/// Beside them: `acc` (the accelerometers alone, the paper's comparison) and `robust` (robust.hpp,
/// not in the paper).

#include "gyrogonio/knee.hpp"
#include "gyrogonio/nuller.hpp"
#include "gyrogonio/resetter.hpp"
#include "gyrogonio/robust.hpp"

#include <array>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>

namespace gyrogonio {

template <class S> using MethodA = KneeEstimator<S, PreviousDayNuller, NoResetter>;
template <class S> using MethodB = KneeEstimator<S, StartOfTrialNuller, NoResetter>;
template <class S> using MethodC = KneeEstimator<S, AutoNuller, NoResetter>;
template <class S> using MethodD = KneeEstimator<S, PreviousDayNuller, AutoResetter>;
template <class S> using MethodE = KneeEstimator<S, StartOfTrialNuller, AutoResetter>;
template <class S> using MethodF = KneeEstimator<S, AutoNuller, AutoResetter>;

enum class Method { A, B, C, D, E, F, Acc, Robust };

/// The paper's methods and its accelerometer-only comparison (the rows of its tables).
inline constexpr std::array<Method, 7> kAllMethods{Method::A, Method::B, Method::C, Method::D,
                                                   Method::E, Method::F, Method::Acc};
/// Every method parse_method() accepts: kAllMethods and Robust.
inline constexpr std::array<Method, 8> kEveryMethod{Method::A, Method::B, Method::C, Method::D,
                                                    Method::E, Method::F, Method::Acc, Method::Robust};

inline constexpr std::string_view method_name(Method m) noexcept {
  switch (m) {
    case Method::A: return "A";
    case Method::B: return "B";
    case Method::C: return "C";
    case Method::D: return "D";
    case Method::E: return "E";
    case Method::F: return "F";
    case Method::Acc: return "acc";
    case Method::Robust: return "robust";
  }
  return "?";
}

/// "A".."F", "acc" or "robust" (any case); throws std::invalid_argument listing the choices.
inline Method parse_method(std::string_view s) {
  for (Method m : kEveryMethod) {
    const std::string_view n = method_name(m);
    if (s.size() == n.size()) {
      bool eq = true;
      for (std::size_t i = 0; i < n.size(); ++i) {
        const char a = s[i] >= 'a' && s[i] <= 'z' ? static_cast<char>(s[i] - 'a' + 'A') : s[i];
        const char b = n[i] >= 'a' && n[i] <= 'z' ? static_cast<char>(n[i] - 'a' + 'A') : n[i];
        eq = eq && a == b;
      }
      if (eq) return m;
    }
  }
  throw std::invalid_argument("unknown method '" + std::string(s) + "': expected one of A, B, C, D, E, F, acc, robust");
}

/// Any method, chosen at run time. update() dispatches through std::visit on a variant that never
/// changes alternative, which the branch predictor learns after one sample.
template <class Scalar>
class AnyKneeEstimator {
 public:
  using Variant = std::variant<MethodA<Scalar>, MethodB<Scalar>, MethodC<Scalar>, MethodD<Scalar>,
                               MethodE<Scalar>, MethodF<Scalar>, AccelOnlyKneeEstimator<Scalar>,
                               RobustKneeEstimator<Scalar>>;

  /// `robust` reads `robust` (and from `p` the ranges, gaps and velocity low-pass); `acc` reads `acc`.
  AnyKneeEstimator(Method m, const KneeParams& p, double sample_rate_hz, const AccelOnlyParams& acc = {},
                   const RobustParams& robust = {})
      : method_(m), v_(make(m, p, sample_rate_hz, acc, robust)) {}

  KneeOutput<Scalar> update(double t_s, const ClusterSample<Scalar>& thigh, const ClusterSample<Scalar>& shank) noexcept {
    return std::visit([&](auto& e) noexcept { return e.update(t_s, thigh, shank); }, v_);
  }
  void reset() noexcept {
    std::visit([](auto& e) noexcept { e.reset(); }, v_);
  }
  Method method() const noexcept { return method_; }
  const Variant& variant() const noexcept { return v_; }
  Variant& variant() noexcept { return v_; }

 private:
  static Variant make(Method m, const KneeParams& p, double rate, const AccelOnlyParams& acc,
                      const RobustParams& robust) {
    switch (m) {
      case Method::A: return Variant{std::in_place_index<0>, p, rate};
      case Method::B: return Variant{std::in_place_index<1>, p, rate};
      case Method::C: return Variant{std::in_place_index<2>, p, rate};
      case Method::D: return Variant{std::in_place_index<3>, p, rate};
      case Method::E: return Variant{std::in_place_index<4>, p, rate};
      case Method::F: return Variant{std::in_place_index<5>, p, rate};
      case Method::Acc: return Variant{std::in_place_index<6>, acc, rate, p};
      case Method::Robust: return Variant{std::in_place_index<7>, p, rate, robust};
    }
    throw std::invalid_argument("unknown method");
  }
  Method method_;
  Variant v_;
};

}  // namespace gyrogonio
