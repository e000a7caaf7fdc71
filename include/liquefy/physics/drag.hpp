// Drag laws: the dissipative coefficient alpha (kg/s; kg/(m s) per unit thickness for the
// disc) of the sinking equation, from the shaking. The paper's law scales the half-life as
// 1/PGV: t_half = C / PGV (eq. tdemi2), alpha = beta g rho_eff t_half / ln 2 (eq. t12lettre).
#pragma once

#include <cmath>
#include <span>
#include <string_view>

#include "liquefy/core/units.hpp"

namespace liquefy::physics {

struct DragLaw {
  std::string_view law = "pgv";   // registry name, see drag_laws()
  double constant = 0.02;          // m, C: t_half = C / PGV when pgv_exponent = 1
  double pgv_exponent = 1.0;       // 1, n: t_half = (C / PGV) (PGV / pgv_reference)^(1 - n)
  double pgv_reference = 0.01;     // m/s, where the law with n != 1 still gives C / PGV
};

struct DragLawInfo {
  std::string_view name;
  std::string_view description;
};
// The registry of drag laws a scene may name in [drag] law.
std::span<const DragLawInfo> drag_laws();

// Half-life of the linearized sinking (s) for a shaking of peak ground velocity pgv (m/s).
inline double half_life(const DragLaw& d, double pgv) {
  return d.constant / pgv * std::pow(pgv / d.pgv_reference, 1.0 - d.pgv_exponent);
}

// alpha = beta g rho_eff t_half / ln 2, from eq. t12lettre solved for alpha.
inline double drag_coefficient(double beta, double rho_eff, double t_half) {
  return beta * standard_gravity * rho_eff * t_half / ln2;
}

}  // namespace liquefy::physics
