// SPDX-License-Identifier: MIT
#pragma once
/// @file detail/stateless.hpp
/// The members a policy that keeps nothing shares (StartOfTrialNuller, NoResetter): no window to
/// invalidate, no check that fires, nothing to reset, an empty State. Not part of the public API.

namespace gyrogonio::detail {

/// Derived from by the policy `P` itself, so that each such policy has a State type of its own
/// (tools/io describes each policy's State by its type).
template <class P>
struct Stateless {
  void invalidate() noexcept {}
  bool check(double&) noexcept { return false; }
  void reset() noexcept {}
  struct State {};
  State get_state() const { return {}; }
  void set_state(const State&) noexcept {}
};

}  // namespace gyrogonio::detail
