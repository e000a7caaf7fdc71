// libFuzzer target: the calibration-file reader. A valid outcome is a calibration or a
// ConfigError naming the file, key and range; anything else is a bug, as is an accepted
// calibration with a non-finite or non-positive drag constant.
#include <gsl/gsl_errno.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "liquefy/core/error.hpp"
#include "liquefy/io/calibration.hpp"

// GSL must report errors by return code, never abort(), as in liquefy's main: the library
// checks every GSL status, and an abort() here would be a false crash.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  gsl_set_error_handler_off();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace liquefy;
  try {
    const auto c = io::parse_calibration(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.toml");
    if (!(std::isfinite(c.drag.constant) && c.drag.constant > 0)) {
      std::fprintf(stderr, "fuzz_calibration: accepted constant = %g\n", c.drag.constant);
      std::abort();
    }
  } catch (const ConfigError&) {
  }
  return 0;
}
