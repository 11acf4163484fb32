// SPDX-License-Identifier: MIT
// libFuzzer: `--config FILE` (tools/options/config.cpp apply_config: CLI11's TOML/INI reader applied
// to a subcommand's options) followed by what every subcommand then does with the options: the
// trial options and the method parameters, validated. Any bytes must end in success or in the
// tool's own Error (exit codes 2–4), an io::InputError/IoError or std::invalid_argument (mapped by
// run_guarded); any other exception, a crash or a sanitizer report is a finding.
#include "options/config.hpp"
#include "options/error.hpp"
#include "options/input.hpp"
#include "options/method.hpp"
#include "io/errors.hpp"
#include "memfile.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static gg_fuzz::MemFile file;
  const std::string& path = file.write(data, size);
  namespace cli = gyrogonio::options;
  CLI::App app{"fuzz"};
  auto* sub = app.add_subcommand("estimate", "");
  cli::InputOptions in;
  cli::MethodOptions mo;
  std::string config;
  cli::add_input_options(sub, in);
  cli::add_method_options(sub, mo);
  cli::add_config_option(sub, config);
  try {
    cli::apply_config(sub, path);
    (void)in.to_trial_options(false, mo.seg);
    const gyrogonio::KneeParams p = mo.knee_params(std::nullopt, std::nullopt, 100.0);
    p.validate(100.0);
  } catch (const cli::Error& e) {
    if (e.code < 2 || e.code > 4) std::abort();
  } catch (const gyrogonio::io::InputError&) {
  } catch (const gyrogonio::io::IoError&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
