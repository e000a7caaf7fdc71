// Isostatic equilibrium (eq. vinimeq): the depth h_eq at which the intruder floats in a
// fluid of the medium's effective density, V_im(h_eq) = V rho_B / rho_eff, and the
// waterline area there, beta = S(h_eq). Root finding by GSL's Brent solver (core/root_find).
#pragma once

#include <optional>

#include "liquefy/physics/shape.hpp"

namespace liquefy::physics {

// The depth (m) in [0, height] where V_im(h) equals `target_volume`; the target must lie in
// [0, V].
double depth_for_immersed_volume(const Shape& shape, double target_volume);

// rho_B within this relative distance of rho_eff is neutral buoyancy: the intruder floats
// fully immersed (h_eq = its height) rather than sinking through at a speed set by rounding.
inline constexpr double neutral_buoyancy_tolerance = 1e-9;

// h_eq, or nullopt when rho_b > rho_eff (1 + neutral_buoyancy_tolerance): no equilibrium,
// the intruder sinks through. Within the tolerance of rho_eff: the shape's full height.
std::optional<double> isostatic_depth(const Shape& shape, double rho_b, double rho_eff);

// Immersed volume at rest in an effective fluid: V rho_B / rho_eff (may exceed V, then
// there is no equilibrium). The reference V_im(inf) of the normalized emerged volume chi.
inline double isostatic_volume(const Shape& shape, double rho_b, double rho_eff) {
  return volume(shape) * rho_b / rho_eff;
}

// chi = (V_im(inf) - V_im(h)) / (V_im(inf) - V_im(h0)): 1 at the start, 0 at isostasy.
// When the intruder starts at isostasy (denominator 0) it is settled: chi = 0.
inline double normalized_emerged_volume(const Shape& shape, double v_inf, double v0, double h) {
  const double den = v_inf - v0;
  if (std::abs(den) <= 1e-14 * volume(shape)) return 0.0;
  return (v_inf - immersed_volume(shape, h)) / den;
}

}  // namespace liquefy::physics
