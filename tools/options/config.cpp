// SPDX-License-Identifier: MIT
#include "options/config.hpp"

#include "options/error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <system_error>
#include <vector>

namespace gyrogonio::options {

namespace fs = std::filesystem;

void add_config_option(CLI::App* app, std::string& path) {
  app->add_option("--config", path,
                  "Read options from an INI/TOML file: long option names as keys (optionally under [" +
                      app->get_name() + "]); the command line wins")
      ->check(CLI::ExistingFile)->configurable(false);
}

void apply_config(CLI::App* app, const std::string& path) {
  if (path.empty()) return;
  // Read whole by CLI11, and quoted in its messages: a 256 MB file took 1 GB and printed 268 MB.
  constexpr std::uintmax_t kMaxConfigBytes = std::uintmax_t{1} << 20;
  std::error_code ec;
  const std::uintmax_t bytes = fs::file_size(path, ec);
  if (!ec && bytes > kMaxConfigBytes) {
    throw Error{kUsage, fmt::format("--config {}: {} bytes; a configuration file may have at most {} (1 MiB)", path,
                                    bytes, kMaxConfigBytes)};
  }
  std::vector<CLI::ConfigItem> items;
  try {
    items = CLI::ConfigTOML().from_file(path);
  } catch (const CLI::Error& e) {
    throw Error{kUsage, fmt::format("--config {}: {}", path, e.what())};
  }
  // Top-level keys are shared by every subcommand, `[NAME]` sections belong to subcommand NAME; a section
  // key wins over the same top-level key, the command line over both. A top-level key that only another
  // subcommand has, and another subcommand's section, are ignored; a key no subcommand has is an error.
  const CLI::App* root = app->get_parent() != nullptr ? app->get_parent() : app;
  auto subcommand_named = [&](const std::string& n) -> const CLI::App* {
    for (const CLI::App* sub : root->get_subcommands({})) {
      if (sub->get_name() == n) return sub;
    }
    return nullptr;
  };
  auto option_of = [](const CLI::App* a, const std::string& name) -> const CLI::Option* {
    const CLI::Option* o = a->get_option_no_throw("--" + name);
    return o != nullptr && o->get_configurable() ? o : nullptr;
  };
  struct Value {
    CLI::Option* opt{nullptr};
    std::string key;
    int scope{0};  // 0 top level, 1 this subcommand's section
    std::vector<std::string> inputs;
  };
  std::vector<Value> values;
  for (const auto& item : items) {
    if (item.name == "++" || item.name == "--") continue;  // section markers
    int scope = 0;
    if (!item.parents.empty()) {
      if (item.parents.size() == 1 && item.parents[0] == app->get_name()) {
        scope = 1;
      } else if (item.parents.size() == 1 && subcommand_named(item.parents[0]) != nullptr) {
        continue;  // another subcommand's section
      } else {
        std::string section;
        for (const auto& p : item.parents) section += (section.empty() ? "" : ".") + p;
        throw Error{kUsage, fmt::format("--config {}: [{}] is not a subcommand (sections are subcommand names, e.g. "
                                        "[estimate], [eval])", path, section)};
      }
    }
    std::string name = item.name;
    std::replace(name.begin(), name.end(), '_', '-');
    CLI::Option* opt = app->get_option_no_throw("--" + name);
    if (opt == nullptr || !opt->get_configurable()) {
      bool elsewhere = false;
      for (const CLI::App* sub : root->get_subcommands({})) elsewhere = elsewhere || option_of(sub, name) != nullptr;
      if (scope == 0 && elsewhere) continue;  // shared file, a key of another subcommand
      throw Error{kUsage, fmt::format("--config {}: unknown option '{}' for `gyrogonio {}`{}", path, item.name,
                                      app->get_name(), elsewhere ? " (another subcommand's: move it to its section)" : "")};
    }
    auto same = std::find_if(values.begin(), values.end(), [&](const Value& v) { return v.opt == opt; });
    if (same == values.end()) {
      values.push_back({opt, item.name, scope, item.inputs});
    } else if (scope > same->scope) {
      *same = {opt, item.name, scope, item.inputs};  // the section's value replaces the top level's
    } else if (scope == same->scope) {
      same->inputs.insert(same->inputs.end(), item.inputs.begin(), item.inputs.end());  // a repeated key
    }
  }
  for (auto& v : values) {
    try {
      if (v.opt->count() > 0) {
        if (v.opt->get_name() != "--map") continue;  // given on the command line
        // --map adds to the file's map: the file's terms for the names the command line does not map.
        std::vector<std::string> given = v.opt->results();
        auto mapped = [&](const std::string& term) {
          const std::string n = term.substr(0, term.find('='));
          return std::any_of(given.begin(), given.end(), [&](const std::string& g) { return g.substr(0, g.find('=')) == n; });
        };
        std::vector<std::string> merged;
        for (const auto& term : v.inputs) {
          if (!mapped(term)) merged.push_back(term);
        }
        merged.insert(merged.end(), given.begin(), given.end());
        v.opt->clear();
        v.opt->add_result(merged);
      } else if (v.opt->get_items_expected_max() == 1 && v.inputs.size() > 1) {
        // CLI11 splits an INI value at its commas: `thigh-axes = x=ay,y=-ax,z=gz` is one value.
        std::string joined;
        for (const auto& part : v.inputs) joined += (joined.empty() ? "" : ",") + part;
        v.opt->add_result(joined);
      } else {
        v.opt->add_result(v.inputs);
      }
      v.opt->run_callback();
    } catch (const CLI::Error& e) {
      throw Error{kUsage, fmt::format("--config {}: {}: {}", path, v.key, e.what())};
    }
  }
}

}  // namespace gyrogonio::options
