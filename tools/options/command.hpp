// SPDX-License-Identifier: MIT
#pragma once
/// @file command.hpp
/// The subcommand builder every area uses (cli, bridge, sim): the subcommand and its options object
/// (kept alive by the callback), the options shared by the commands that read and estimate, added
/// in one order (input, method parameters, 6-axis, --config, so --help reads alike everywhere), and
/// the one callback: --config applied (the command line wins), then the command under
/// run_guarded(), whose Error carries the documented exit code.
#include "options/config.hpp"
#include "options/error.hpp"
#include "options/input.hpp"
#include "options/method.hpp"
#include "options/six_axis.hpp"

#include <CLI/CLI.hpp>

#include <concepts>
#include <memory>
#include <string>
#include <utility>

namespace gyrogonio::options {

/// What every subcommand that reads trials (or raw messages) and estimates shares.
struct CommonOptions {
  InputOptions in;
  MethodOptions params;
  std::string config;  ///< --config FILE
};

/// Which 6-axis options a command takes: none, all but --output-lead-s (a command with its own), all.
enum class SixAxis { kNone, kWithoutLead, kWithLead };

template <class Options>
class Command {
 public:
  Command(CLI::App& parent, const std::string& name, const std::string& description)
      : o_(std::make_shared<Options>()), app_(parent.add_subcommand(name, description)) {}

  CLI::App* app() const noexcept { return app_; }
  Options& options() const noexcept { return *o_; }

  /// The input options (`with_map`: --map; a message has no columns).
  Command& add_input(bool with_map = true)
    requires std::derived_from<Options, CommonOptions>
  {
    add_input_options(app_, o_->in, with_map);
    return *this;
  }
  /// The method parameters of the paper and robust (one set for both segments).
  Command& add_method()
    requires std::derived_from<Options, CommonOptions>
  {
    add_method_options(app_, o_->params);
    return *this;
  }
  Command& add_six_axis(SixAxis six)
    requires std::derived_from<Options, CommonOptions>
  {
    if (six != SixAxis::kNone) add_six_axis_options(app_, o_->params.six, six == SixAxis::kWithLead);
    return *this;
  }
  Command& add_config() {
    add_config_option(app_, o_->config);
    return *this;
  }
  /// Input, method parameters, the 6-axis options and --config, in that order.
  Command& add_common(SixAxis six = SixAxis::kWithLead)
    requires std::derived_from<Options, CommonOptions>
  {
    return add_input().add_method().add_six_axis(six).add_config();
  }

  /// The subcommand's callback: --config applied (when the options have a `std::string config`), then
  /// `fn(options)` under run_guarded().
  template <class Fn>
  void run(Fn fn) {
    app_->callback([app = app_, o = o_, fn = std::move(fn)] {
      if constexpr (requires { { o->config } -> std::same_as<std::string&>; }) apply_config(app, o->config);
      run_guarded([&] { fn(*o); });
    });
  }

 private:
  std::shared_ptr<Options> o_;
  CLI::App* app_;
};

}  // namespace gyrogonio::options
