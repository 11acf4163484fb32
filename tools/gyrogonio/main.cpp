// gyrogonio: knee angle and angular velocity from thigh and shank accelerometer + rate-gyro clusters.
#include "gyrogonio/registry.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  namespace gc = gyrogonio::cli;
  CLI::App app{"gyrogonio: absolute knee angle and angular velocity from two accelerometer + "
               "rate-gyroscope clusters (Williamson & Andrews, Med. Biol. Eng. Comput. 2001)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "gyrogonio 0.1.0");
  auto subs = gc::registry();
  std::stable_sort(subs.begin(), subs.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
  for (const auto& s : subs) s.setup(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : gc::kUsage;
  } catch (const gc::Error& e) {
    std::fflush(stdout);
    fmt::print(stderr, "gyrogonio: {}\n", e.message);
    return e.code;
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "gyrogonio: out of memory\n");
    return gc::kInternal;
  } catch (const std::exception& e) {
    fmt::print(stderr, "gyrogonio: internal error: {}\n", e.what());
    return gc::kInternal;
  }
  return 0;
}
