// SPDX-License-Identifier: MIT
// libFuzzer: the calibration file reader (tools/io/calibration.cpp). Any bytes either give a
// calibration whose every axis has a finite offset and a finite non-zero scale, or an
// InputError / IoError; nothing else may escape, nothing may crash.
#include "io/calibration.hpp"
#include "io/errors.hpp"
#include "memfile.hpp"

#include <cmath>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static gg_fuzz::MemFile file;
  const std::string& path = file.write(data, size);
  try {
    const gyrogonio::io::Calibration c = gyrogonio::io::read_calibration(path);
    for (const auto& cluster : c.axes)
      for (const auto& a : cluster)
        if (!std::isfinite(a.offset) || !std::isfinite(a.scale) || a.scale == 0.0) std::abort();
    (void)gyrogonio::io::format_calibration(c);
  } catch (const gyrogonio::io::InputError&) {
  } catch (const gyrogonio::io::IoError&) {
  }
  return 0;
}
