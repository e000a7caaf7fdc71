#include "liquefy/physics/isostasy.hpp"

#include <algorithm>
#include <cmath>

#include "liquefy/core/root_find.hpp"

namespace liquefy::physics {

double depth_for_immersed_volume(const Shape& shape, double target_volume) {
  const double top = shape_height(shape);
  // The ends are exact; V_im is monotone in h, so the root inside is unique.
  if (target_volume <= 0.0) return 0.0;
  if (target_volume >= volume(shape)) return top;
  // A box's V_im = B L h is linear: the root is a division (what Brent finds to 1e-15, at a
  // fraction of the cost; sink --batch evaluates one per row).
  if (shape.kind == ShapeKind::box) return std::min(top, target_volume / (shape.width * shape.length));
  return find_root([&](double h) { return immersed_volume(shape, h) - target_volume; }, 0.0, top,
                   1e-15 * top);
}

std::optional<double> isostatic_depth(const Shape& shape, double rho_b, double rho_eff) {
  // Neutral buoyancy first: within rounding of rho_eff, "no equilibrium" would send the
  // intruder through the layer at a speed set by the last digits of the densities.
  if (std::abs(rho_b - rho_eff) <= neutral_buoyancy_tolerance * rho_eff) return shape_height(shape);
  if (rho_b > rho_eff) return std::nullopt;
  return depth_for_immersed_volume(shape, isostatic_volume(shape, rho_b, rho_eff));
}

}  // namespace liquefy::physics
