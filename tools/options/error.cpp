// SPDX-License-Identifier: MIT
#include "options/error.hpp"

#include "io/errors.hpp"
#include "io/output.hpp"

#include <stdexcept>

namespace gyrogonio::options {

void run_guarded(const std::function<void()>& fn) {
  io::install_cleanup_handlers();
  try {
    fn();
  } catch (const io::InputError& e) {
    throw Error{kInputData, e.what()};
  } catch (const io::IoError& e) {
    throw Error{kIo, e.what()};
  } catch (const std::invalid_argument& e) {
    throw Error{kUsage, e.what()};
  }
}

}  // namespace gyrogonio::options
