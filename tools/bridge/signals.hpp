// SPDX-License-Identifier: MIT
#pragma once
/// @file signals.hpp
/// SIGINT/SIGTERM request a clean stop (the loops poll requested()); the previous handlers are
/// restored when the guard goes out of scope.
#include <csignal>

namespace gyrogonio::bridge {

class StopOnSignals {
 public:
  StopOnSignals() {
    flag() = 0;
    struct sigaction sa {};
    sa.sa_handler = &StopOnSignals::handler;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopOnSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

  bool requested() const noexcept { return flag() != 0; }
  const char* signal_name() const noexcept { return flag() == SIGINT ? "SIGINT" : "SIGTERM"; }

 private:
  static volatile std::sig_atomic_t& flag() noexcept {
    static volatile std::sig_atomic_t f = 0;
    return f;
  }
  static void handler(int sig) { flag() = sig; }
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

}  // namespace gyrogonio::bridge
