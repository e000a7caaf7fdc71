// Scenes from TOML files (DESIGN.md section 3), validated in one place: unknown keys,
// missing keys, wrong types and out-of-range values are all collected and thrown together
// as one ConfigError, each problem naming file:line:col, the key and the allowed range.
// `--set table.key=value` overrides go through exactly the same checks.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "liquefy/dem/bed.hpp"
#include "liquefy/physics/scene.hpp"
#include "liquefy/sinking/sink.hpp"

namespace liquefy::io {

// The allowed ranges of the scene's physical fields, in SI units: wide enough for any lab
// cell or building, narrow enough that every product and quotient downstream (masses,
// half-lives, drag coefficients, run lengths) stays finite. Open ends exclude the bound.
namespace scene_limits {
struct Limit {
  double lo, hi;
  bool lo_open, hi_open;
};
// kg/m^3: grains, pore fluid, intruder; from a light gas to four times osmium. At 0+ the
// buoyancy ratio rho_w / rho_B overflows and the drag (proportional to rho_eff) vanishes.
inline constexpr Limit density{1e-3, 1e5, false, false};
inline constexpr Limit friction{0.0, 10.0, true, false};       // 1: tan of a repose angle up to 84 degrees
// m: from a micrometre-scale grain to a kilometre-scale structure. Beyond them
// V = 4/3 pi r^3 and the waterline areas under- or overflow into 0, inf or NaN.
inline constexpr Limit dimension{1e-9, 1e6, false, false};
// m and Hz: PGV = A 2 pi f stays >= 6e-15 m/s, so the drag half-life C / PGV and its
// PGV power stay finite (at 0+ they overflow into an infinite drag).
inline constexpr Limit amplitude{1e-12, 1e3, false, false};
inline constexpr Limit frequency{1e-3, 1e4, false, false};
inline constexpr double gamma_max = 1e3;                       // 1: Gamma = A (2 pi f)^2 / g
// s: up to about four months, so that run lengths and output counts stay finite; from a
// microsecond, below which the intruder moves nothing and CVODE cannot take a first step.
inline constexpr Limit duration{1e-6, 1e7, false, false};
// m, C and m/s: at 0+ the half-life C / PGV (PGV / pgv_reference)^(1 - n) underflows to 0
// or overflows and the trajectory turns NaN.
inline constexpr Limit drag_constant{1e-9, 1e6, false, false};
inline constexpr Limit pgv_reference{1e-9, 1e3, false, false};
}  // namespace scene_limits

struct LoadedScene {
  physics::Scene scene;
  sinking::SinkOptions solver;        // from the [solver] table
  std::optional<dem::DemScene> dem;   // from the [dem] table, with the medium and intruder it needs
  std::vector<std::string> warnings;  // allowed but unusual values (Gamma > 1)
  std::string source;                 // the file name, for headers and messages
};

// Reads and validates a scene file; throws ConfigError (all problems) if it is not valid.
LoadedScene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});

// The same from text already in memory; `source` names it in messages.
LoadedScene parse_scene(std::string_view text, const std::string& source,
                        const std::vector<std::string>& overrides = {});

}  // namespace liquefy::io
