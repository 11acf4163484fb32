// SPDX-License-Identifier: MIT
#pragma once
/// @file method_table.hpp
/// The method table: one row per method, the single place a method is declared. The paper's
/// methods A–F (Williamson & Andrews 2001, section 3.2) are the six compositions of a null source
/// and a reset policy; beside them stand `acc` (the accelerometers alone, the paper's comparison)
/// and `robust` (robust.hpp, not in the paper).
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
/// From the rows come the MethodA…MethodF aliases, MethodEstimator, kEveryMethod and kAllMethods,
/// method_name(), method_info(), parse_method(), method_choices() (every --help list), visit_method()
/// (AnyKneeEstimator's variant in methods.hpp, the batch dispatch in batch.hpp). Adding a method is a
/// row here and its estimator. This header includes only the paper's headers: `robust` is declared,
/// and defined by robust.hpp.

#include "gyrogonio/accel_only.hpp"
#include "gyrogonio/knee.hpp"
#include "gyrogonio/nuller.hpp"
#include "gyrogonio/resetter.hpp"

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

namespace gyrogonio {

struct RobustParams;
template <class Scalar>
class RobustKneeEstimator;

enum class Method { A, B, C, D, E, F, Acc, Robust };

/// What the tables and --help say of a method.
struct MethodInfo {
  Method method;
  std::string_view name;         ///< as typed: "A".."F", "acc", "robust"
  std::string_view label;        ///< row label of the tables: "Method A", "Accel", "Robust"
  std::string_view null_source;  ///< "previous day", "start of trial", "auto", "rest detection", ""
  std::string_view reset;        ///< "no", "auto", "continuous", ""
  std::string_view summary;      ///< one line for --help
  bool paper;                    ///< a row of the paper's tables (A–F and acc)
};

namespace detail {
/// A row of the paper's methods: a null source and a reset policy.
template <Nuller N, Resetter R>
struct PaperRow {
  using nuller = N;
  using resetter = R;
  template <class S>
  using estimator = KneeEstimator<S, N, R>;
  template <class S>
  static estimator<S> make(const KneeParams& p, double rate_hz, const AccelOnlyParams&, const RobustParams&) {
    return estimator<S>(p, rate_hz);
  }
};
}  // namespace detail

/// The rows. `info` is what is printed; `estimator<S>` the type; `make<S>()` builds it from the
/// parameters every method is given.
template <Method M>
struct MethodRow;

template <>
struct MethodRow<Method::A> : detail::PaperRow<PreviousDayNuller, NoResetter> {
  static constexpr MethodInfo info{Method::A, "A", "Method A", "previous day", "no",
                                   "null from a previous day, no reset", true};
};
template <>
struct MethodRow<Method::B> : detail::PaperRow<StartOfTrialNuller, NoResetter> {
  static constexpr MethodInfo info{Method::B, "B", "Method B", "start of trial", "no",
                                   "null from the start of the trial (eq. 3), no reset", true};
};
template <>
struct MethodRow<Method::C> : detail::PaperRow<AutoNuller, NoResetter> {
  static constexpr MethodInfo info{Method::C, "C", "Method C", "auto", "no", "auto-null (eqs. 6-7), no reset", true};
};
template <>
struct MethodRow<Method::D> : detail::PaperRow<PreviousDayNuller, AutoResetter> {
  static constexpr MethodInfo info{Method::D, "D", "Method D", "previous day", "auto",
                                   "null from a previous day, auto-reset (eqs. 8-9)", true};
};
template <>
struct MethodRow<Method::E> : detail::PaperRow<StartOfTrialNuller, AutoResetter> {
  static constexpr MethodInfo info{Method::E, "E", "Method E", "start of trial", "auto",
                                   "null from the start of the trial, auto-reset", true};
};
template <>
struct MethodRow<Method::F> : detail::PaperRow<AutoNuller, AutoResetter> {
  static constexpr MethodInfo info{Method::F, "F", "Method F", "auto", "auto", "auto-null and auto-reset", true};
};
template <>
struct MethodRow<Method::Acc> {
  static constexpr MethodInfo info{Method::Acc, "acc", "Accel", "", "",
                                   "the accelerometers alone (the paper's comparison, Table 2)", true};
  template <class S>
  using estimator = AccelOnlyKneeEstimator<S>;
  template <class S>
  static estimator<S> make(const KneeParams& p, double rate_hz, const AccelOnlyParams& acc, const RobustParams&) {
    return estimator<S>(acc, rate_hz, p);
  }
};
template <>
struct MethodRow<Method::Robust> {
  static constexpr MethodInfo info{Method::Robust, "robust", "Robust", "rest detection", "continuous",
                                   "continuous correction, rest detection, chain compensation (robust.hpp)", false};
  template <class S>
  using estimator = RobustKneeEstimator<S>;
  template <class S, class RP = RobustParams>  // RP: robust.hpp completes the type where this is used
  static estimator<S> make(const KneeParams& p, double rate_hz, const AccelOnlyParams&, const RP& robust) {
    return estimator<S>(p, rate_hz, robust);
  }
};

/// Every method, in the table's order.
inline constexpr std::array<Method, 8> kEveryMethod{Method::A, Method::B, Method::C, Method::D,
                                                    Method::E, Method::F, Method::Acc, Method::Robust};

/// The estimator type of method M.
template <Method M, class S>
using MethodEstimator = typename MethodRow<M>::template estimator<S>;

template <class S> using MethodA = MethodEstimator<Method::A, S>;
template <class S> using MethodB = MethodEstimator<Method::B, S>;
template <class S> using MethodC = MethodEstimator<Method::C, S>;
template <class S> using MethodD = MethodEstimator<Method::D, S>;
template <class S> using MethodE = MethodEstimator<Method::E, S>;
template <class S> using MethodF = MethodEstimator<Method::F, S>;

namespace detail {
template <std::size_t... I>
constexpr std::array<MethodInfo, sizeof...(I)> method_infos(std::index_sequence<I...>) {
  return {MethodRow<kEveryMethod[I]>::info...};
}
inline constexpr std::array<MethodInfo, kEveryMethod.size()> kMethodInfo =
    method_infos(std::make_index_sequence<kEveryMethod.size()>{});
constexpr std::size_t paper_count() {
  std::size_t n = 0;
  for (const MethodInfo& i : kMethodInfo) n += i.paper ? 1 : 0;
  return n;
}
constexpr std::array<Method, paper_count()> paper_methods() {
  std::array<Method, paper_count()> a{};
  std::size_t k = 0;
  for (const MethodInfo& i : kMethodInfo) {
    if (i.paper) a[k++] = i.method;
  }
  return a;
}
template <class F, std::size_t... I>
decltype(auto) visit_method(Method m, F&& f, std::index_sequence<I...>) {
  using R = decltype(f(std::integral_constant<Method, kEveryMethod[0]>{}));
  if constexpr (std::is_void_v<R>) {
    (void)((m == kEveryMethod[I] ? (f(std::integral_constant<Method, kEveryMethod[I]>{}), true) : false) || ...);
  } else {
    std::remove_cvref_t<R> r{};
    (void)((m == kEveryMethod[I] ? (r = f(std::integral_constant<Method, kEveryMethod[I]>{}), true) : false) || ...);
    return r;
  }
}
}  // namespace detail

/// The paper's methods and its accelerometer-only comparison (the rows of its tables).
inline constexpr std::array<Method, detail::paper_count()> kAllMethods = detail::paper_methods();

/// The table's row of `m`.
constexpr const MethodInfo& method_info(Method m) noexcept {
  for (const MethodInfo& i : detail::kMethodInfo) {
    if (i.method == m) return i;
  }
  return detail::kMethodInfo[0];  // unreachable: every enumerator has a row
}

constexpr std::string_view method_name(Method m) noexcept { return method_info(m).name; }

/// Calls f(std::integral_constant<Method, M>{}) for the M equal to `m` and returns what it returns
/// (a default-constructed value for an `m` outside the table, which an enum class cannot hold).
template <class F>
decltype(auto) visit_method(Method m, F&& f) {
  return detail::visit_method(m, std::forward<F>(f), std::make_index_sequence<kEveryMethod.size()>{});
}

/// The methods' names joined by `sep`: "A, B, C, D, E, F, acc, robust" (the --help lists and the
/// message of parse_method). `paper_only` leaves out the methods beyond the paper.
inline std::string method_choices(std::string_view sep = ", ", bool paper_only = false) {
  std::string s;
  for (const MethodInfo& i : detail::kMethodInfo) {
    if (paper_only && !i.paper) continue;
    if (!s.empty()) s.append(sep);
    s.append(i.name);
  }
  return s;
}

/// "A".."F", "acc" or "robust" (any case); throws std::invalid_argument listing the choices.
inline Method parse_method(std::string_view s) {
  auto upper = [](char c) { return c >= 'a' && c <= 'z' ? static_cast<char>(c - 'a' + 'A') : c; };
  for (const MethodInfo& i : detail::kMethodInfo) {
    if (s.size() != i.name.size()) continue;
    bool eq = true;
    for (std::size_t k = 0; k < s.size(); ++k) eq = eq && upper(s[k]) == upper(i.name[k]);
    if (eq) return i.method;
  }
  std::string msg = "unknown method '";
  msg.append(s).append("': expected one of ").append(method_choices());
  throw std::invalid_argument(msg);
}

}  // namespace gyrogonio
