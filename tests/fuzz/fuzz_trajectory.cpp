// libFuzzer target: the trajectory CSV reader and the analysis of what it accepts. A valid
// outcome is a trajectory or a ConfigError naming the file and line; anything else (a crash,
// a sanitizer report, another exception, a non-finite number in an analysis result) is a bug.
#include <gsl/gsl_errno.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "liquefy/analysis/run_analysis.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/io/trajectory_reader.hpp"

// GSL must report errors by return code, never abort(), as in liquefy's main: the library
// checks every GSL status, and an abort() here would be a false crash.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  gsl_set_error_handler_off();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace liquefy;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  analysis::Trajectory t;
  try {
    t = io::parse_trajectory_csv(in, "fuzz.csv");
  } catch (const ConfigError&) {
    return 0;
  }
  for (std::size_t i = 0; i < t.t.size(); ++i)
    if (!std::isfinite(t.t[i]) || !std::isfinite(t.h[i]) || !std::isfinite(t.chi[i]) || (i && !(t.t[i] > t.t[i - 1]))) {
      std::fprintf(stderr, "fuzz_trajectory: accepted a non-finite or non-increasing row %zu\n", i);
      std::abort();
    }
  try {
    const auto a = analysis::analyze_trajectory(t);
    if (!std::isfinite(a.cls.chi_drop) || !std::isfinite(a.cls.accel_sd)) {
      std::fprintf(stderr, "fuzz_trajectory: non-finite classification\n");
      std::abort();
    }
    if (a.half_life.ok() && !std::isfinite(a.half_life.t_half)) {
      std::fprintf(stderr, "fuzz_trajectory: half-life ok but t_half = %g\n", a.half_life.t_half);
      std::abort();
    }
  } catch (const ConfigError&) {
  }
  return 0;
}
