// SPDX-License-Identifier: MIT
#pragma once
/// @file methods.hpp
/// Every method, chosen at run time: AnyKneeEstimator, a std::variant over the estimators of the
/// method table (method_table.hpp: methods A–F of Williamson & Andrews 2001, `acc`, `robust`),
/// chosen once, outside the sample loop. The paper's methods alone, without `robust`, are in
/// method_table.hpp.

#include "gyrogonio/knee.hpp"
#include "gyrogonio/method_table.hpp"
#include "gyrogonio/robust.hpp"

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <utility>
#include <variant>

namespace gyrogonio {

namespace detail {
template <class Scalar, std::size_t... I>
std::variant<MethodEstimator<kEveryMethod[I], Scalar>...> any_knee_variant(std::index_sequence<I...>);
template <class Scalar, std::size_t... I>
std::variant<typename MethodEstimator<kEveryMethod[I], Scalar>::State...> any_state_variant(std::index_sequence<I...>);
}  // namespace detail

/// Any method, chosen at run time. update() dispatches through std::visit on a variant that never
/// changes alternative, which the branch predictor learns after one sample.
template <class Scalar>
class AnyKneeEstimator {
 public:
  /// One alternative per row of the method table, in its order.
  using Variant = decltype(detail::any_knee_variant<Scalar>(std::make_index_sequence<kEveryMethod.size()>{}));

  /// `robust` reads `robust` (and from `p` the ranges, gaps and velocity low-pass); `acc` reads `acc`.
  AnyKneeEstimator(Method m, const KneeParams& p, double sample_rate_hz, const AccelOnlyParams& acc = {},
                   const RobustParams& robust = {})
      : method_(m), v_(make(m, p, sample_rate_hz, acc, robust)) {}

  KneeOutput<Scalar> update(double t_s, const ClusterSample<Scalar>& thigh, const ClusterSample<Scalar>& shank) noexcept {
    return std::visit([&](auto& e) noexcept { return e.update(t_s, thigh, shank); }, v_);
  }
  /// The same, on one KneeSample (sample.hpp): a CSV row, a paired LCM message.
  KneeOutput<Scalar> update(const KneeSample<Scalar>& s) noexcept { return update(s.t_s, s.thigh, s.shank); }
  void reset() noexcept {
    std::visit([](auto& e) noexcept { e.reset(); }, v_);
  }
  /// The state of the method in use: one alternative per row of the method table, in its order
  /// (the alternative's index is the method's position in kEveryMethod).
  using State = decltype(detail::any_state_variant<Scalar>(std::make_index_sequence<kEveryMethod.size()>{}));
  State get_state() const { return get_state(std::make_index_sequence<kEveryMethod.size()>{}); }
  /// Throws std::invalid_argument when `s` is another method's state (or its windows differ).
  void set_state(const State& s) {
    if (s.index() != v_.index()) throw std::invalid_argument("the state is another method's");
    set_state(s, std::make_index_sequence<kEveryMethod.size()>{});
  }
  Method method() const noexcept { return method_; }
  const Variant& variant() const noexcept { return v_; }
  Variant& variant() noexcept { return v_; }

 private:
  static Variant make(Method m, const KneeParams& p, double rate, const AccelOnlyParams& acc,
                      const RobustParams& robust) {
    std::optional<Variant> v;
    visit_method(m, [&](auto tag) {
      using Row = MethodRow<decltype(tag)::value>;
      v.emplace(std::in_place_type<MethodEstimator<decltype(tag)::value, Scalar>>,
                Row::template make<Scalar>(p, rate, acc, robust));
    });
    if (!v) throw std::invalid_argument("unknown method");
    return std::move(*v);
  }
  template <std::size_t... I>
  State get_state(std::index_sequence<I...>) const {
    std::optional<State> r;
    (void)((v_.index() == I ? (r.emplace(std::in_place_index<I>, std::get<I>(v_).get_state()), true) : false) || ...);
    return std::move(*r);
  }
  template <std::size_t... I>
  void set_state(const State& s, std::index_sequence<I...>) {
    (void)((v_.index() == I ? (std::get<I>(v_).set_state(std::get<I>(s)), true) : false) || ...);
  }
  Method method_;
  Variant v_;
};

}  // namespace gyrogonio
