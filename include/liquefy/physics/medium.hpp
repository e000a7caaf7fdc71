// The granular medium (grains, pore fluid, packing, friction) and the shaking applied to
// it. DESIGN.md section 1, "Scene". SI units.
#pragma once

#include <optional>

#include "liquefy/core/units.hpp"

namespace liquefy::physics {

struct Medium {
  double grain_density = 1050.0;          // kg/m^3, rho_s
  double fluid_density = 1000.0;          // kg/m^3, rho_w
  double porosity = 0.355;                // 1, phi
  double friction = 0.48;                 // 1, mu: tangent of the repose angle
  bool saturated = true;                  // false: dry medium, no buoyancy
  std::optional<double> layer_thickness;  // m, depth of the layer below the surface (optional)
};

// rho_eff = phi rho_w + (1 - phi) rho_s for a saturated medium (eq. vinimeq's effective
// fluid); for a dry one the pores hold nothing and it is the bulk density (1 - phi) rho_s.
inline double effective_density(const Medium& m) {
  const double pore = m.saturated ? m.fluid_density : 0.0;
  return m.porosity * pore + (1.0 - m.porosity) * m.grain_density;
}

// Horizontal shaking x = A sin(2 pi f t), optionally of finite duration.
struct Shaking {
  double amplitude = 0.0;          // m, A
  double frequency = 0.0;          // Hz, f
  std::optional<double> duration;  // s; absent: shaking lasts until the intruder settles

  [[nodiscard]] double omega() const { return 2.0 * pi * frequency; }         // rad/s
  [[nodiscard]] double pga() const { return amplitude * omega() * omega(); }  // m/s^2, A w^2
  [[nodiscard]] double pgv() const { return amplitude * omega(); }            // m/s, A w
  [[nodiscard]] double gamma() const { return pga() / standard_gravity; }     // 1, PGA / g
};

}  // namespace liquefy::physics
