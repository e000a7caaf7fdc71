// libFuzzer target: the scene loader (TOML text plus --set overrides) and what `sink` does
// with a scene it accepted. The input is the TOML text, optionally followed by a NUL byte and
// one override per line. A valid outcome is a scene, a ConfigError (bad input, named) or a
// NumericalError (a solver that stopped, reported); anything else — a crash, a sanitizer
// report, another exception, or a non-finite number in an accepted scene's report — is a bug.
#include <gsl/gsl_errno.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "liquefy/core/error.hpp"
#include "liquefy/io/scene_reader.hpp"
#include "liquefy/sinking/sink.hpp"

namespace {

void require_finite(double v, const char* what) {
  if (!std::isfinite(v)) {
    std::fprintf(stderr, "fuzz_scene: accepted scene gave non-finite %s = %g\n", what, v);
    std::abort();
  }
}

}  // namespace

// GSL must report errors by return code, never abort(), as in liquefy's main: the library
// checks every GSL status, and an abort() here would be a false crash.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  gsl_set_error_handler_off();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace liquefy;
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const auto nul = input.find('\0');
  const std::string_view text = input.substr(0, nul);
  std::vector<std::string> overrides;
  if (nul != std::string_view::npos) {
    std::string_view rest = input.substr(nul + 1);
    while (!rest.empty() && overrides.size() < 16) {
      const auto eol = rest.find('\n');
      overrides.emplace_back(rest.substr(0, eol));
      rest = eol == std::string_view::npos ? std::string_view{} : rest.substr(eol + 1);
    }
  }
  io::LoadedScene loaded;
  try {
    loaded = io::parse_scene(text, "fuzz.toml", overrides);
  } catch (const ConfigError&) {
    return 0;  // rejected with a message: correct
  }
  if (!loaded.scene.shaking) return 0;
  // Fewer output points than a user's default: the fuzzer looks for wrong answers, not slow ones.
  auto solver = loaded.solver;
  solver.output_points = std::min(solver.output_points, 50);
  solver.max_time_factor = std::min(solver.max_time_factor, 50.0);
  try {
    const auto r = sinking::run_sink(loaded.scene, solver);
    require_finite(r.h0, "h0");
    require_finite(r.h_final, "h_final");
    require_finite(r.settlement, "settlement");
    require_finite(r.gamma, "gamma");
    require_finite(r.thresholds.gamma_hl, "gamma_hl");
    require_finite(r.thresholds.gamma_gel_immersed, "gamma_gel_immersed");
    for (double c : r.chi) require_finite(c, "chi");
    for (double h : r.result.h) require_finite(h, "h(t)");
  } catch (const ConfigError&) {
  } catch (const NumericalError&) {
  }
  return 0;
}
